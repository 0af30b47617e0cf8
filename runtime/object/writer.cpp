// The .shobj writer: lays out the sections (format.hpp), validates the
// object against the reader's invariants, encodes every value byte by byte
// and back-patches the checksum. Its output is exactly what read() accepts:
// the round-trip tests compare both directions.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "format.hpp"

namespace shapes::shobj {

using namespace format;

std::vector<SectionInfo> layout(const Object& object) {
    const curve::CurveSet& cs = object.curves;
    const uint64_t splits =
        cs.conv.size() >= cs.regions.size() ? cs.conv.size() - cs.regions.size() : 0;
    const std::pair<SectionKind, uint64_t> counts[] = {
        {SectionKind::identity, object.identity.module.size()},
        {SectionKind::frame, 1},
        {SectionKind::curves, cs.curves.size()},
        {SectionKind::param_regions, cs.regions.size()},
        {SectionKind::conv_regions, cs.conv.size()},
        {SectionKind::spline, object.spline.size()},
        {SectionKind::curve_links, cs.curves.size()},
        {SectionKind::object_name, object.object_name.size()},
        {SectionKind::conv_splits, splits},
        {SectionKind::wide_starts, wide_starts(cs).size()},
    };
    std::vector<SectionInfo> sections;
    uint64_t offset = header_size + std::size(counts) * entry_size_bytes;
    for (auto [kind, count] : counts) {
        const KindInfo* k = find_kind(uint32_t(kind));
        uint64_t size = k->record ? count * k->record : identity_fixed + count;
        sections.push_back({uint32_t(kind), k->flags, offset, size, count, true});
        offset += size;
    }
    return sections;
}

Result<std::vector<uint8_t>> write(const Object& object) {
    const std::vector<SectionInfo> sections = layout(object);
    if (std::optional<Flaw> flaw = find_flaw(object))
        return Error{flaw_offset(*flaw, sections), "not written: " + flaw->message};

    const uint64_t total = sections.back().offset + sections.back().size;
    std::vector<uint8_t> out;
    out.reserve(total);
    out.insert(out.end(), std::begin(magic), std::end(magic));
    put_u16(out, format_major);
    put_u64(out, 0); // checksum, patched below
    put_u16(out, format_minor);
    put_u16(out, 0); // header flags
    put_u32(out, uint32_t(sections.size()));
    put_u64(out, total);
    for (const SectionInfo& s : sections) {
        put_u32(out, s.kind);
        put_u32(out, s.flags);
        put_u64(out, s.offset);
        put_u64(out, s.size);
        put_u64(out, s.count);
    }

    const Identity& id = object.identity;
    put_u64(out, id.code_hash);
    put_u32(out, id.pair_count);
    out.insert(out.end(), id.module.begin(), id.module.end());

    // find_flaw has checked the ranges are in order and the counts fit
    // their bits, so counts alone describe them.
    const curve::CurveSet& cs = object.curves;
    put_f64(out, cs.scale);
    for (double o : cs.origin) put_f64(out, o);
    for (const curve::Curve& c : cs.curves) {
        put_u32(out, c.pair);
        put_u32(out, (c.region_count << 1) | (c.closed ? curve_closed : 0));
    }
    for (const curve::ParamRegion& r : cs.regions) {
        put_u32(out, uint32_t(r.var) | (r.conv_count << 2));
        put_f64(out, r.lo);
        put_f64(out, r.hi);
    }
    for (const curve::ConvergenceRegion& v : cs.conv) {
        const bool n = narrow(v.start);
        for (double x : v.start) put_f32(out, n ? static_cast<float>(x) : 0.0f);
    }
    for (double d : object.spline) put_f64(out, d);
    for (const curve::Curve& c : cs.curves) {
        put_u32(out, c.prev);
        put_u32(out, c.next);
    }
    out.insert(out.end(), object.object_name.begin(), object.object_name.end());
    for (const curve::ParamRegion& r : cs.regions)
        for (uint32_t k = 1; k < r.conv_count; ++k) put_f64(out, cs.conv[r.first_conv + k].lo);
    for (uint32_t k : wide_starts(cs)) {
        put_u32(out, k);
        for (double x : cs.conv[k].start) put_f64(out, x);
    }

    if (out.size() != total)
        return Error{out.size(), "internal error: wrote " + std::to_string(out.size()) +
                                     " bytes, the layout has " + std::to_string(total)};
    poke(out, at_checksum, file_checksum(out.data(), out.size()), 8);
    return out;
}

std::optional<Error> write_file(const std::string& path, const Object& object) {
    Result<std::vector<uint8_t>> bytes = write(object);
    if (!bytes) return Error{bytes.error().offset, path + ": " + bytes.error().message};
    // Write beside the target and rename, so a failed write never leaves a
    // truncated object where a good one was.
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (f)
            f.write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
        if (!f || !f.flush()) return Error{0, tmp + ": cannot write: " + std::strerror(errno)};
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) return Error{0, path + ": cannot write: " + ec.message()};
    return std::nullopt;
}

} // namespace shapes::shobj
