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

// The sample with trimmed patch domains over its curves' regions 0 [0, 1]
// and 2 [0.25, 0.75]: six patches -- 0 dropped, 1 whole, 2 trimmed, 5 whole
// and flipped, 6 trimmed, 7 dropped (with a flip bit, kept as it is) -- four
// curve vertices, two spans (0: region 0 over [0.25, 0.75] from curve
// vertex 0 to 1; 1: region 2 over [0.5, 0.7] from 2 to 3). Patch 2 (the
// pair's a side) has five vertices, 1 and 4 both at curve vertex 0 (4 is 1
// moved across a periodic seam), and three triangles: 0 simple, 1 on span 0
// forward, 2 on span 0 backward and flipped. Patch 6 (the b side) has five
// vertices and three triangles: 3 on span 0 forward, 4 on span 1 backward,
// 5 simple. Doubles such as 0.1 are not exact in binary32.
inline Object trimmed_object() {
    Object o = sample_object();
    trim::TrimSet& t = o.trim;
    using trim::none;
    using trim::State;
    t.curve_vertices = {
        {0, 0.25, {0.25, 0.1, 0.3, 0.4}, {1.0, 2.0, 3.0}},
        {0, 0.75, {0.75, 0.2, 0.35, -0.0}, {-1.5, 0.1, 1e-300}},
        {2, 0.5, {0.5, 0.6, 0.7, 0.5}, {4.0, -5.0, 6.25}},
        {2, 0.7, {0.55, 0.65, 0.75, 0.7}, {7.0, 8.0, -9.1}},
    };
    t.spans = {{0, 0.25, 0.75, 0, 1}, {2, 0.5, 0.7, 2, 3}};
    t.vertices = {
        // patch 2
        {{0.0, 0.0}, none},
        {{0.25, 0.1}, 0},
        {{0.75, 0.2}, 1},
        {{1.0, 1.0}, none},
        {{1.25, 0.1}, 0},
        // patch 6
        {{0.3, 0.4}, 0},
        {{0.35, -0.0}, 1},
        {{0.0, 0.9}, none},
        {{0.7, 0.5}, 2},
        {{0.75, 0.7}, 3},
    };
    t.triangles = {
        // patch 2
        {{0, 2, 3}, none, true, 0, false},
        {{0, 1, 2}, 0, true, 0, false},
        {{3, 2, 4}, 0, false, 0, true},
        // patch 6
        {{2, 0, 1}, 0, true, 1, false},
        {{2, 4, 3}, 1, false, 1, false},
        {{0, 1, 2}, none, true, 0, false},
    };
    t.patches = {
        {0, State::dropped, false, 0, 0, 0, 0}, {1, State::whole, false, 0, 0, 0, 0},
        {2, State::trimmed, false, 0, 5, 0, 3}, {5, State::whole, true, 5, 0, 3, 0},
        {6, State::trimmed, false, 5, 5, 3, 3}, {7, State::dropped, true, 10, 0, 6, 0},
    };
    return o;
}

inline bool same(const trim::TrimSet& a, const trim::TrimSet& b) {
    auto eq = [](double x, double y) {
        return std::bit_cast<uint64_t>(x) == std::bit_cast<uint64_t>(y);
    };
    if (a.patches.size() != b.patches.size() || a.vertices.size() != b.vertices.size() ||
        a.triangles.size() != b.triangles.size() ||
        a.curve_vertices.size() != b.curve_vertices.size() || a.spans.size() != b.spans.size())
        return false;
    for (size_t i = 0; i < a.patches.size(); ++i) {
        const trim::PatchTrim &x = a.patches[i], &y = b.patches[i];
        if (x.patch != y.patch || x.state != y.state || x.flip != y.flip ||
            x.first_vertex != y.first_vertex || x.vertex_count != y.vertex_count ||
            x.first_triangle != y.first_triangle || x.triangle_count != y.triangle_count)
            return false;
    }
    for (size_t i = 0; i < a.vertices.size(); ++i) {
        const trim::Vertex &x = a.vertices[i], &y = b.vertices[i];
        if (!eq(x.uv[0], y.uv[0]) || !eq(x.uv[1], y.uv[1]) || x.curve_vertex != y.curve_vertex)
            return false;
    }
    for (size_t i = 0; i < a.triangles.size(); ++i) {
        const trim::Triangle &x = a.triangles[i], &y = b.triangles[i];
        if (x.v != y.v || x.span != y.span || x.forward != y.forward || x.side != y.side ||
            x.flip != y.flip)
            return false;
    }
    for (size_t i = 0; i < a.curve_vertices.size(); ++i) {
        const trim::CurveVertex &x = a.curve_vertices[i], &y = b.curve_vertices[i];
        if (x.region != y.region || !eq(x.t, y.t)) return false;
        for (int k = 0; k < 4; ++k)
            if (!eq(x.u[k], y.u[k])) return false;
        for (int k = 0; k < 3; ++k)
            if (!eq(x.p[k], y.p[k])) return false;
    }
    for (size_t i = 0; i < a.spans.size(); ++i) {
        const trim::Span &x = a.spans[i], &y = b.spans[i];
        if (x.region != y.region || !eq(x.t0, y.t0) || !eq(x.t1, y.t1) || x.v0 != y.v0 ||
            x.v1 != y.v1)
            return false;
    }
    return true;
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
    return same(a.trim, b.trim);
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
