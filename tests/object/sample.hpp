// A small hand-made object for the .shobj tests, and byte-level helpers that
// build files independently of the library's writer (so the reader is tested
// against an encoder it does not share code with).
#pragma once

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "shapes/shobj.hpp"

namespace shapes::shobj::test {

// Three curves over three CSG pairs: a closed one with two parameterization
// regions (two and one convergence regions); an open one with one region of
// three convergence regions, continued across a patch edge by a third piece
// (of another pair) with one region of one convergence region; four spline
// doubles; object name "wheel". The start points of convergence regions 0-2
// are not exact in binary32 (0.1, ...), so the file stores them wide; those
// of 3-6 are. Of the bounds, only region 1's lo (-1.1) is not. The link
// from curve 1 to 2 is a bit of curve 1's word; there is no link record.
inline Object sample_object() {
    Object o;
    o.identity = {0x0123456789abcdefull, 3, "sample_model"};
    o.object_name = "wheel";
    curve::CurveSet& cs = o.curves;
    cs.scale = 2.5;
    cs.origin = {1.0, -2.0, 0.125};
    cs.curves = {{0, 0, 2, true}, {2, 2, 1, false, curve::no_curve, 2}, {1, 3, 1, false, 1}};
    cs.regions = {
        {0, 0.0, 1.0, 0, 2}, {2, -1.1, 1.0, 2, 1}, {3, 0.25, 0.75, 3, 3}, {1, 0.0, 2.0, 6, 1}};
    cs.conv = {{0.0, 0.5, {0.1, 0.2, 0.3}},   {0.5, 1.0, {0.4, 0.5, 0.6}},
               {-1.1, 1.0, {-0.1, 0.0, 0.1}}, {0.25, 0.375, {1.0, 2.0, 3.0}},
               {0.375, 0.5, {4.0, 5.0, 6.0}}, {0.5, 0.75, {7.0, 8.0, 9.0}},
               {0.0, 2.0, {0.5, 0.25, 0.125}}};
    o.spline = {0.0, 1.0, 0.5, -0.25};
    return o;
}

inline bool same(const Object& a, const Object& b) {
    auto eq = [](double x, double y) {
        return std::bit_cast<uint64_t>(x) == std::bit_cast<uint64_t>(y);
    };
    if (a.identity.code_hash != b.identity.code_hash ||
        a.identity.pair_count != b.identity.pair_count || a.identity.module != b.identity.module ||
        a.object_name != b.object_name)
        return false;
    const curve::CurveSet &p = a.curves, &q = b.curves;
    if (!eq(p.scale, q.scale)) return false;
    for (int k = 0; k < 3; ++k)
        if (!eq(p.origin[k], q.origin[k])) return false;
    if (p.curves.size() != q.curves.size() || p.regions.size() != q.regions.size() ||
        p.conv.size() != q.conv.size() || a.spline.size() != b.spline.size())
        return false;
    for (size_t i = 0; i < p.curves.size(); ++i) {
        const curve::Curve &x = p.curves[i], &y = q.curves[i];
        if (x.pair != y.pair || x.first_region != y.first_region ||
            x.region_count != y.region_count || x.closed != y.closed || x.prev != y.prev ||
            x.next != y.next)
            return false;
    }
    for (size_t i = 0; i < p.regions.size(); ++i) {
        const curve::ParamRegion &x = p.regions[i], &y = q.regions[i];
        if (x.var != y.var || !eq(x.lo, y.lo) || !eq(x.hi, y.hi) || x.first_conv != y.first_conv ||
            x.conv_count != y.conv_count)
            return false;
    }
    for (size_t i = 0; i < p.conv.size(); ++i) {
        const curve::ConvergenceRegion &x = p.conv[i], &y = q.conv[i];
        if (!eq(x.lo, y.lo) || !eq(x.hi, y.hi)) return false;
        for (int k = 0; k < 3; ++k)
            if (!eq(x.start[k], y.start[k]) || !eq(x.slope[k], y.slope[k])) return false;
    }
    for (size_t i = 0; i < a.spline.size(); ++i)
        if (!eq(a.spline[i], b.spline[i])) return false;
    return true;
}

// --- Byte helpers. Offsets are those of runtime/object/format.hpp, spelled
// out here again on purpose: a change of layout must show up as a test change.

inline void poke(std::vector<uint8_t>& f, uint64_t at, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) f.at(at + i) = uint8_t(v >> (8 * i));
}
inline uint64_t peek(const std::vector<uint8_t>& f, uint64_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(f.at(at + i)) << (8 * i);
    return v;
}
inline void poke_f64(std::vector<uint8_t>& f, uint64_t at, double v) {
    poke(f, at, std::bit_cast<uint64_t>(v), 8);
}
inline void poke_f32(std::vector<uint8_t>& f, uint64_t at, float v) {
    poke(f, at, std::bit_cast<uint32_t>(v), 4);
}
// Rewrites the header checksum (CRC-64 of bytes 16..end) after a corruption,
// so that what the reader sees next is its structural validation alone.
inline void fix_checksum(std::vector<uint8_t>& f) {
    if (f.size() < 16) return;
    poke(f, 8, crc64({f.data() + 16, f.size() - 16}), 8);
}

// A section as raw bytes, to assemble files the library's writer would not.
struct RawSection {
    uint32_t kind = 0, flags = 0;
    uint64_t count = 0;
    std::vector<uint8_t> payload;
};

// Splits a well-formed file into its sections.
inline std::vector<RawSection> split(const std::vector<uint8_t>& f) {
    std::vector<RawSection> out;
    const uint64_t n = peek(f, 20, 4);
    for (uint64_t i = 0; i < n; ++i) {
        const uint64_t e = 32 + 32 * i;
        RawSection s;
        s.kind = uint32_t(peek(f, e, 4));
        s.flags = uint32_t(peek(f, e + 4, 4));
        const uint64_t off = peek(f, e + 8, 8), size = peek(f, e + 16, 8);
        s.count = peek(f, e + 24, 8);
        s.payload.assign(f.begin() + off, f.begin() + off + size);
        out.push_back(s);
    }
    return out;
}

// Header, table (sections contiguous in order) and checksum.
inline std::vector<uint8_t> assemble(const std::vector<RawSection>& sections, uint16_t major = 2,
                                     uint16_t minor = 0, uint16_t flags = 0) {
    std::vector<uint8_t> f = {'S', 'H', 'O', 'B', 'J', 0};
    auto put = [&](uint64_t v, int n) {
        for (int i = 0; i < n; ++i) f.push_back(uint8_t(v >> (8 * i)));
    };
    uint64_t offset = 32 + 32 * sections.size(), total = offset;
    for (const RawSection& s : sections) total += s.payload.size();
    put(major, 2);
    put(0, 8);
    put(minor, 2);
    put(flags, 2);
    put(sections.size(), 4);
    put(total, 8);
    for (const RawSection& s : sections) {
        put(s.kind, 4);
        put(s.flags, 4);
        put(offset, 8);
        put(s.payload.size(), 8);
        put(s.count, 8);
        offset += s.payload.size();
    }
    for (const RawSection& s : sections) f.insert(f.end(), s.payload.begin(), s.payload.end());
    fix_checksum(f);
    return f;
}

} // namespace shapes::shobj::test
