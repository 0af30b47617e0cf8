// The invariants of a decoded object: what the reader checks after decoding
// and the writer checks before encoding, so that no file either produces
// breaks them. The Newton evaluator relies on them without checking again:
//  - identity: module name 1..255 bytes of printable ASCII but space (0x21-0x7e);
//  - frame: scale finite and > 0, origin finite;
//  - every curve names a CSG pair below the identity's pair count and a
//    non-empty range of parameterization regions inside `regions`; the curves'
//    ranges follow each other in curve order and cover `regions` (the file
//    stores only the counts);
//  - every parameterization region has var <= 3, finite lo <= hi and a
//    non-empty range inside `conv`; the ranges follow each other in region
//    order and cover `conv`;
//  - a region's convergence regions tile [lo, hi] exactly: the first starts
//    at lo, each ends where the next starts, the last ends at hi (so they are
//    sorted), and each has finite lo <= hi and a finite start point;
//  - spline data is finite;
//  - object name: 0..255 bytes of printable ASCII but space (0x21-0x7e);
//  - curve links: prev and next are no_curve or index a curve other than the
//    piece itself; they agree (a.next == b exactly when b.prev == a), so the
//    pieces form disjoint chains and cycles; a closed piece is a whole curve
//    and has no links;
//  - trim (shapes/trim.hpp): empty, or at least one patch; patches strictly
//    ascending by patch index, state dropped, whole or trimmed, no vertices
//    or triangles unless trimmed; their vertex and triangle ranges follow
//    each other in patch order and cover `vertices` and `triangles`; a
//    triangle's vertex indices below its patch's vertex count, side 0 or 1,
//    span none or a span; a curve triangle's v[1] and v[2] at its span's v0
//    and v1 curve vertices (forward) or v1 and v0; a vertex's curve vertex
//    none or a curve vertex; a curve vertex's and a span's region one of
//    `regions`; a span's t0 < t1 within its region's [lo, hi], its v0 and v1
//    curve vertices; every double finite.
// Range checks are done in 64 bits, so first + count cannot wrap.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "format.hpp"

namespace shapes::shobj::format {

namespace {

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::optional<Flaw> flaw(SectionKind kind, uint64_t index, uint64_t field, std::string message) {
    return Flaw{kind, index, field, std::move(message)};
}

std::string str(uint64_t v) {
    return std::to_string(v);
}

// The trim invariants (see the top), the regions already checked.
std::optional<Flaw> find_trim_flaw(const trim::TrimSet& t, const curve::CurveSet& cs) {
    const uint64_t n_regions = cs.regions.size(), n_vertices = t.vertices.size(),
                   n_triangles = t.triangles.size(), n_cv = t.curve_vertices.size(),
                   n_spans = t.spans.size();
    if (t.patches.empty()) {
        // Without patches, no trim sections are written: nothing may be lost.
        const std::pair<SectionKind, uint64_t> records[] = {
            {SectionKind::trim_vertices, n_vertices},
            {SectionKind::trim_triangles, n_triangles},
            {SectionKind::curve_vertices, n_cv},
            {SectionKind::curve_spans, n_spans}};
        for (auto [kind, n] : records)
            if (n)
                return flaw(kind, 0, 0,
                            str(n) + " " + section_name(uint32_t(kind)) +
                                ", but no trim patches (an object without trim has none)");
        return std::nullopt;
    }

    for (uint64_t k = 0; k < n_cv; ++k) {
        const trim::CurveVertex& c = t.curve_vertices[k];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::curve_vertices, k, field, "curve vertex " + str(k) + ": " + m);
        };
        if (c.region >= n_regions)
            return at(cv_region, "parameterization region " + str(c.region) + ", but there are " +
                                     str(n_regions));
        if (!std::isfinite(c.t)) return at(cv_t, "t is " + num(c.t));
        for (int d = 0; d < 4; ++d)
            if (!std::isfinite(c.u[d]))
                return at(cv_u + 8 * uint64_t(d), "u[" + str(d) + "] is " + num(c.u[d]));
        for (int d = 0; d < 3; ++d)
            if (!std::isfinite(c.p[d]))
                return at(cv_p + 8 * uint64_t(d), "p[" + str(d) + "] is " + num(c.p[d]));
    }

    for (uint64_t k = 0; k < n_spans; ++k) {
        const trim::Span& s = t.spans[k];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::curve_spans, k, field, "curve span " + str(k) + ": " + m);
        };
        if (s.region >= n_regions)
            return at(span_region, "parameterization region " + str(s.region) + ", but there are " +
                                       str(n_regions));
        if (!std::isfinite(s.t0)) return at(span_t0, "t0 is " + num(s.t0));
        if (!std::isfinite(s.t1)) return at(span_t1, "t1 is " + num(s.t1));
        if (!(s.t0 < s.t1)) return at(span_t0, "t0 " + num(s.t0) + " is not below t1 " + num(s.t1));
        const curve::ParamRegion& r = cs.regions[s.region];
        const std::string within = " is outside parameterization region " + str(s.region) + "'s [" +
                                   num(r.lo) + ", " + num(r.hi) + "]";
        if (!(s.t0 >= r.lo)) return at(span_t0, "t0 " + num(s.t0) + within);
        if (!(s.t1 <= r.hi)) return at(span_t1, "t1 " + num(s.t1) + within);
        if (s.v0 >= n_cv)
            return at(span_v0, "v0 is curve vertex " + str(s.v0) + ", but there are " + str(n_cv));
        if (s.v1 >= n_cv)
            return at(span_v1, "v1 is curve vertex " + str(s.v1) + ", but there are " + str(n_cv));
    }

    for (uint64_t k = 0; k < n_vertices; ++k) {
        const trim::Vertex& v = t.vertices[k];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::trim_vertices, k, field, "trim vertex " + str(k) + ": " + m);
        };
        for (int d = 0; d < 2; ++d)
            if (!std::isfinite(v.uv[d]))
                return at(vertex_uv + 8 * uint64_t(d), "uv[" + str(d) + "] is " + num(v.uv[d]));
        if (v.curve_vertex != trim::none && v.curve_vertex >= n_cv)
            return at(vertex_curve,
                      "curve vertex " + str(v.curve_vertex) + ", but there are " + str(n_cv));
    }

    // The patches: their ranges (the file stores counts, so a flaw of a
    // range is placed at its count), then each one's triangles.
    uint64_t next_vertex = 0, next_triangle = 0;
    for (uint64_t i = 0; i < t.patches.size(); ++i) {
        const trim::PatchTrim& p = t.patches[i];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::trim_patches, i, field, "trim patch " + str(i) + ": " + m);
        };
        if (i > 0 && p.patch <= t.patches[i - 1].patch)
            return at(patch_index, "patch " + str(p.patch) + ", not after patch " +
                                       str(t.patches[i - 1].patch) +
                                       " of the trim patch before it");
        const uint8_t state = uint8_t(p.state);
        if (state > uint8_t(trim::State::trimmed))
            return at(patch_state,
                      "state " + str(state) + " is not 0 (dropped), 1 (whole) or 2 (trimmed)");
        if (p.state != trim::State::trimmed && (p.vertex_count || p.triangle_count))
            return at(p.vertex_count ? patch_vertex_count : patch_triangle_count,
                      std::string(p.state == trim::State::whole ? "whole" : "dropped") +
                          ", but it has " + str(p.vertex_count) + " vertices and " +
                          str(p.triangle_count) + " triangles (only a trimmed patch has any)");
        if (p.first_vertex != next_vertex)
            return at(patch_vertex_count, "its vertices start at " + str(p.first_vertex) +
                                              ", but must start at " + str(next_vertex) +
                                              ", where the patches before it end");
        next_vertex += p.vertex_count;
        if (next_vertex > n_vertices)
            return at(patch_vertex_count, "vertices " + str(p.first_vertex) + " + " +
                                              str(p.vertex_count) + " run past the " +
                                              str(n_vertices) + " there are");
        if (p.first_triangle != next_triangle)
            return at(patch_triangle_count, "its triangles start at " + str(p.first_triangle) +
                                                ", but must start at " + str(next_triangle) +
                                                ", where the patches before it end");
        next_triangle += p.triangle_count;
        if (next_triangle > n_triangles)
            return at(patch_triangle_count, "triangles " + str(p.first_triangle) + " + " +
                                                str(p.triangle_count) + " run past the " +
                                                str(n_triangles) + " there are");
        for (uint64_t k = p.first_triangle; k < next_triangle; ++k) {
            const trim::Triangle& tri = t.triangles[k];
            auto bad = [&](uint64_t field, std::string m) {
                return flaw(SectionKind::trim_triangles, k, field,
                            "trim triangle " + str(k) + " (of trim patch " + str(i) + "): " + m);
            };
            for (int c = 0; c < 3; ++c)
                if (tri.v[c] >= p.vertex_count)
                    return bad(triangle_v + 4 * uint64_t(c),
                               "v[" + str(c) + "] is " + str(tri.v[c]) + ", but the patch has " +
                                   str(p.vertex_count) + " vertices");
            if (tri.side > 1)
                return bad(triangle_flags, "side " + str(tri.side) + " is not 0 (a) or 1 (b)");
            if (tri.span == trim::none) continue;
            if (tri.span >= n_spans)
                return bad(triangle_span,
                           "span " + str(tri.span) + ", but there are " + str(n_spans));
            // The curve edge runs from v[1] to v[2]: from the span's v0 to
            // its v1 when forward.
            const trim::Span& s = t.spans[tri.span];
            const uint32_t ends[2] = {tri.forward ? s.v0 : s.v1, tri.forward ? s.v1 : s.v0};
            for (int c = 1; c < 3; ++c) {
                const uint32_t cv = t.vertices[p.first_vertex + tri.v[c]].curve_vertex;
                if (cv != ends[c - 1])
                    return bad(triangle_v + 4 * uint64_t(c),
                               "v[" + str(c) + "] (vertex " + str(tri.v[c]) + " of the patch) is " +
                                   (cv == trim::none ? std::string("on no curve vertex")
                                                     : "at curve vertex " + str(cv)) +
                                   ", but its span " + str(tri.span) + " (" +
                                   (tri.forward ? "forward" : "backward") + ") puts it at curve " +
                                   "vertex " + str(ends[c - 1]));
            }
        }
    }
    if (next_vertex != n_vertices)
        return flaw(SectionKind::trim_vertices, next_vertex, 0,
                    "trim vertex " + str(next_vertex) + " belongs to no trim patch");
    if (next_triangle != n_triangles)
        return flaw(SectionKind::trim_triangles, next_triangle, 0,
                    "trim triangle " + str(next_triangle) + " belongs to no trim patch");
    return std::nullopt;
}

} // namespace

std::optional<Flaw> find_flaw(const Object& object) {
    const Identity& id = object.identity;
    const curve::CurveSet& cs = object.curves;
    auto flaw = [](SectionKind kind, uint64_t index, uint64_t field, std::string message) {
        return std::optional<Flaw>(Flaw{kind, index, field, std::move(message)});
    };

    if (id.module.empty() || id.module.size() > module_max)
        return flaw(SectionKind::identity, 0, identity_fixed,
                    "module name is " + std::to_string(id.module.size()) +
                        " bytes long, must be 1 to " + std::to_string(module_max));
    for (size_t i = 0; i < id.module.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(id.module[i]);
        if (c < 0x21 || c > 0x7e)
            return flaw(SectionKind::identity, 0, identity_fixed + i,
                        "module name byte " + std::to_string(i) + " is " + std::to_string(c) +
                            ", not printable ASCII");
    }

    if (object.object_name.size() > object_name_max)
        return flaw(SectionKind::object_name, 0, 0,
                    "object name is " + std::to_string(object.object_name.size()) +
                        " bytes long, at most " + std::to_string(object_name_max));
    for (size_t i = 0; i < object.object_name.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(object.object_name[i]);
        if (c < 0x21 || c > 0x7e)
            return flaw(SectionKind::object_name, 0, i,
                        "object name byte " + std::to_string(i) + " is " + std::to_string(c) +
                            ", not printable ASCII");
    }

    if (!std::isfinite(cs.scale) || !(cs.scale > 0))
        return flaw(SectionKind::frame, 0, 0,
                    "scale is " + num(cs.scale) + ", must be finite and positive");
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(cs.origin[k]))
            return flaw(SectionKind::frame, 0, 8 + 8 * k,
                        "origin[" + std::to_string(k) + "] is " + num(cs.origin[k]));

    const uint64_t n_regions = cs.regions.size(), n_conv = cs.conv.size();
    uint64_t next_region = 0; // where curve i's regions must start
    for (uint64_t i = 0; i < cs.curves.size(); ++i) {
        const curve::Curve& c = cs.curves[i];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::curves, i, field, "curve " + std::to_string(i) + ": " + m);
        };
        if (c.pair >= id.pair_count)
            return at(curve_pair, "CSG pair " + std::to_string(c.pair) + " is not below the " +
                                      std::to_string(id.pair_count) + " pairs of the code");
        if (c.region_count == 0) return at(curve_word, "has no parameterization regions");
        if (c.region_count > max_region_count)
            return at(curve_word, std::to_string(c.region_count) +
                                      " parameterization regions, more than the format's " +
                                      std::to_string(max_region_count));
        if (c.first_region != next_region)
            return at(curve_word, "its regions start at " + std::to_string(c.first_region) +
                                      ", but must start at " + std::to_string(next_region) +
                                      ", where the curves before it end (regions are stored in "
                                      "curve order)");
        next_region += c.region_count;
        if (next_region > n_regions)
            return at(curve_word, "parameterization regions " + std::to_string(c.first_region) +
                                      " + " + std::to_string(c.region_count) + " run past the " +
                                      std::to_string(n_regions) + " there are");
    }
    if (next_region != n_regions)
        return flaw(SectionKind::param_regions, next_region, 0,
                    "parameterization region " + std::to_string(next_region) +
                        " belongs to no curve");

    // Curve links: every link in range first, then their agreement, so that
    // a link to a curve that does not exist is named as such.
    const uint64_t n_curves = cs.curves.size();
    // The file stores next links only (as curve word bits or link records),
    // so a flaw of either end is placed at the curve's word.
    auto link_flaw = [&](uint64_t i, std::string m) {
        return flaw(SectionKind::curves, i, curve_word, "curve " + std::to_string(i) + ": " + m);
    };
    for (int pass = 0; pass < 2; ++pass)
        for (uint64_t i = 0; i < n_curves; ++i) {
            const curve::Curve& c = cs.curves[i];
            for (bool is_prev : {true, false}) {
                const uint32_t link = is_prev ? c.prev : c.next;
                const std::string name = is_prev ? "prev" : "next";
                if (link == curve::no_curve) continue;
                if (pass == 0) {
                    if (c.closed)
                        return link_flaw(i, "is closed (a whole curve), but its " + name +
                                                " links to curve " + std::to_string(link));
                    if (link >= n_curves)
                        return link_flaw(i, name + " is curve " + std::to_string(link) +
                                                ", but there are " + std::to_string(n_curves) +
                                                " curves");
                    if (link == i) return link_flaw(i, name + " links the curve to itself");
                    continue;
                }
                const curve::Curve& o = cs.curves[link];
                const uint32_t back = is_prev ? o.next : o.prev;
                if (back != i)
                    return link_flaw(i, name + " is curve " + std::to_string(link) + ", whose " +
                                            (is_prev ? "next" : "prev") + " is " +
                                            (back == curve::no_curve
                                                 ? std::string("none")
                                                 : "curve " + std::to_string(back)) +
                                            ", not curve " + std::to_string(i));
            }
        }

    uint64_t next_conv = 0; // where region j's convergence regions must start
    for (uint64_t j = 0; j < n_regions; ++j) {
        const curve::ParamRegion& r = cs.regions[j];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::param_regions, j, field,
                        "parameterization region " + std::to_string(j) + ": " + m);
        };
        if (r.var > 3)
            return at(region_word, "variable u" + std::to_string(r.var) + " is not 0..3");
        if (r.conv_count == 0) return at(region_word, "has no convergence regions");
        if (r.conv_count > max_conv_count)
            return at(region_word, std::to_string(r.conv_count) +
                                       " convergence regions, more than the format's " +
                                       std::to_string(max_conv_count));
        if (r.first_conv != next_conv)
            return at(region_word, "its convergence regions start at " +
                                       std::to_string(r.first_conv) + ", but must start at " +
                                       std::to_string(next_conv) +
                                       ", where the regions before it end (convergence regions "
                                       "are stored in region order)");
        next_conv += r.conv_count;
        if (next_conv > n_conv)
            return at(region_word, "convergence regions " + std::to_string(r.first_conv) + " + " +
                                       std::to_string(r.conv_count) + " run past the " +
                                       std::to_string(n_conv) + " there are");
    }
    if (next_conv != n_conv)
        return flaw(SectionKind::conv_regions, next_conv, 0,
                    "convergence region " + std::to_string(next_conv) +
                        " belongs to no parameterization region");

    // Where a bound is stored: bound j + k is convergence region k's lo and
    // j + k + 1 its hi (k in region j), in narrow or wide values by whether
    // it is exact in binary32, after the bounds before it of its kind.
    const std::vector<double> values = bounds(cs);
    auto value_flaw = [&](uint64_t v, std::string m) {
        const bool n = narrow(values[v]);
        uint64_t rank = 0;
        for (uint64_t u = 0; u < v; ++u) rank += narrow(values[u]) == n;
        return flaw(n ? SectionKind::narrow_values : SectionKind::wide_values, rank, 0,
                    std::move(m));
    };
    uint64_t wide_before = 0;   // start points before k that are stored wide
    uint64_t sloped_before = 0; // regions before k with a start slope
    for (uint64_t j = 0; j < n_regions; ++j) {
        const curve::ParamRegion& r = cs.regions[j];
        const uint64_t first = r.first_conv, last = first + r.conv_count - 1;
        const std::string name = "parameterization region " + std::to_string(j) + ": ";
        if (!std::isfinite(r.lo)) return value_flaw(j + first, name + "lo is " + num(r.lo));
        if (!std::isfinite(r.hi)) return value_flaw(j + last + 1, name + "hi is " + num(r.hi));
        if (!(r.lo <= r.hi))
            return value_flaw(j + first, name + "lo " + num(r.lo) + " > hi " + num(r.hi));
        // The first lo and the last hi are the region's, stored once.
        auto bound = [&](uint64_t k, bool hi, std::string m) {
            return value_flaw(j + k + (hi ? 1 : 0),
                              "convergence region " + std::to_string(k) + ": " + m);
        };
        double expect = r.lo;
        for (uint64_t k = first; k <= last; ++k) {
            const curve::ConvergenceRegion& v = cs.conv[k];
            if (!std::isfinite(v.lo)) return bound(k, false, "lo is " + num(v.lo));
            if (!std::isfinite(v.hi)) return bound(k, true, "hi is " + num(v.hi));
            if (!(v.lo <= v.hi)) return bound(k, false, "lo " + num(v.lo) + " > hi " + num(v.hi));
            // Bit for bit: the file stores a shared bound once, so -0 where
            // the other copy is +0 would not survive a round trip.
            if (std::bit_cast<uint64_t>(v.lo) != std::bit_cast<uint64_t>(expect))
                return bound(k, false,
                             "starts at " + num(v.lo) + ", but must start at " + num(expect) +
                                 " to tile parameterization region " + std::to_string(j) + " [" +
                                 num(r.lo) + ", " + num(r.hi) + "]");
            expect = v.hi;
            // A start that is not finite is not narrow: it is stored wide.
            const bool wide = !narrow(v.start);
            for (int d = 0; d < 3; ++d)
                if (!std::isfinite(v.start[d]))
                    return flaw(SectionKind::wide_starts, wide_before, wide_start + 8 * uint64_t(d),
                                "convergence region " + std::to_string(k) + ": start[" +
                                    std::to_string(d) + "] is " + num(v.start[d]));
            wide_before += wide;
            // A slope is stored in binary32: finite and exact in it.
            for (int d = 0; d < 3; ++d)
                if (!narrow(v.slope[d]))
                    return flaw(SectionKind::start_slopes, sloped_before,
                                slope_value + 4 * uint64_t(d),
                                "convergence region " + std::to_string(k) + ": slope[" +
                                    std::to_string(d) + "] is " + num(v.slope[d]) +
                                    (std::isfinite(v.slope[d]) ? ", not exact in binary32" : ""));
            sloped_before += has_slope(v);
        }
        if (std::bit_cast<uint64_t>(expect) != std::bit_cast<uint64_t>(r.hi))
            return bound(last, true,
                         "ends at " + num(expect) + ", but parameterization region " +
                             std::to_string(j) + " ends at " + num(r.hi));
    }

    for (uint64_t j = 0; j < object.spline.size(); ++j)
        if (!std::isfinite(object.spline[j]))
            return flaw(SectionKind::spline, j, 0,
                        "spline value " + std::to_string(j) + " is " + num(object.spline[j]));
    return find_trim_flaw(object.trim, cs);
}

uint64_t flaw_offset(const Flaw& flaw, const std::vector<SectionInfo>& sections) {
    const KindInfo* k = find_kind(uint32_t(flaw.kind));
    for (const SectionInfo& s : sections)
        if (s.kind == uint32_t(flaw.kind)) return s.offset + flaw.index * k->record + flaw.field;
    return 0;
}

} // namespace shapes::shobj::format

namespace shapes::shobj {

std::optional<Error> validate(const Object& object) {
    std::optional<format::Flaw> flaw = format::find_flaw(object);
    if (!flaw) return std::nullopt;
    return Error{format::flaw_offset(*flaw, layout(object)), flaw->message};
}

} // namespace shapes::shobj
