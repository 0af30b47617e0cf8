// runtime/tess: the triangle count formula of shapes/tess.hpp, and the
// property the player's watertightness inside a patch rests on: every edge
// of the sampling triangles that is not on the domain's border is shared by
// exactly two triangles, with bit-identical endpoints, and so is every edge
// of the instance meshes drawn on them, with the domain points computed as
// the generated vertex shader computes them (b0 p0 + b1 p1 + b2 p2 in float,
// no contraction). For trimmed patches (TessTrim): the span sampling, the
// edge rule's symmetry, two hand-made patches sharing one curve (watertight
// inside each, the same seam segments from both, curve points marked, edges
// short, counter-clockwise, the area kept), the NN1 mesh against the NNN
// mesh, and bounded, reported output on bad input.
#include "shapes/tess.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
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

// --- Trimmed patches: spans, fans, the edge rule, the NN1 mesh --------------

namespace {

namespace trim = shapes::trim;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The edge rule's operations agree from both triangles of an edge, to the
// bit, in double. Planted fault: with the midpoint computed as
// a + 0.5 (b - a), EXPECT_EQ(asymmetric, 0) below fails (for about
// half of these pairs); the float-level checks of the patches below do not
// see it, since the one-ulp differences in double vanish when the corners
// are rounded to float (but for midpoints within an ulp of a float tie).
TEST(TessTrim, EdgeRuleIsSymmetricToTheBit) {
    std::mt19937_64 random(20240611);
    std::uniform_real_distribution<double> unit(-1, 1);
    int asymmetric = 0;
    for (int i = 0; i < 10000; ++i) {
        const double scale = std::pow(10.0, double(i % 7 - 3));
        const std::array<double, 2> a = {unit(random) * scale, unit(random)},
                                    b = {unit(random) * scale, unit(random) * 3};
        const auto ab = edge_midpoint(a, b), ba = edge_midpoint(b, a);
        const bool same = std::bit_cast<uint64_t>(ab[0]) == std::bit_cast<uint64_t>(ba[0]) &&
                          std::bit_cast<uint64_t>(ab[1]) == std::bit_cast<uint64_t>(ba[1]);
        asymmetric += !same;
        EXPECT_EQ(std::bit_cast<uint64_t>(edge_length(a, b)),
                  std::bit_cast<uint64_t>(edge_length(b, a)));
        const auto aa = edge_midpoint(a, a);
        EXPECT_TRUE(aa == a);
    }
    EXPECT_EQ(asymmetric, 0) << "midpoints that differ by the order of their ends";
}

TEST(TessTrim, SpanParameterEndsAreExact) {
    trim::Span s;
    s.t0 = 0.1;
    s.t1 = 0.45; // 0.1 + (0.45 - 0.1) * 1 is 0.44999999999999996
    for (int m : {1, 2, 3, 7, 100}) {
        EXPECT_EQ(span_parameter(s, 0, m), s.t0);
        EXPECT_EQ(span_parameter(s, m, m), s.t1) << m;
        for (int j = 1; j < m; ++j) {
            EXPECT_EQ(span_parameter(s, j, m), s.t0 + (s.t1 - s.t0) * (double(j) / double(m)));
            EXPECT_LT(span_parameter(s, j - 1, m), span_parameter(s, j, m));
        }
    }
}

TEST(TessTrim, SpanSegmentsFromTheLargerChord) {
    // a's chord 0.75, b's chord 2.5 (a 3-4-5 triangle): 10 segments of 0.25.
    std::array<double, 4> a{0.25, 0.5, -1.0, 0.5}, b{1.0, 0.5, 0.5, 2.5};
    EXPECT_EQ(span_segments(a, b, 0.25), 10);
    EXPECT_EQ(span_segments(b, a, 0.25), 10);
    std::swap(a[0], a[2]);
    std::swap(a[1], a[3]);
    std::swap(b[0], b[2]);
    std::swap(b[1], b[3]);
    EXPECT_EQ(span_segments(a, b, 0.25), 10) << "the chord in a's domain is now the larger";
    EXPECT_EQ(span_segments(a, b, 0.3), 9);   // ceil(8.33)
    EXPECT_EQ(span_segments(a, b, 100.0), 1); // never 0
    // The cap.
    EXPECT_EQ(span_segments(a, b, 1e-9), 4096);
    EXPECT_EQ(span_segments(a, b, 1e-9, 100), 100);
    // A curve_edge that is not finite and > 0 gives one segment.
    for (double bad : {0.0, -0.25, std::nan(""), kInf, -kInf})
        EXPECT_EQ(span_segments(a, b, bad), 1) << bad;
    // So does a non-finite chord.
    b[0] = std::nan("");
    EXPECT_EQ(span_segments(a, b, 0.25), 1);
}

// Two patches sharing one span of a curve, t in [0, 1]:
//  - patch 0 (the curve's a, side 0): the unit square less a quarter disk of
//    radius 1/2 about the origin; the curve is the quarter circle, rational
//    so that its ends are exactly (1/2, 0) and (0, 1/2); a curve triangle
//    with apex (0.6, 0.6) over it, run from t = 1 to t = 0 (!forward), and
//    four simple triangles around it;
//  - patch 1 (b, side 1, flipped): the square above the curve
//    (t, 0.3 + 0.4 t (1 - t)); a curve triangle from apex (0.5, 0.8), forward,
//    and three simple triangles.
std::array<double, 4> curve_u(double t) {
    const double d = 1 + t * t;
    return {0.5 * (1 - t * t) / d, t / d, t, 0.3 + 0.4 * t * (1 - t)};
}
std::array<double, 3> curve_p(double t) {
    const auto u = curve_u(t);
    return {2 * u[0] + 0.1, 2 * u[1] - 0.3, 0.7 * t};
}

trim::TrimSet two_patches() {
    trim::TrimSet ts;
    for (double t : {0.0, 1.0}) {
        trim::CurveVertex c;
        c.t = t;
        c.u = curve_u(t);
        c.p = curve_p(t);
        ts.curve_vertices.push_back(c);
    }
    trim::Span s;
    s.t0 = 0;
    s.t1 = 1;
    s.v0 = 0;
    s.v1 = 1;
    ts.spans.push_back(s);
    auto vertex = [&](double u, double v, uint32_t cv = trim::none) {
        trim::Vertex x;
        x.uv = {u, v};
        x.curve_vertex = cv;
        ts.vertices.push_back(x);
    };
    auto triangle = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t span, bool forward,
                        uint8_t side, bool flip) {
        trim::Triangle t;
        t.v = {a, b, c};
        t.span = span;
        t.forward = forward;
        t.side = side;
        t.flip = flip;
        ts.triangles.push_back(t);
    };
    trim::PatchTrim a;
    a.patch = 0;
    a.state = trim::State::trimmed;
    a.first_vertex = 0;
    vertex(0.5, 0, 0);
    vertex(1, 0);
    vertex(1, 1);
    vertex(0, 1);
    vertex(0, 0.5, 1);
    vertex(0.6, 0.6);
    a.vertex_count = 6;
    a.first_triangle = 0;
    triangle(5, 4, 0, 0, false, 0, false);
    triangle(0, 1, 5, trim::none, true, 0, false);
    triangle(1, 2, 5, trim::none, true, 0, false);
    triangle(2, 3, 5, trim::none, true, 0, false);
    triangle(3, 4, 5, trim::none, true, 0, false);
    a.triangle_count = 5;
    trim::PatchTrim b;
    b.patch = 1;
    b.state = trim::State::trimmed;
    b.first_vertex = 6;
    vertex(0, 0.3, 0);
    vertex(1, 0.3, 1);
    vertex(1, 1);
    vertex(0, 1);
    vertex(0.5, 0.8);
    b.vertex_count = 5;
    b.first_triangle = 5;
    triangle(4, 0, 1, 0, true, 1, true);
    triangle(1, 2, 4, trim::none, true, 0, true);
    triangle(2, 3, 4, trim::none, true, 0, true);
    triangle(3, 0, 4, trim::none, true, 0, true);
    b.triangle_count = 4;
    ts.patches = {a, b};
    return ts;
}

SpanPoints span_points(const trim::Span& s, int m) {
    SpanPoints sp;
    for (int j = 0; j <= m; ++j) {
        const double t = span_parameter(s, j, m);
        sp.u.push_back(curve_u(t));
        sp.p.push_back(curve_p(t));
    }
    return sp;
}

using Point3 = std::array<uint32_t, 3>; // the float bits of a 3D point
Point3 bits3(const float q[3]) {
    return {std::bit_cast<uint32_t>(q[0]), std::bit_cast<uint32_t>(q[1]),
            std::bit_cast<uint32_t>(q[2])};
}
Point3 bits3(const std::array<double, 3>& p) {
    const float q[3] = {float(p[0]), float(p[1]), float(p[2])};
    return bits3(q);
}
using Segment = std::pair<Point3, Point3>;
Segment undirected3(Point3 a, Point3 b) {
    return a < b ? Segment{a, b} : Segment{b, a};
}

double signed_area(const SamplingTriangle& t) {
    return 0.5 * ((double(t.p[1][0]) - t.p[0][0]) * (double(t.p[2][1]) - t.p[0][1]) -
                  (double(t.p[2][0]) - t.p[0][0]) * (double(t.p[1][1]) - t.p[0][1]));
}
double float_length(const float a[2], const float b[2]) {
    return std::hypot(double(b[0]) - a[0], double(b[1]) - a[1]);
}
// Shoelace over the float-rounded points (the domain the floats can tile).
double polygon_area(const std::vector<std::array<double, 2>>& p) {
    double a = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        const auto& x = p[i];
        const auto& y = p[(i + 1) % p.size()];
        a += double(float(x[0])) * double(float(y[1])) - double(float(y[0])) * double(float(x[1]));
    }
    return 0.5 * a;
}

// The properties (a)-(f) of one patch's output; returns its curve edges as
// 3D segments.
std::vector<Segment> check_trimmed_patch(const trim::TrimSet& ts, const trim::PatchTrim& pt,
                                         const SpanPoints& sp, double edge,
                                         const TrimmedInstances& out) {
    const PatchDomain unit{{0, 0}, {1, 1}};
    const int m = int(sp.u.size()) - 1;
    const trim::Span& span = ts.spans[0];
    // The patch's curve points: domain bits -> 3D bits.
    std::map<Point, Point3> curve_points;
    std::set<Segment> want_curve;
    int side = -1;
    for (uint32_t i = 0; i < pt.triangle_count; ++i) {
        const trim::Triangle& t = ts.triangles[pt.first_triangle + i];
        if (t.span == trim::none) continue;
        side = t.side;
    }
    EXPECT_GE(side, 0);
    for (int j = 0; j <= m; ++j) {
        auto on_side = [&](const auto& u) {
            return std::array<double, 2>{u[2 * side], u[2 * side + 1]};
        };
        const std::array<double, 2> uv = j == 0   ? on_side(ts.curve_vertices[span.v0].u)
                                         : j == m ? on_side(ts.curve_vertices[span.v1].u)
                                                  : on_side(sp.u[j]);
        const auto& p = j == 0   ? ts.curve_vertices[span.v0].p
                        : j == m ? ts.curve_vertices[span.v1].p
                                 : sp.p[j];
        curve_points[bits(float(uv[0]), float(uv[1]))] = bits3(p);
        if (j > 0) {
            const auto& prev = j == 1 ? ts.curve_vertices[span.v0].p : sp.p[j - 1];
            want_curve.insert(undirected3(bits3(prev), bits3(p)));
        }
    }
    // Every triangle: patch, flip, orientation (f), curve-point corners (d).
    std::vector<std::array<Point, 3>> tris;
    double area = 0;
    std::set<Edge> curve_domain_edges;
    std::vector<Segment> curve3;
    const bool flip = ts.triangles[pt.first_triangle].flip;
    auto visit = [&](const ExplicitTriangle& x, bool nn1) {
        EXPECT_EQ(x.t.patch, int32_t(pt.patch));
        EXPECT_EQ(x.flip, flip ? 1u : 0u);
        const double a = signed_area(x.t);
        EXPECT_GT(a, 0) << "clockwise or degenerate"; // (f)
        area += a;
        std::array<Point, 3> c;
        for (int v = 0; v < 3; ++v) {
            c[v] = bits(x.t.p[v][0], x.t.p[v][1]);
            const auto it = curve_points.find(c[v]);
            const bool curve = it != curve_points.end();
            EXPECT_EQ(bool(x.mask & (1u << v)), curve) << "corner " << v; // (d)
            const float zero[3] = {0, 0, 0};
            EXPECT_EQ(bits3(x.q[v]), curve ? it->second : bits3(zero)) << "corner " << v;
        }
        EXPECT_EQ(x.mask & ~7u, 0u);
        tris.push_back(c);
        // (e): every edge at most `edge` but the curve edge, corners 1-2 of nn1.
        for (int e = 0; e < 3; ++e) {
            if (nn1 && e == 1) continue;
            EXPECT_LE(float_length(x.t.p[e], x.t.p[(e + 1) % 3]), edge * (1 + 1e-6));
        }
        for (int e = 0; e < 3; ++e) {
            const bool curve_edge =
                (x.mask >> e & 1) && (x.mask >> (e + 1) % 3 & 1) &&
                want_curve.count(undirected3(bits3(x.q[e]), bits3(x.q[(e + 1) % 3])));
            EXPECT_EQ(curve_edge, nn1 && e == 1) << "a curve edge not as nn1 corners 1-2";
        }
        if (nn1) {
            curve3.push_back(undirected3(bits3(x.q[1]), bits3(x.q[2])));
            curve_domain_edges.insert(undirected(c[1], c[2]));
        }
    };
    for (const auto& x : out.nnn) visit(x, false);
    for (const auto& x : out.nn1) visit(x, true);
    // (a): interior edges twice, the square's border and the curve once.
    for (const auto& [e, n] : edge_counts(tris)) {
        if (on_border(e, unit) || curve_domain_edges.count(e))
            EXPECT_EQ(n, 1);
        else
            EXPECT_EQ(n, 2) << "an open or T-junction edge inside the patch";
    }
    // (b): the area of the simple triangles and of the fans' polygons.
    double want = 0;
    for (uint32_t i = 0; i < pt.triangle_count; ++i) {
        const trim::Triangle& t = ts.triangles[pt.first_triangle + i];
        auto uv = [&](uint32_t v) { return ts.vertices[pt.first_vertex + v].uv; };
        std::vector<std::array<double, 2>> poly = {uv(t.v[0]), uv(t.v[1])};
        if (t.span != trim::none)
            for (int j = 1; j < m; ++j) {
                const auto& u = sp.u[t.forward ? j : m - j];
                poly.push_back({u[2 * t.side], u[2 * t.side + 1]});
            }
        poly.push_back(uv(t.v[2]));
        want += polygon_area(poly);
    }
    EXPECT_NEAR(area, want, 1e-12 * want);
    // (c), this side: the curve edges are the span's m segments, once each.
    EXPECT_EQ(curve3.size(), size_t(m));
    EXPECT_EQ(std::set<Segment>(curve3.begin(), curve3.end()), want_curve);
    return curve3;
}

} // namespace

TEST(TessTrim, TwoPatchesShareTheirCurveBitForBit) {
    const trim::TrimSet ts = two_patches();
    for (double edge : {0.5, 0.3, 0.1, 0.037})
        for (int n : {2, 3, 8}) {
            SCOPED_TRACE("edge " + std::to_string(edge) + " N " + std::to_string(n));
            const int m = span_segments(ts.curve_vertices[ts.spans[0].v0].u,
                                        ts.curve_vertices[ts.spans[0].v1].u, edge / n);
            EXPECT_EQ(m, int(std::ceil(1.0 / (edge / n)))); // b's chord, 1, is the larger
            const std::vector<SpanPoints> points = {span_points(ts.spans[0], m)};
            std::vector<Segment> curve[2];
            for (int p = 0; p < 2; ++p) {
                TrimmedInstances out;
                ASSERT_TRUE(subdivide_trimmed(ts, ts.patches[p], points, edge, out));
                EXPECT_EQ(out.nn1.size(), size_t(m));
                curve[p] = check_trimmed_patch(ts, ts.patches[p], points[0], edge, out);
                std::sort(curve[p].begin(), curve[p].end());
            }
            EXPECT_EQ(curve[0], curve[1]) << "the seam differs between the two patches"; // (c)
        }
}

TEST(TessTrim, PatchesThatAreNotTrimmedAppendNothing) {
    trim::TrimSet ts = two_patches();
    const std::vector<SpanPoints> points = {span_points(ts.spans[0], 4)};
    for (trim::State s : {trim::State::dropped, trim::State::whole}) {
        ts.patches[0].state = s;
        TrimmedInstances out;
        EXPECT_TRUE(subdivide_trimmed(ts, ts.patches[0], points, 0.1, out));
        EXPECT_TRUE(out.nnn.empty() && out.nn1.empty());
    }
}

TEST(TessTrim, WholePatchByTheEdgeRule) {
    for (const PatchDomain& d : kDomains) {
        const double diag = std::hypot(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
        for (double f : {0.5, 1.0, 3.7, 20.0}) {
            const double edge = diag / f;
            TrimmedInstances out;
            ASSERT_TRUE(subdivide_whole(untrimmed(3, d), edge, true, out));
            EXPECT_TRUE(out.nn1.empty());
            std::vector<std::array<Point, 3>> tris;
            double area = 0;
            for (const auto& x : out.nnn) {
                EXPECT_EQ(x.t.patch, 3);
                EXPECT_EQ(x.mask, 0u);
                EXPECT_EQ(x.flip, 1u);
                EXPECT_GT(signed_area(x.t), 0);
                area += signed_area(x.t);
                for (int e = 0; e < 3; ++e)
                    EXPECT_LE(float_length(x.t.p[e], x.t.p[(e + 1) % 3]), edge * (1 + 1e-6));
                tris.push_back({bits(x.t.p[0][0], x.t.p[0][1]), bits(x.t.p[1][0], x.t.p[1][1]),
                                bits(x.t.p[2][0], x.t.p[2][1])});
            }
            for (const auto& [e, n] : edge_counts(tris)) EXPECT_EQ(n, on_border(e, d) ? 1 : 2);
            const double want = (d.hi[0] - d.lo[0]) * (d.hi[1] - d.lo[1]);
            EXPECT_NEAR(area, want, 1e-5 * want);
        }
    }
}

TEST(TessTrim, InstanceMeshNN1SharesTheNNNEdgePoints) {
    for (int n : {1, 2, 3, 5, 8, 16}) {
        const auto nnn = instance_mesh_nnn(n);
        const auto nn1 = instance_mesh_nn1(n);
        ASSERT_EQ(nn1.size(), size_t(3 * (2 * n - 1)));
        using Bary = std::array<uint32_t, 3>;
        auto b = [](const std::array<float, 3>& x) {
            return Bary{std::bit_cast<uint32_t>(x[0]), std::bit_cast<uint32_t>(x[1]),
                        std::bit_cast<uint32_t>(x[2])};
        };
        // The points on each edge (the weight of the opposite corner 0).
        std::set<Bary> nnn_edge[3], nn1_edge[3];
        for (const auto& x : nnn)
            for (int e = 0; e < 3; ++e)
                if (x[(e + 2) % 3] == 0.0f) nnn_edge[e].insert(b(x));
        for (const auto& x : nn1)
            for (int e = 0; e < 3; ++e)
                if (x[(e + 2) % 3] == 0.0f) nn1_edge[e].insert(b(x));
        EXPECT_EQ(nn1_edge[0], nnn_edge[0]) << "edge 0-1, n " << n;
        EXPECT_EQ(nn1_edge[2], nnn_edge[2]) << "edge 2-0, n " << n;
        EXPECT_EQ(nn1_edge[0].size(), size_t(n + 1));
        EXPECT_EQ(nn1_edge[1].size(), 2u) << "the curve edge is one segment";
        // Area 1/2 in (b1, b2), every triangle counter-clockwise, edges shared.
        double area = 0;
        std::map<std::pair<Bary, Bary>, int> count;
        for (size_t i = 0; i < nn1.size(); i += 3) {
            const auto &p = nn1[i], &q = nn1[i + 1], &r = nn1[i + 2];
            const double a = 0.5 * ((double(q[1]) - p[1]) * (double(r[2]) - p[2]) -
                                    (double(r[1]) - p[1]) * (double(q[2]) - p[2]));
            EXPECT_GT(a, 0);
            area += a;
            for (int e = 0; e < 3; ++e) {
                Bary x = b(nn1[i + e]), y = b(nn1[i + (e + 1) % 3]);
                if (y < x) std::swap(x, y);
                ++count[{x, y}];
            }
        }
        EXPECT_NEAR(area, 0.5, 1e-6);
        int once = 0;
        for (const auto& [e, k] : count) {
            EXPECT_LE(k, 2);
            once += k == 1;
        }
        EXPECT_EQ(once, 2 * n + 1) << "n on each long edge, 1 on the curve edge";
    }
}

TEST(TessTrim, EdgeRuleTerminatesOnBadInput) {
    // A NaN vertex: its triangle is left out and reported; the other is cut.
    StaticMesh nan_mesh = untrimmed(0, {{0, 0}, {1, 1}});
    nan_mesh.vertices[2][0] = std::nan("");
    TrimmedInstances out;
    EXPECT_FALSE(subdivide_whole(nan_mesh, 0.25, false, out));
    EXPECT_EQ(out.nnn.size(), size_t(32)); // (0, 1, 3) into 32, as below
    TrimmedInstances good;
    EXPECT_TRUE(subdivide_whole(untrimmed(0, {{0, 0}, {1, 1}}), 0.25, false, good));
    EXPECT_EQ(good.nnn.size(), size_t(64));
    // A huge triangle stops at the output cap, reported.
    StaticMesh huge;
    huge.vertices = {{0, 0}, {1e300, 0}, {0, 1e300}};
    huge.triangles = {StaticTriangle{{0, 1, 2}}};
    TrimmedInstances big;
    EXPECT_FALSE(subdivide_whole(huge, 1e-3, false, big, 5000));
    EXPECT_EQ(big.nnn.size(), size_t(5000));
    // So does an edge far below what the depth cap allows (2^-30 of the
    // static edges).
    StaticMesh fine = untrimmed(0, {{0, 0}, {1, 1}});
    TrimmedInstances deep;
    EXPECT_FALSE(subdivide_whole(fine, 1e-300, false, deep, 5000));
    EXPECT_LE(deep.nnn.size(), size_t(5000));
    // An edge that is not > 0 cuts nothing, reported; +inf cuts nothing, fine.
    for (double bad : {0.0, -1.0, std::nan("")}) {
        TrimmedInstances o;
        EXPECT_FALSE(subdivide_whole(untrimmed(0, {{0, 0}, {1, 1}}), bad, false, o));
        EXPECT_EQ(o.nnn.size(), 2u);
    }
    TrimmedInstances inf;
    EXPECT_TRUE(subdivide_whole(untrimmed(0, {{0, 0}, {1, 1}}), kInf, false, inf));
    EXPECT_EQ(inf.nnn.size(), 2u);
}

TEST(TessTrim, BadSpanPointsAreReported) {
    const trim::TrimSet ts = two_patches();
    const int m = 8;
    std::vector<SpanPoints> points = {span_points(ts.spans[0], m)};
    TrimmedInstances ok;
    ASSERT_TRUE(subdivide_trimmed(ts, ts.patches[0], points, 0.1, ok));
    // A NaN interior point: its two fan triangles are left out.
    points[0].u[3][0] = std::nan("");
    TrimmedInstances nan;
    EXPECT_FALSE(subdivide_trimmed(ts, ts.patches[0], points, 0.1, nan));
    EXPECT_EQ(nan.nn1.size(), size_t(m - 2));
    for (const auto& x : nan.nnn)
        for (int v = 0; v < 3; ++v) EXPECT_FALSE(std::isnan(x.t.p[v][0]));
    // Missing points: the curve triangle is left out, the simple ones stay.
    TrimmedInstances none;
    EXPECT_FALSE(subdivide_trimmed(ts, ts.patches[0], {}, 0.1, none));
    EXPECT_TRUE(none.nn1.empty());
    EXPECT_FALSE(none.nnn.empty());
    // A curve edge much longer than `edge`: the triangle on it always has an
    // edge of at least half its length, so the cutting stops at the depth
    // cap, reported, with a bounded output.
    points = {span_points(ts.spans[0], 1)};
    TrimmedInstances deep;
    EXPECT_FALSE(subdivide_trimmed(ts, ts.patches[1], points, 0.1, deep));
    EXPECT_EQ(deep.nn1.size(), 1u);
    EXPECT_LT(deep.nnn.size(), size_t(100000));
}
