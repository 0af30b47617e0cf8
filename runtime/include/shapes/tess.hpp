// Run-time tessellation (paper section 5): the static domain triangles of a
// patch are cut into domain sampling triangles, each drawn as one instance of
// an instance mesh whose vertices are barycentric coordinates on it (the
// paper's NNN mesh: N segments on every edge, N^2 triangles).
//
// Invariants, which the tests check:
//  - A static triangle is cut into k^2 sampling triangles, k the smallest
//    count that makes every cut edge at most the requested parametric
//    length; its three edges get the same k, so two static triangles that
//    share an edge must get the same k on it: k is the larger of the two
//    triangles' own counts (here: one count per patch, from its longest
//    static edge), and the shared edge is cut at the same points.
//  - A point on a static edge is computed from that edge's lower-indexed
//    vertex, by the same operations from whichever triangle asks, so the
//    sampling triangles on both sides of an edge have bit-identical corners
//    there (no T-junctions, no cracks inside a patch).
//  - The instance mesh's barycentric coordinates on an edge are the pair
//    (i / N, (N - i) / N) in whichever order, so the vertex shader's
//    b0 p0 + b1 p1 + b2 p2 gives the same domain point from both triangles.
//  - Triangles drawn = sum over static triangles of k^2, times N^2.
//
// Trimmed patches (section 5.2, Figs. 7 and 8). The bake (shapes/trim.hpp)
// leaves each patch of a CSG object dropped, whole, or trimmed to simple
// static triangles and curve triangles (apex v[0], the edge v[1]-v[2] a span
// of an intersection curve). At run time each span is sampled at m + 1
// points (span_segments, span_parameter; the Newton evaluator lives
// elsewhere), once for both patches of its curve; each curve triangle becomes
// a fan from its apex over those points, and the fans, the simple triangles
// and whole patches are cut by one edge rule, not by a per-patch count k:
//  - An edge is cut at its midpoint iff its parametric length exceeds `edge`;
//    the midpoint is 0.5 a + 0.5 b per coordinate, symmetric in a and b, and
//    the decision for a half edge depends only on its own two ends. So two
//    triangles that share an edge cut it at the same points, bit for bit,
//    at every depth, whatever else each of them is cut into.
//  - A triangle with 0, 1, 2 or 3 edges to cut becomes 1, 2, 3 or 4
//    triangles of its orientation (for 2: of the quad's two diagonals the
//    shorter, the first on a tie), and the rule recurses on them.
//  - A curve edge (q_j, q_{j+1}) is never cut: its two ends are curve
//    points, whose 3D points (computed once in double on the CPU, the same
//    for both patches) the vertex shader draws instead of evaluating the
//    surface, so the seam between two patches is the same segments from
//    both sides. A sampling triangle holding a whole curve edge is drawn
//    with the NN1 mesh, the curve edge as its corners 1-2; every other
//    sampling triangle with the NNN mesh, whose edges are sampled at the
//    same points as the NN1 mesh's long edges.
//  - A triangle with a curve edge of length L has another edge of at least
//    L / 2, so the rule can only finish where the curve edges are shorter
//    than about `edge`: sample the curves at curve_edge = edge / N (the
//    paper's choice) or finer. Past kMaxCutDepth levels or max_triangles
//    outputs the cutting stops and reports it (see subdivide_trimmed).
// The paper's NN2N mesh (thin triangles inside a curve triangle with 2N
// samples on the long edge) is not needed here: the edge rule cuts every
// edge that two triangles share at the same points from both sides. The
// price is in the fans: each of a fan's m + 1 spokes is cut to `edge`, so a
// curve triangle gives some m * (spoke length / edge) sampling triangles,
// thin ones, most of them near the apex.
#pragma once

#include "shapes/trim.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shapes::tess {

// A patch's parameter rectangle [lo0, hi0] x [lo1, hi1].
struct PatchDomain {
    double lo[2] = {0, 0}, hi[2] = {1, 1};
};

// A triangle of a patch's domain; v holds indices into the patch's vertex
// list (StaticMesh::vertices), counter-clockwise in (u, v).
struct StaticTriangle {
    std::array<uint32_t, 3> v{};
};

struct StaticMesh {
    int patch = 0;
    std::vector<std::array<double, 2>> vertices;
    std::vector<StaticTriangle> triangles;
};

// The untrimmed patch: its rectangle as two triangles over the corners
// 0 (lo, lo), 1 (hi, lo), 2 (lo, hi), 3 (hi, hi), split along 0-3.
StaticMesh untrimmed(int patch, const PatchDomain& d);

// One instance: a domain sampling triangle of a patch. The corners are
// what the vertex shader gets (attributes p0, p1, p2 and patch_id).
struct SamplingTriangle {
    float p[3][2];
    int32_t patch;
};

// The cut count of a static mesh for the parametric edge length `edge`:
// ceil(longest static edge / edge), at least 1 (and at most max_k).
int cut_count(const StaticMesh& m, double edge, int max_k = 4096);

// Appends the k^2 sampling triangles of every static triangle of m.
void subdivide(const StaticMesh& m, int k, std::vector<SamplingTriangle>& out);

// The NNN instance mesh: N^2 triangles, three barycentric coordinates per
// vertex, as a plain triangle list (3 N^2 vertices), counter-clockwise like
// the sampling triangle.
std::vector<std::array<float, 3>> instance_mesh_nnn(int n);

// Triangles drawn for these static meshes at edge length `edge` and mesh N.
uint64_t triangle_count(const std::vector<StaticMesh>& meshes, double edge, int n);

// --- Trimmed patches -------------------------------------------------------

// The points of one span at run time, j = 0..m (m + 1 of them, m >= 1), at
// t_j = span_parameter(span, j, m) from t0 to t1, computed by the caller: u
// its 4D point (patch a's (u0, u1), patch b's (u2, u3)), p its 3D point.
// Both patches of the curve are cut with the same SpanPoints, so the curve
// is drawn bit-identically from both sides. Points 0 and m are the span's
// curve vertices; subdivide_trimmed takes those from the TrimSet (the
// static vertices' uv and CurveVertex::p), not from here.
struct SpanPoints {
    std::vector<std::array<double, 4>> u;
    std::vector<std::array<double, 3>> p;
};

// The segment count m of a span for the curve sample length `curve_edge`:
// max(1, ceil(c / curve_edge)), at most max_m, where c is the larger of the
// chords between the span's ends a and b (4D curve points evaluated in the
// span's own region: the stored curve vertices may have been evaluated in
// another region, of another pair, whose u are other patches' parameters)
// in the pair's a domain (u0, u1) and in its b domain (u2, u3). curve_edge
// must be finite and > 0: otherwise (and for a non-finite chord) the count
// is 1. Both patches of the span ask with the same ends and get the same m.
int span_segments(const std::array<double, 4>& a, const std::array<double, 4>& b, double curve_edge,
                  int max_m = 4096);

// The parameter of point j of m (m >= 1): t0 exactly at j = 0, t1 exactly at
// j = m, else t0 + (t1 - t0) * (j / m); j < 0 gives t0 and j > m t1.
double span_parameter(const trim::Span& s, int j, int m);

// A sampling triangle some of whose corners are curve points: where bit i
// of mask is set, the vertex shader draws q[i] (the point's 3D position,
// computed once in double, rounded to float) instead of evaluating the
// surface at corner i. Other corners have q zero. flip = 1: drawn with the
// patch's normal reversed (a kept region of a subtracted solid).
struct ExplicitTriangle {
    SamplingTriangle t;
    float q[3][3] = {};
    uint32_t mask = 0;
    uint32_t flip = 0;
};

// A CSG object's sampling triangles by instance mesh: nnn with the NNN mesh,
// nn1 (corners 1-2 a whole curve edge) with the NN1 mesh.
struct TrimmedInstances {
    std::vector<ExplicitTriangle> nnn, nn1;
};

// The edge rule's two operations on domain points (used by
// subdivide_trimmed and subdivide_whole; here so the tests can check that
// both are symmetric in a and b to the bit): the parametric length
// sqrt(dx dx + dy dy), and the midpoint 0.5 a + 0.5 b per coordinate.
double edge_length(const std::array<double, 2>& a, const std::array<double, 2>& b);
std::array<double, 2> edge_midpoint(const std::array<double, 2>& a, const std::array<double, 2>& b);

// The edge rule's limits: a triangle still to cut at this depth is emitted
// as it is, and a call stops emitting after max_triangles triangles.
inline constexpr int kMaxCutDepth = 30;
inline constexpr size_t kMaxSamplingTriangles = size_t(1) << 22;

// Appends the sampling triangles of trimmed patch pt of ts, cut by the edge
// rule at parametric length `edge`. points[s] holds span s's points (indexed
// as ts.spans). A simple triangle is cut as it is; a curve triangle first
// becomes the fan (A, q_j, q_{j+1}), j = 0..m-1, over its span's points
// taken from v[1] to v[2] (reversed where !forward): q_0 and q_m are the
// static vertices v[1] and v[2], the others are points[span].u on the
// triangle's side. Corners at a static vertex with a curve vertex, and at
// interior span points, get their mask bit and q; midpoints never do.
// SamplingTriangle::patch is pt.patch; flip is the static triangle's.
// A PatchTrim that is not trimmed appends nothing (a whole patch: see
// subdivide_whole).
// Returns false, and appends what it can, when: edge is not > 0 (NaN, zero,
// negative; +inf cuts nothing), in which case nothing is cut but the fans
// are still made; a triangle or vertex index is out of range, a span's
// points are missing (fewer than 2, or u and p of different lengths) or a
// corner is not finite, in which case that static or fan triangle is left
// out; a triangle is still to cut at depth kMaxCutDepth (emitted uncut); or
// max_triangles triangles have been appended by this call (the rest left
// out, so the patch has holes). Work is bounded by the output cap either way.
bool subdivide_trimmed(const trim::TrimSet& ts, const trim::PatchTrim& pt,
                       const std::vector<SpanPoints>& points, double edge, TrimmedInstances& out,
                       size_t max_triangles = kMaxSamplingTriangles);

// A whole patch of a CSG object (its static mesh, e.g. untrimmed()) cut by
// the same edge rule as the object's trimmed patches: everything to nnn,
// mask 0, flip as given. Returns false as subdivide_trimmed does (edge not
// > 0, an index out of range or a vertex not finite, the depth or output
// cap).
bool subdivide_whole(const StaticMesh& m, double edge, bool flip, TrimmedInstances& out,
                     size_t max_triangles = kMaxSamplingTriangles);

// The NN1 instance mesh: n segments on the edges corner 0-1 and 0-2, one on
// corner 1-2 (the curve edge). Row i = 0..n has the points i / n along both
// long edges, with the same float barycentric pairs as instance_mesh_nnn
// has on its edges; 2n - 1 triangles (a triangle list of 3 (2n - 1)
// vertices), counter-clockwise like the sampling triangle.
std::vector<std::array<float, 3>> instance_mesh_nn1(int n);

// The crack checker: edges of a triangle soup (3 vertices a triangle, each
// vertex `stride` floats of which the first three are its 3D position, as
// the player's transform feedback captures them), matched by the exact bits
// of their endpoints (-0 taken as +0). An open edge is one that no other
// triangle has; a closed surface drawn watertight has none. Edges whose
// endpoints are the same point (the collapsed triangles at a pole) are
// counted apart and never open.
struct EdgeReport {
    uint64_t triangles = 0, edges = 0, open = 0, degenerate = 0;
    uint64_t overshared = 0; // edges on more than two triangles
    // Up to 8 open edges (their two endpoints), for the report: which ones
    // is not specified.
    std::vector<std::array<float, 6>> open_samples;
    // With curve_points: open edges whose two endpoints are both among them
    // (a crack along a CSG seam, where both surfaces draw the same points).
    uint64_t open_on_curves = 0;
};
EdgeReport check_edges(const std::vector<float>& soup, int stride,
                       const std::vector<std::array<float, 3>>* curve_points = nullptr);

} // namespace shapes::tess
