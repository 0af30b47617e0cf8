// runtime/tess: the triangle count formula of shapes/tess.hpp, and the
// property the player's watertightness inside a patch rests on: every edge
// of the sampling triangles that is not on the domain's border is shared by
// exactly two triangles, with bit-identical endpoints, and so is every edge
// of the instance meshes drawn on them, with the domain points computed as
// the generated vertex shader computes them (b0 p0 + b1 p1 + b2 p2 in float,
// no contraction).
#include "shapes/tess.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <map>
#include <utility>

using namespace shapes::tess;

namespace {

using Point = std::pair<uint32_t, uint32_t>; // the float bits of (u, v)
Point bits(float u, float v) {
    return {std::bit_cast<uint32_t>(u), std::bit_cast<uint32_t>(v)};
}
using Edge = std::pair<Point, Point>;
Edge undirected(Point a, Point b) {
    return a < b ? Edge{a, b} : Edge{b, a};
}

// How many times each undirected edge occurs among the triangles.
template <class Triangles> std::map<Edge, int> edge_counts(const Triangles& tris) {
    std::map<Edge, int> count;
    for (const auto& t : tris)
        for (int e = 0; e < 3; ++e) ++count[undirected(t[e], t[(e + 1) % 3])];
    return count;
}

std::vector<std::array<Point, 3>> corners(const std::vector<SamplingTriangle>& s) {
    std::vector<std::array<Point, 3>> out;
    for (const auto& t : s)
        out.push_back(
            {bits(t.p[0][0], t.p[0][1]), bits(t.p[1][0], t.p[1][1]), bits(t.p[2][0], t.p[2][1])});
    return out;
}

bool on_border(const Edge& e, const PatchDomain& d) {
    const float u0 = float(d.lo[0]), u1 = float(d.hi[0]), v0 = float(d.lo[1]), v1 = float(d.hi[1]);
    auto u = [](Point p) { return std::bit_cast<float>(p.first); };
    auto v = [](Point p) { return std::bit_cast<float>(p.second); };
    return (u(e.first) == u0 && u(e.second) == u0) || (u(e.first) == u1 && u(e.second) == u1) ||
           (v(e.first) == v0 && v(e.second) == v0) || (v(e.first) == v1 && v(e.second) == v1);
}

const PatchDomain kDomains[] = {
    {{0, 0}, {1, 1}},
    {{0, 0}, {3.141592653589793, 6.283185307179586}},
    {{-0.3, 1.7}, {0.45, 1.9}},
    {{1e-3, -2e4}, {2e-3, -1.99e4}},
};

} // namespace

TEST(Tess, TriangleCountIsTwoKSquaredNSquared) {
    for (const PatchDomain& d : kDomains)
        for (double f : {0.5, 1.0, 3.7, 20.0})
            for (int n : {1, 2, 5}) {
                const StaticMesh m = untrimmed(7, d);
                const double edge = std::hypot(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]) / f;
                const int k = cut_count(m, edge);
                const double diag = std::hypot(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
                EXPECT_EQ(k, std::max(1, int(std::ceil(diag / edge)))) << edge;
                std::vector<SamplingTriangle> s;
                subdivide(m, k, s);
                EXPECT_EQ(s.size(), size_t(2 * k * k));
                for (const auto& t : s) EXPECT_EQ(t.patch, 7);
                EXPECT_EQ(triangle_count({m}, edge, n), uint64_t(2 * k * k) * uint64_t(n * n));
                EXPECT_EQ(instance_mesh_nnn(n).size(), size_t(3 * n * n));
            }
}

TEST(Tess, SamplingTrianglesCoverTheDomain) {
    for (const PatchDomain& d : kDomains) {
        const StaticMesh m = untrimmed(0, d);
        std::vector<SamplingTriangle> s;
        subdivide(m, 9, s);
        double area = 0;
        for (const auto& t : s) {
            const double a = (double(t.p[1][0]) - t.p[0][0]) * (double(t.p[2][1]) - t.p[0][1]) -
                             (double(t.p[2][0]) - t.p[0][0]) * (double(t.p[1][1]) - t.p[0][1]);
            EXPECT_GT(a, 0) << "clockwise or degenerate";
            area += 0.5 * a;
        }
        const double want = (d.hi[0] - d.lo[0]) * (d.hi[1] - d.lo[1]);
        EXPECT_NEAR(area, want, 1e-5 * want);
    }
}

TEST(Tess, InteriorEdgesAreSharedBitForBit) {
    for (const PatchDomain& d : kDomains)
        for (int k : {1, 2, 7, 16}) {
            const StaticMesh m = untrimmed(0, d);
            std::vector<SamplingTriangle> s;
            subdivide(m, k, s);
            int border = 0;
            for (const auto& [e, n] : edge_counts(corners(s))) {
                if (on_border(e, d)) {
                    EXPECT_EQ(n, 1);
                    ++border;
                } else {
                    EXPECT_EQ(n, 2)
                        << "an open or T-junction edge inside the patch (k " << k << ")";
                }
            }
            EXPECT_EQ(border, 4 * k);
        }
}

// A fan about an off-centre point: its triangles share edges 2-4 and 3-4 in
// opposite directions (4 -> 2 in one, 2 -> 4 in the other), which the
// untrimmed rectangle's two triangles never do.
TEST(Tess, EdgesAskedBothWaysAreSharedBitForBit) {
    StaticMesh fan;
    fan.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.37, 0.61}};
    fan.triangles = {StaticTriangle{{0, 1, 4}}, StaticTriangle{{1, 2, 4}},
                     StaticTriangle{{4, 2, 3}}, StaticTriangle{{3, 0, 4}}};
    const PatchDomain unit{{0, 0}, {1, 1}};
    for (int k : {1, 2, 7, 16}) {
        std::vector<SamplingTriangle> s;
        subdivide(fan, k, s);
        EXPECT_EQ(s.size(), size_t(4 * k * k));
        int border = 0;
        for (const auto& [e, n] : edge_counts(corners(s))) {
            if (on_border(e, unit)) {
                EXPECT_EQ(n, 1);
                ++border;
            } else {
                EXPECT_EQ(n, 2) << "an open or T-junction edge inside the patch (k " << k << ")";
            }
        }
        EXPECT_EQ(border, 4 * k);
    }
}

TEST(Tess, InstanceMeshEdgesAreSharedBitForBitOnTheDomain) {
    const PatchDomain d = kDomains[1];
    for (int n : {1, 3, 4, 7})
        for (int k : {1, 3, 5}) {
            const StaticMesh m = untrimmed(0, d);
            std::vector<SamplingTriangle> s;
            subdivide(m, k, s);
            const auto mesh = instance_mesh_nnn(n);
            std::vector<std::array<Point, 3>> tris;
            for (const auto& t : s)
                for (size_t i = 0; i < mesh.size(); i += 3) {
                    std::array<Point, 3> tri;
                    for (int c = 0; c < 3; ++c) {
                        const auto& b = mesh[i + c];
                        // The vertex shader's sum, left to right, each product rounded.
                        volatile float u0 = b[0] * t.p[0][0], u1 = b[1] * t.p[1][0],
                                       u2 = b[2] * t.p[2][0];
                        volatile float v0 = b[0] * t.p[0][1], v1 = b[1] * t.p[1][1],
                                       v2 = b[2] * t.p[2][1];
                        volatile float us = u0 + u1, vs = v0 + v1;
                        tri[c] = bits(us + u2, vs + v2);
                    }
                    tris.push_back(tri);
                }
            // Points on the border need not be exactly on it (b1 pi + b2 pi is
            // not pi), so the border is counted, not matched: 4 k n edges once,
            // each near the border, and every other edge twice.
            int once = 0;
            auto near_border = [&](Point p) {
                const double u = std::bit_cast<float>(p.first), v = std::bit_cast<float>(p.second);
                const double tol = 1e-6 * (d.hi[0] - d.lo[0] + d.hi[1] - d.lo[1]);
                return std::fabs(u - d.lo[0]) < tol || std::fabs(u - d.hi[0]) < tol ||
                       std::fabs(v - d.lo[1]) < tol || std::fabs(v - d.hi[1]) < tol;
            };
            for (const auto& [e, count] : edge_counts(tris)) {
                ASSERT_LE(count, 2) << "n " << n << " k " << k;
                if (count == 1) {
                    ++once;
                    EXPECT_TRUE(near_border(e.first) && near_border(e.second))
                        << "an open edge inside the patch: n " << n << " k " << k;
                }
            }
            EXPECT_EQ(once, 4 * k * n) << "n " << n << " k " << k;
        }
}

// The crack checker on hand-made soups: a closed tetrahedron has no open
// edge; moved by one ulp, one vertex of one triangle opens three edges of
// it and of its neighbours; -0 and +0 are one coordinate.
TEST(Tess, CheckEdgesFindsOpenEdges) {
    const float P[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    auto soup = [&](bool nudge, bool negative_zero) {
        std::vector<float> s;
        for (int f = 0; f < 4; ++f)
            for (int v = 0; v < 3; ++v) {
                for (int c = 0; c < 3; ++c) {
                    float x = P[faces[f][v]][c];
                    if (negative_zero && f == 2 && x == 0.0f) x = -0.0f;
                    if (nudge && f == 1 && faces[f][v] == 3 && c == 2) x = std::nextafter(x, 2.0f);
                    s.push_back(x);
                }
                s.insert(s.end(), {0.0f, 0.0f, 1.0f}); // a normal, ignored
            }
        return s;
    };
    const EdgeReport closed = check_edges(soup(false, false), 6);
    EXPECT_EQ(closed.triangles, 4u);
    EXPECT_EQ(closed.edges, 6u);
    EXPECT_EQ(closed.open, 0u);
    const EdgeReport signed_zero = check_edges(soup(false, true), 6);
    EXPECT_EQ(signed_zero.open, 0u);
    const EdgeReport nudged = check_edges(soup(true, false), 6);
    EXPECT_EQ(nudged.open, 4u); // face 1's two edges at the moved vertex, and their partners
    std::vector<float> degenerate = {0, 0, 0, 1, 0, 0, 1, 0, 0};
    const EdgeReport d = check_edges(degenerate, 3);
    EXPECT_EQ(d.degenerate, 1u);
    EXPECT_EQ(d.open, 0u); // its two other edges are one edge, twice
}
