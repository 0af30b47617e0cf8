// Trimmed patch domains (paper section 5.1): what the bake's classification
// and constrained triangulation leave of each patch of a CSG object, as the
// .shobj stores it (section 7, runtime/object/format.hpp) and the run-time
// tessellator (shapes/tess.hpp) cuts into sampling triangles. Standard
// library only.
//
// Every patch of the object has one PatchTrim: dropped (no part of it is on
// the result's surface), whole (all of it is, with its own orientation or
// flipped) or trimmed. A trimmed patch has static domain triangles of two
// kinds:
//  - simple triangles, three straight edges;
//  - curve triangles (the paper's curve visibility triangles): v[0] is the
//    apex, and the edge from v[1] to v[2] is not straight but a span of an
//    intersection curve, every point of which is visible from the apex (the
//    segment from the apex to a curve point meets the curve only there).
//    At run time the span is sampled by the Newton evaluator and the
//    triangle becomes a fan from the apex.
//
// Curve vertices (the ends of spans) are shared by the two patches of the
// curve's pair: both patches' static vertices refer to the same CurveVertex,
// whose 3D point is the one both draw, bit for bit (watertight CSG seams,
// where-the-paper-is-silent.md section 5). Interior span points are computed
// at run time once per span and likewise shared.
//
// Invariants (shobj::validate checks all but the first's second half, which
// the file alone cannot tell; the player checks the patch indices against
// its code):
//  - patches are in ascending patch order, one per patch of the object;
//  - a PatchTrim's vertices and triangles are contiguous ranges, vertex
//    indices of its triangles are relative to first_vertex and in range;
//  - a curve triangle's v[1] and v[2] are the curve vertices of its span's
//    ends (v1 and v2 of the Span, in the order `forward` says);
//  - a span's region is one of CurveSet::regions, t0 < t1, both within the
//    region's [lo, hi].
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace shapes::trim {

inline constexpr uint32_t none = 0xffffffffu;

// A point of an intersection curve where static triangles meet it (the end
// of a span), shared by every patch that has it. Ends of several spans that
// are one 3D point (a region's joint with the next, a piece's end on a patch
// edge and the next piece's start, of another pair) are one curve vertex:
// region, t and u are those of one of them (whichever the bake met first),
// so u holds the parameters of that region's pair, not necessarily of the
// patch a static vertex belongs to (use the static vertex's uv).
struct CurveVertex {
    uint32_t region = 0;       // CurveSet::regions index of the region it was evaluated in
    double t = 0;              // that region's parameterizing variable's value
    std::array<double, 4> u{}; // the 4D point in that region's pair
    std::array<double, 3> p{}; // its 3D point (model units), drawn by every patch that has it
};

// A parametric segment of a curve: region `region`'s parameter over [t0, t1],
// from curve vertex v0 (at t0) to v1 (at t1).
struct Span {
    uint32_t region = 0;
    double t0 = 0, t1 = 0;
    uint32_t v0 = 0, v1 = 0; // CurveVertex indices
};

// A static vertex of a patch's domain. On a curve, its curve vertex gives the
// 3D point (uv is then the end of this patch's span evaluated in the span's
// own region, put on the domain's edge within 1e-9 of its extent, or on a
// periodic seam moved to the seam's other end).
struct Vertex {
    std::array<double, 2> uv{};
    uint32_t curve_vertex = none;
};

struct Triangle {
    std::array<uint32_t, 3> v{}; // patch-relative vertex indices, counter-clockwise in (u, v)
    uint32_t span = none;        // a curve triangle's span (none: a simple triangle)
    bool forward = true;         // the span's t increases from v[1] to v[2]
    uint8_t side = 0;            // the patch is its pair's a (0: u0, u1) or b (1: u2, u3)
    bool flip = false;           // kept with its normal reversed (a subtracted solid)
};

enum class State : uint8_t { dropped = 0, whole = 1, trimmed = 2 };

struct PatchTrim {
    uint32_t patch = 0;
    State state = State::whole;
    bool flip = false; // whole: drawn with its normal reversed
    uint32_t first_vertex = 0, vertex_count = 0;
    uint32_t first_triangle = 0, triangle_count = 0;
};

struct TrimSet {
    std::vector<PatchTrim> patches;
    std::vector<Vertex> vertices;
    std::vector<Triangle> triangles;
    std::vector<CurveVertex> curve_vertices;
    std::vector<Span> spans;
    bool empty() const { return patches.empty(); }
};

} // namespace shapes::trim
