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
// Trimming (domains cut by the baked curves, issue 4's classification and
// constrained triangulation) is not here yet: a patch's static triangles are
// its whole rectangular domain, two triangles.
#pragma once

#include <array>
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
};
EdgeReport check_edges(const std::vector<float>& soup, int stride);

} // namespace shapes::tess
