// The checksum, the kind table lookups and the identity check: the small
// pieces of the .shobj format that the reader, the writer and the player share.
#include <array>
#include <cstdio>

#include "format.hpp"

namespace shapes::shobj {

namespace {

// CRC-64/XZ: polynomial 0x42f0e1eba9ea3693 (ECMA-182), bit-reflected, so the
// table is built from the reflected polynomial. Any CRC of degree 64 detects
// every error confined to a burst of at most 64 bits (so every single bit
// flip and every corrupted byte) and misses a random corruption with
// probability 2^-64: stronger than CRC-32 for the same few lines.
constexpr std::array<uint64_t, 256> make_crc_table() {
    std::array<uint64_t, 256> t{};
    for (uint64_t i = 0; i < 256; ++i) {
        uint64_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0xc96c5795d7870f42ull : c >> 1;
        t[i] = c;
    }
    return t;
}
constexpr std::array<uint64_t, 256> crc_table = make_crc_table();

std::string hex64(uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
    return buf;
}

} // namespace

uint64_t crc64(std::span<const uint8_t> bytes, uint64_t crc) {
    crc = ~crc;
    for (uint8_t b : bytes) crc = crc_table[(crc ^ b) & 0xff] ^ (crc >> 8);
    return ~crc;
}

uint64_t code_hash(std::string_view generated_text) {
    return crc64({reinterpret_cast<const uint8_t*>(generated_text.data()), generated_text.size()});
}

std::string section_name(uint32_t kind) {
    if (const format::KindInfo* k = format::find_kind(kind)) return k->name;
    return "section kind " + std::to_string(kind);
}

std::string Error::to_string() const {
    return "byte " + std::to_string(offset) + ": " + message;
}

std::optional<std::string> check_identity(const Object& object, const Identity& code) {
    const Identity& id = object.identity;
    if (id.code_hash == code.code_hash && id.module == code.module &&
        id.pair_count == code.pair_count)
        return std::nullopt;
    return "object was baked for module '" + id.module + "' (code hash " + hex64(id.code_hash) +
           ", " + std::to_string(id.pair_count) + " CSG pairs), but this code is module '" +
           code.module + "' (code hash " + hex64(code.code_hash) + ", " +
           std::to_string(code.pair_count) + " CSG pairs): bake the object again for this code";
}

namespace format {

const KindInfo* find_kind(uint32_t kind) {
    for (const KindInfo& k : known_kinds)
        if (uint32_t(k.kind) == kind) return &k;
    return nullptr;
}

std::vector<uint32_t> wide_starts(const curve::CurveSet& cs) {
    std::vector<uint32_t> wide;
    for (size_t k = 0; k < cs.conv.size(); ++k)
        if (!narrow(cs.conv[k].start)) wide.push_back(uint32_t(k));
    return wide;
}

std::vector<uint32_t> sloped(const curve::CurveSet& cs) {
    std::vector<uint32_t> s;
    for (size_t k = 0; k < cs.conv.size(); ++k)
        if (has_slope(cs.conv[k])) s.push_back(uint32_t(k));
    return s;
}

std::vector<double> bounds(const curve::CurveSet& cs) {
    std::vector<double> v;
    v.reserve(cs.regions.size() + cs.conv.size());
    for (const curve::ParamRegion& r : cs.regions) {
        v.push_back(r.lo);
        for (uint32_t k = 1; k < r.conv_count; ++k) v.push_back(cs.conv[r.first_conv + k].lo);
        v.push_back(r.hi);
    }
    return v;
}

LinkCode encode_links(const curve::CurveSet& cs) {
    LinkCode code;
    const size_t n = cs.curves.size();
    code.bits.assign(n, 0);
    size_t run = 0; // the first curve of the run curve i is in
    for (size_t i = 0; i < n; ++i) {
        if (i > 0 && cs.curves[i - 1].next != i) run = i;
        const uint32_t next = cs.curves[i].next;
        if (next == curve::no_curve) continue;
        if (next == i + 1)
            code.bits[i] = curve_next_follows;
        else if (next == run && run != i)
            code.bits[i] = curve_closes_run;
        else
            code.others.push_back({uint32_t(i), next});
    }
    return code;
}

uint64_t file_checksum(const uint8_t* bytes, uint64_t size) {
    return crc64({bytes + checksum_from, size - checksum_from});
}

} // namespace format

} // namespace shapes::shobj
