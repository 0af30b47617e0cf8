// The trimming (bake::trim_object, shapes/trim.hpp) and the run-time cutting
// of its domains (shapes/tess.hpp) on scenes whose result has a known volume.
// Each scene is baked and trimmed once per process; then, as the player draws
// it (compiler/driver/csg_draw.cpp, with the scene's generated point kernels
// instead of the IR):
//  1. the volume of the tessellated result by the divergence theorem against
//     the analytic volume, at the parametric edge lengths 0.25, 0.125 and
//     0.0625 with mesh N = 4 (curve points every edge / N along the spans):
//     the error is below a bound at 0.125 and falls as the edge halves, and
//     leaving out one kept patch breaks the bound (the check can fail);
//  2. each patch's classification (dropped, whole, trimmed; flipped or not)
//     as the CSG rules give it: union keeps A outside B and B outside A,
//     intersection each inside the other, difference A - B keeps A outside B
//     and B inside A, flipped;
//  3. watertight seams: every curve edge of a sampling triangle (the NN1
//     triangles' corners 1-2, drawn at their explicit 3D points) is drawn by
//     exactly two patches of one CSG pair, with the same bits and opposite
//     orientations;
//  4. bake::winding_number and bake::solid_volume at known values.
//
// The drawn surface, as the vertex shader gives it: every ExplicitTriangle
// with its instance mesh (NNN, or NN1 for a triangle with a curve edge as
// corners 1-2), a vertex at barycentric b being q[i] where b[i] == 1 and
// mask bit i is set (the shader's test), else the patch at b0 p0 + b1 p1 +
// b2 p2 of the float domain corners (evaluated here in double). Its oriented
// volume is the sum of dot(a, b x c) / 6 over the triangles (a, b, c), each
// counter-clockwise in (u, v), so facing Pu x Pv: the sign is reversed where
// the patch's outward normal is -(Pu x Pv) (PatchDesc::flip) and again where
// the triangle is kept flipped (ExplicitTriangle::flip).
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "scene_code.hpp"
#include "shapes/bake.hpp"
#include "shapes/tess.hpp"

namespace {

using namespace shapes;
using namespace shapes::test;
using V3 = std::array<double, 3>;

// ---------------------------------------------------------------- quadrature

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the
// Chebyshev-like guesses; converged to rounding for n up to a few hundred).
struct GaussLegendre {
    std::vector<double> x, w;
    explicit GaussLegendre(int n) : x(size_t(n)), w(size_t(n)) {
        for (int i = 0; i < n; ++i) {
            double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1, p1 = z;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                    p0 = p1, p1 = p2;
                }
                dp = n * (z * p1 - p0) / (z * z - 1);
                const double dz = p1 / dp;
                z -= dz;
                if (std::fabs(dz) < 1e-16) break;
            }
            x[size_t(i)] = z;
            w[size_t(i)] = 2 / ((1 - z * z) * dp * dp);
        }
    }
    template <class F> double integrate(double a, double b, F f) const {
        double s = 0;
        for (size_t i = 0; i < x.size(); ++i) s += w[i] * f(0.5 * (a + b) + 0.5 * (b - a) * x[i]);
        return 0.5 * (b - a) * s;
    }
};

// The integral of f over [a, b], Gauss-Legendre of order n and 2n, doubling
// n (up to 512) until the two agree to 1e-15 relative: f is analytic on
// [a, b] in every use here, so the error falls exponentially with n.
template <class F> double integral(double a, double b, F f, int n = 16) {
    double prev = GaussLegendre(n).integrate(a, b, f);
    for (n *= 2; n <= 512; n *= 2) {
        const double next = GaussLegendre(n).integrate(a, b, f);
        if (std::fabs(next - prev) <= 1e-15 * std::fabs(next)) return next;
        prev = next;
    }
    ADD_FAILURE() << "quadrature did not converge";
    return prev;
}

// The volume common to the cylinders x^2 + y^2 <= R^2 (along Z) and
// y^2 + z^2 <= rho^2 (along X), rho <= R, both long enough: at height y the
// cross-section is the rectangle |x| <= sqrt(R^2 - y^2), |z| <= sqrt(rho^2 -
// y^2), so V = int_{-rho}^{rho} 4 sqrt(R^2 - y^2) sqrt(rho^2 - y^2) dy, and
// with y = rho sin t, V = 4 rho^2 int_{-pi/2}^{pi/2} sqrt(R^2 - rho^2 sin^2 t)
// cos^2 t dt, an analytic integrand (16 R^3 / 3 at rho = R).
double cylinders_common_volume(double R, double rho) {
    return 4 * rho * rho * integral(-M_PI / 2, M_PI / 2, [&](double t) {
               const double s = std::sin(t), c = std::cos(t);
               return std::sqrt(R * R - rho * rho * s * s) * c * c;
           });
}

// The volume a vertical cylinder of radius rho < r centred on the tube's
// centre circle (at (R, 0)) removes from the torus of ring radius R and tube
// radius r. Above a point at distance w from the Z axis the torus is the
// segment |z| <= sqrt(r^2 - (w - R)^2), so the volume is the integral of
// 2 sqrt(r^2 - (w - R)^2) over the hole's disc. In polar coordinates about
// the hole's centre, (R + s cos f, s sin f): w^2 = R^2 + 2 R s cos f + s^2 and
// w - R = (2 R s cos f + s^2) / (w + R) (no cancellation). The integrand is
// analytic in (x, y) on the disc (|w - R| <= rho < r), so its mean over f is
// an analytic function of s, and Gauss-Legendre in f (over the period) and in
// s both converge exponentially; integral() checks that they did.
double torus_hole_volume(double R, double r, double rho) {
    return integral(0, rho, [&](double s) {
        return s * integral(0, 2 * M_PI, [&](double f) {
                   const double w = std::sqrt(R * R + 2 * R * s * std::cos(f) + s * s);
                   const double d = (2 * R * s * std::cos(f) + s * s) / (w + R);
                   return 2 * std::sqrt(r * r - d * d);
               });
    });
}

// ---------------------------------------------------------------- the scenes

struct Trimmed {
    const SceneCode* code = nullptr;
    bake::Module module;
    bake::ObjectResult object;
    bake::TrimResult trim;
    double bake_s = 0, trim_s = 0;
};

// The scene baked and trimmed, once per process (nullptr, with a failure,
// when either did not succeed: nothing is papered over).
const Trimmed* trimmed(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Trimmed>> cache;
    if (const auto it = cache.find(name); it != cache.end()) return it->second.get();
    std::unique_ptr<Trimmed>& slot = cache[name];
    auto t = std::make_unique<Trimmed>();
    t->code = find_scene_code(name);
    if (!t->code) {
        ADD_FAILURE() << "no generated code for scene " << name;
        return nullptr;
    }
    t->module = t->code->module();
    const auto t0 = std::chrono::steady_clock::now();
    bake::Result r = bake::bake(t->module);
    const auto t1 = std::chrono::steady_clock::now();
    if (r.objects.size() != 1) {
        ADD_FAILURE() << name << ": " << r.objects.size() << " baked objects, expected 1";
        return nullptr;
    }
    t->object = std::move(r.objects[0]);
    if (!t->object.unresolved.empty()) {
        std::string all;
        for (const bake::Diagnostic& d : t->object.unresolved) all += "\n  " + d.to_string();
        ADD_FAILURE() << name << ": the bake left " << t->object.unresolved.size()
                      << " unresolved pairs:" << all;
        return nullptr;
    }
    t->trim = bake::trim_object(t->module, t->object.object, t->object.curves);
    const auto t2 = std::chrono::steady_clock::now();
    if (!t->trim.diagnostics.empty() || t->trim.trim.empty()) {
        std::string all;
        for (const std::string& d : t->trim.diagnostics) all += "\n  " + d;
        ADD_FAILURE() << name << ": trim_object failed:" << all;
        return nullptr;
    }
    t->bake_s = std::chrono::duration<double>(t1 - t0).count();
    t->trim_s = std::chrono::duration<double>(t2 - t1).count();
    const bake::TrimStats& s = t->trim.stats;
    std::printf("[ %s ] bake %.2f s, trim %.2f s: %zu patches (%zu whole, %zu dropped, %zu "
                "trimmed), %zu spans, %zu curve and %zu simple triangles\n",
                name.c_str(), t->bake_s, t->trim_s, s.patches, s.whole, s.dropped, s.trimmed,
                s.spans, s.curve_triangles, s.simple_triangles);
    slot = std::move(t);
    return slot.get();
}

// ---------------------------------------------------------------- drawing

// The span points at curve sample length curve_edge, as csg_draw.cpp
// computes them: the ends from the stored curve vertices, the others by the
// run-time evaluator.
// Region -> curve.
std::vector<uint32_t> region_curves(const curve::CurveSet& cs) {
    std::vector<uint32_t> out(cs.regions.size(), 0);
    for (uint32_t c = 0; c < cs.curves.size(); ++c)
        for (uint32_t r = 0; r < cs.curves[c].region_count; ++r)
            out[cs.curves[c].first_region + r] = c;
    return out;
}

// The segment count of span s, from its ends evaluated in its own region
// (as csg_draw.cpp asks: a stored curve vertex may hold another region's,
// another pair's, 4D point).
int segments(const Trimmed& t, const std::vector<uint32_t>& curve_of, const trim::Span& sp,
             double curve_edge) {
    const curve::CurveSet& cs = t.object.curves;
    const curve::CurvePoint e0 = t.code->evaluate(cs, curve_of[sp.region], sp.region, sp.t0);
    const curve::CurvePoint e1 = t.code->evaluate(cs, curve_of[sp.region], sp.region, sp.t1);
    EXPECT_EQ(e0.status, curve::Status::Converged) << "span end at " << sp.t0;
    EXPECT_EQ(e1.status, curve::Status::Converged) << "span end at " << sp.t1;
    return tess::span_segments(e0.u, e1.u, curve_edge);
}

std::vector<tess::SpanPoints> span_points(const Trimmed& t, double curve_edge) {
    const trim::TrimSet& ts = t.trim.trim;
    const curve::CurveSet& cs = t.object.curves;
    const std::vector<uint32_t> curve_of = region_curves(cs);
    std::vector<tess::SpanPoints> points(ts.spans.size());
    int failures = 0;
    for (size_t s = 0; s < ts.spans.size(); ++s) {
        const trim::Span& sp = ts.spans[s];
        const int m = segments(t, curve_of, sp, curve_edge);
        tess::SpanPoints& out = points[s];
        out.u.resize(size_t(m) + 1);
        out.p.resize(size_t(m) + 1);
        out.u[0] = ts.curve_vertices[sp.v0].u, out.p[0] = ts.curve_vertices[sp.v0].p;
        out.u[size_t(m)] = ts.curve_vertices[sp.v1].u;
        out.p[size_t(m)] = ts.curve_vertices[sp.v1].p;
        for (int j = 1; j < m; ++j) {
            const double c = tess::span_parameter(sp, j, m);
            const curve::CurvePoint cp = t.code->evaluate(cs, curve_of[sp.region], sp.region, c);
            if (cp.status != curve::Status::Converged && failures++ < 5)
                ADD_FAILURE() << "span " << s << ": the curve point at " << c << " of region "
                              << sp.region << " did not converge";
            out.u[size_t(j)] = cp.u, out.p[size_t(j)] = cp.p;
        }
    }
    return points;
}

// The sampling triangles of the object at edge length `edge` (curve points
// every edge / n), leaving out patch `skip` (-1: none).
tess::TrimmedInstances tessellate(const Trimmed& t, double edge, int n, int skip = -1) {
    const trim::TrimSet& ts = t.trim.trim;
    const std::vector<tess::SpanPoints> points = span_points(t, edge / n);
    tess::TrimmedInstances out;
    for (const trim::PatchTrim& pt : ts.patches) {
        if (int(pt.patch) == skip) continue;
        const bake::PatchDesc& d = t.module.patches[pt.patch];
        switch (pt.state) {
        case trim::State::dropped:
            break;
        case trim::State::whole: {
            tess::PatchDomain dom;
            dom.lo[0] = d.lo[0], dom.hi[0] = d.hi[0], dom.lo[1] = d.lo[1], dom.hi[1] = d.hi[1];
            EXPECT_TRUE(
                tess::subdivide_whole(tess::untrimmed(int(pt.patch), dom), edge, pt.flip, out))
                << d.name << " at edge " << edge;
            break;
        }
        case trim::State::trimmed:
            EXPECT_TRUE(tess::subdivide_trimmed(ts, pt, points, edge, out))
                << d.name << " at edge " << edge;
            break;
        }
    }
    return out;
}

// +1 where a sampling triangle of this patch (counter-clockwise in (u, v))
// faces outward as drawn, -1 where it faces inward.
double orientation(const bake::Module& m, const tess::ExplicitTriangle& e) {
    return (m.patches[size_t(e.t.patch)].flip ? -1.0 : 1.0) * (e.flip ? -1.0 : 1.0);
}

// The drawn point of instance-mesh vertex b of e (the vertex shader's rule,
// the surface in double).
V3 drawn_point(const bake::Module& m, const tess::ExplicitTriangle& e,
               const std::array<float, 3>& b) {
    for (int i = 0; i < 3; ++i)
        if (b[size_t(i)] == 1.0f && (e.mask >> i & 1u))
            return {double(e.q[i][0]), double(e.q[i][1]), double(e.q[i][2])};
    double uv[2];
    for (int k = 0; k < 2; ++k)
        uv[k] =
            double(b[0]) * e.t.p[0][k] + double(b[1]) * e.t.p[1][k] + double(b[2]) * e.t.p[2][k];
    double P[3];
    m.kernels.patch_eval(e.t.patch, uv[0], uv[1], P);
    return {P[0], P[1], P[2]};
}

double triple(const V3& a, const V3& b, const V3& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// An instance mesh as its distinct vertices and the triangles over them.
struct IndexedMesh {
    std::vector<std::array<float, 3>> bary;
    std::vector<std::array<int, 3>> triangles;
    explicit IndexedMesh(const std::vector<std::array<float, 3>>& list) {
        std::map<std::array<float, 3>, int> index;
        for (size_t v = 0; v + 2 < list.size(); v += 3) {
            std::array<int, 3> t{};
            for (int c = 0; c < 3; ++c) {
                const auto [it, added] = index.emplace(list[v + size_t(c)], int(bary.size()));
                if (added) bary.push_back(list[v + size_t(c)]);
                t[size_t(c)] = it->second;
            }
            triangles.push_back(t);
        }
    }
};

// The oriented volume of the drawn surface: each sampling triangle refined
// by its instance mesh of order n.
double drawn_volume(const bake::Module& m, const tess::TrimmedInstances& ti, int n) {
    const IndexedMesh nnn(tess::instance_mesh_nnn(n)), nn1(tess::instance_mesh_nn1(n));
    double total = 0;
    std::vector<V3> at;
    for (const auto& [list, mesh] : {std::pair{&ti.nnn, &nnn}, std::pair{&ti.nn1, &nn1}})
        for (const tess::ExplicitTriangle& e : *list) {
            at.resize(mesh->bary.size());
            for (size_t v = 0; v < at.size(); ++v) at[v] = drawn_point(m, e, mesh->bary[v]);
            double s = 0;
            for (const std::array<int, 3>& t : mesh->triangles)
                s += triple(at[size_t(t[0])], at[size_t(t[1])], at[size_t(t[2])]);
            total += orientation(m, e) * s;
        }
    return total / 6;
}

constexpr int kN = 4;
constexpr double kEdges[3] = {0.25, 0.125, 0.0625};

// The relative volume errors at kEdges, printed; the object's sampling
// triangle counts too.
std::array<double, 3> volume_errors(const std::string& name, double exact) {
    std::array<double, 3> err{};
    const Trimmed* t = trimmed(name);
    if (!t) return {1, 1, 1};
    for (int i = 0; i < 3; ++i) {
        const tess::TrimmedInstances ti = tessellate(*t, kEdges[i], kN);
        const double v = drawn_volume(t->module, ti, kN);
        err[size_t(i)] = std::fabs(v - exact) / exact;
        std::printf("[ %s ] edge %-6g N %d: %zu + %zu sampling triangles, volume %.12f "
                    "(exact %.12f), relative error %.3e\n",
                    name.c_str(), kEdges[i], kN, ti.nnn.size(), ti.nn1.size(), v, exact,
                    err[size_t(i)]);
    }
    std::printf("[ %s ] observed orders: %.2f, %.2f\n", name.c_str(), std::log2(err[0] / err[1]),
                std::log2(err[1] / err[2]));
    return err;
}

// The checks of 1 for one scene: below `bound` at edge 0.125, and each
// halving of the edge divides the error by at least `min_ratio`.
void check_convergence(const std::string& name, double exact, double bound, double min_ratio) {
    const std::array<double, 3> err = volume_errors(name, exact);
    EXPECT_LT(err[1], bound) << name << ": relative volume error at edge 0.125";
    EXPECT_GT(err[0], min_ratio * err[1]) << name << ": no convergence from 0.25 to 0.125";
    EXPECT_GT(err[1], min_ratio * err[2]) << name << ": no convergence from 0.125 to 0.0625";
}

// Leaving out the kept patch `patch` (a wrong classification in miniature)
// must break the bound of check_convergence at edge 0.125.
void check_missing_patch_fails(const std::string& name, double exact, double bound, int patch) {
    const Trimmed* t = trimmed(name);
    ASSERT_TRUE(t);
    bool kept = false;
    for (const trim::PatchTrim& pt : t->trim.trim.patches)
        kept |= int(pt.patch) == patch && pt.state != trim::State::dropped;
    ASSERT_TRUE(kept) << name << ": patch " << patch << " is not drawn";
    const double v = drawn_volume(t->module, tessellate(*t, 0.125, kN, patch), kN);
    const double err = std::fabs(v - exact) / exact;
    std::printf("[ %s ] without patch %s: relative error %.3e\n", name.c_str(),
                t->module.patches[size_t(patch)].name.c_str(), err);
    EXPECT_GT(err, 10 * bound) << name << ": leaving out " << t->module.patches[size_t(patch)].name
                               << " went unnoticed";
}

// ---------------------------------------------------------------- 1. volumes

// The orientation rule on a whole sphere first: sphere_cylinder's sphere
// patch cut by subdivide_whole as a whole patch, unflipped, has the
// sphere's volume (and -volume when drawn flipped), converging at order 2.
TEST(TrimVolume, WholeSphereByTheEdgeRule) {
    const SceneCode* code = find_scene_code("sphere_cylinder");
    ASSERT_TRUE(code);
    const bake::Module m = code->module();
    const bake::PatchDesc& d = m.patches[0];
    ASSERT_TRUE(d.periodic[1] && !d.flip) << d.name << " is not the sphere's patch";
    tess::PatchDomain dom;
    dom.lo[0] = d.lo[0], dom.hi[0] = d.hi[0], dom.lo[1] = d.lo[1], dom.hi[1] = d.hi[1];
    const double exact = 4 * M_PI / 3;
    double err[3];
    for (int i = 0; i < 3; ++i) {
        tess::TrimmedInstances ti, flipped;
        ASSERT_TRUE(tess::subdivide_whole(tess::untrimmed(0, dom), kEdges[i], false, ti));
        ASSERT_TRUE(tess::subdivide_whole(tess::untrimmed(0, dom), kEdges[i], true, flipped));
        const double v = drawn_volume(m, ti, kN);
        EXPECT_EQ(drawn_volume(m, flipped, kN), -v);
        err[i] = std::fabs(v - exact) / exact;
        std::printf("[ sphere ] edge %g: volume %.12f, relative error %.3e\n", kEdges[i], v,
                    err[i]);
    }
    EXPECT_LT(err[1], 3.5e-4); // measured 1.76e-4 (7.03e-4, 1.76e-4, 4.39e-5: order 2.00)
    EXPECT_GT(err[0], 3.5 * err[1]);
    EXPECT_GT(err[1], 3.5 * err[2]);
}

// Measured relative volume errors (RelWithDebInfo at 23be1dc, N = 4; edges
// 0.25, 0.125, 0.0625), and the bound each test sets at 0.125 (about twice
// the measurement; a left-out or misclassified patch is 1e-2 or more):
//   scene            0.25      0.125     0.0625    orders      bound
//   sphere_cylinder  3.98e-4   1.04e-4   2.62e-5   1.94 1.99   2e-4
//   steinmetz        3.01e-4   7.33e-5   1.80e-5   2.04 2.03   1.5e-4
//   cylinders        2.07e-4   5.13e-5   1.28e-5   2.01 2.00   1e-4
//   torus_holes      6.55e-4   1.64e-4   4.09e-5   2.00 2.00   3e-4
//   blind_hole       6.07e-4   1.54e-4   3.86e-5   1.98 1.99   3e-4
// Second order, as the surface's chords and the curve's sampling
// (edge / N) are; every halving must divide the error by at least 3.

// (a) The napkin ring: a unit sphere drilled by a cylinder of radius 0.5.
// The ring between the planes z = +-h, h = sqrt(1 - 0.25): at height z it is
// the annulus 0.25 <= x^2 + y^2 <= 1 - z^2, of area pi (0.75 - z^2) =
// pi (h^2 - z^2), so V = int_{-h}^{h} pi (h^2 - z^2) dz = (4/3) pi h^3.
TEST(TrimVolume, NapkinRing) {
    const double h = std::sqrt(0.75), exact = 4 * M_PI / 3 * h * h * h;
    check_convergence("sphere_cylinder", exact, 2e-4, 3);
    check_missing_patch_fails("sphere_cylinder", exact, 2e-4, 1); // a side quarter
}

// (b) Two cylinders' intersection (radii 1 and 0.6: equal radii are tangent).
TEST(TrimVolume, CylindersIntersection) {
    const double exact = cylinders_common_volume(1.0, 0.6);
    EXPECT_NEAR(cylinders_common_volume(0.7, 0.7), 16 * 0.343 / 3, 1e-14); // Steinmetz
    check_convergence("steinmetz", exact, 1.5e-4, 3);
    check_missing_patch_fails("steinmetz", exact, 1.5e-4, 0);
}

// The union of the same kind of pair (cylinders.shape: R = 1, z in [-1, 1];
// rho = 0.5, x in [-2, 2]): the sum of the two volumes less the common one.
// It has whole patches (the first cylinder's quarters 1 and 3 and all caps).
TEST(TrimVolume, CylindersUnion) {
    const double exact = M_PI * 2 + M_PI * 0.25 * 4 - cylinders_common_volume(1.0, 0.5);
    check_convergence("cylinders", exact, 1e-4, 3);
    check_missing_patch_fails("cylinders", exact, 1e-4, 1); // quarter 1, whole
}

// (c) A torus with four holes: 2 pi^2 R r^2 less four hole volumes.
TEST(TrimVolume, TorusWithHoles) {
    const double exact = 2 * M_PI * M_PI * 1.0 * 0.09 - 4 * torus_hole_volume(1.0, 0.3, 0.2);
    // A thin hole's cut is about its area times the tube's height there.
    EXPECT_NEAR(torus_hole_volume(1.0, 0.3, 1e-3), M_PI * 1e-6 * 0.6, 1e-10);
    check_convergence("torus_holes", exact, 3e-4, 3);
    check_missing_patch_fails("torus_holes", exact, 3e-4, 0);
}

// Three solids, with curves that bound nothing (blind_hole.shape): the
// sphere's patch is kept on both sides of z = h and of its circle with the
// box's face, the quadrilaterals there drawn as simple triangles.
TEST(TrimVolume, BlindHole) {
    const double h = std::sqrt(0.75);
    const double hole = M_PI * (2.0 / 3 - h + h * h * h / 3) + M_PI * 0.25 * (0.2 + h);
    const double exact = 4 * M_PI / 3 - hole;
    check_convergence("blind_hole", exact, 3e-4, 3);
    check_missing_patch_fails("blind_hole", exact, 3e-4, 0);
}

// ---------------------------------------------------------------- 2. classification

// What a patch should become: dropped, whole or trimmed, and flipped (whole:
// PatchTrim::flip; trimmed: every kept triangle's flip).
struct Expected {
    trim::State state;
    bool flip = false;
};

// Patch p's place: the rank of its solid (by first patch) and its index
// within the solid (std.primitives' order: cylinder sides 0-3, bottom disc
// 4-8, top disc 9-13; box +X, -X, +Y, -Y, top, bottom).
std::pair<int, int> place(const bake::Module& m, int p) {
    int rank = -1, first = 0;
    for (int q = 0; q <= p; ++q)
        if (q == 0 || m.patches[size_t(q)].solid != m.patches[size_t(q - 1)].solid)
            ++rank, first = q;
    return {rank, p - first};
}

void check_classification(const std::string& name,
                          const std::function<Expected(int solid, int local)>& expect) {
    const Trimmed* t = trimmed(name);
    ASSERT_TRUE(t);
    const trim::TrimSet& ts = t->trim.trim;
    ASSERT_EQ(ts.patches.size(), t->module.patches.size()) << name;
    static const char* state_names[] = {"dropped", "whole", "trimmed"};
    for (const trim::PatchTrim& pt : ts.patches) {
        const auto [solid, local] = place(t->module, int(pt.patch));
        const Expected e = expect(solid, local);
        const std::string what = name + ": patch " + t->module.patches[pt.patch].name + " (solid " +
                                 std::to_string(solid) + ", patch " + std::to_string(local) + ")";
        EXPECT_EQ(int(pt.state), int(e.state)) << what << " is " << state_names[int(pt.state)]
                                               << ", expected " << state_names[int(e.state)];
        if (pt.state == trim::State::whole) {
            EXPECT_EQ(pt.flip, e.flip) << what << ": flip";
        }
        if (pt.state != trim::State::trimmed) continue;
        EXPECT_GT(pt.triangle_count, 0u) << what;
        size_t flipped = 0, curve = 0;
        for (uint32_t k = 0; k < pt.triangle_count; ++k) {
            const trim::Triangle& tr = ts.triangles[pt.first_triangle + k];
            flipped += tr.flip;
            curve += tr.span != trim::none;
        }
        EXPECT_EQ(flipped, e.flip ? size_t(pt.triangle_count) : 0)
            << what << ": " << flipped << " of " << pt.triangle_count << " triangles flipped";
        EXPECT_GT(curve, 0u) << what << ": trimmed without a curve triangle";
    }
}

constexpr trim::State kDropped = trim::State::dropped, kWhole = trim::State::whole,
                      kTrimmed = trim::State::trimmed;

// Sphere minus cylinder: the sphere outside the cylinder (its band), the
// cylinder's side inside the sphere, flipped; the caps (z = +-2) are outside
// the sphere.
TEST(TrimClassify, SphereMinusCylinder) {
    check_classification("sphere_cylinder", [](int solid, int local) -> Expected {
        if (solid == 0) return {kTrimmed, false};
        return local < 4 ? Expected{kTrimmed, true} : Expected{kDropped};
    });
}

// Intersection: each side inside the other, unflipped. The first cylinder's
// quarters 1 and 3 (|y| >= sin(pi/4) > 0.6) are outside the second, and all
// caps are outside the other cylinder.
TEST(TrimClassify, CylindersIntersection) {
    check_classification("steinmetz", [](int solid, int local) -> Expected {
        if (local >= 4) return {kDropped};
        if (solid == 0 && local % 2 == 1) return {kDropped};
        return {kTrimmed, false};
    });
}

// Union: each outside the other; what the other cylinder does not meet is
// whole (quarters 1 and 3 of the first, every cap).
TEST(TrimClassify, CylindersUnion) {
    check_classification("cylinders", [](int solid, int local) -> Expected {
        if (local >= 4) return {kWhole, false};
        if (solid == 0 && local % 2 == 1) return {kWhole, false};
        return {kTrimmed, false};
    });
}

// Torus minus box: the torus above z = 0.125, and the box's top face where it
// is inside the torus, flipped (the subtracted solid's kept part faces into
// the box); the box's other faces are outside the torus.
TEST(TrimClassify, TorusMinusBox) {
    check_classification("torus_box", [](int solid, int local) -> Expected {
        if (solid == 0) return {kTrimmed, false};
        return local == 4 ? Expected{kTrimmed, true} : Expected{kDropped};
    });
}

// Torus minus four cylinders: the torus outside them; each cylinder's side
// inside the torus, flipped; the caps outside.
TEST(TrimClassify, TorusWithHoles) {
    check_classification("torus_holes", [](int solid, int local) -> Expected {
        if (solid == 0) return {kTrimmed, false};
        return local < 4 ? Expected{kTrimmed, true} : Expected{kDropped};
    });
}

// Sphere minus (cylinder and box): the sphere outside the hole; the part of
// the cylinder's side inside the sphere and below z = 0.2, flipped; the box's
// top face inside the cylinder (the hole's end), flipped; the rest dropped.
TEST(TrimClassify, BlindHole) {
    check_classification("blind_hole", [](int solid, int local) -> Expected {
        if (solid == 0) return {kTrimmed, false};
        if (solid == 1) return local < 4 ? Expected{kTrimmed, true} : Expected{kDropped};
        return local == 4 ? Expected{kTrimmed, true} : Expected{kDropped};
    });
    // The curves that bound nothing have no span: the sphere's with the box
    // (z = 0.2) none, its with the cylinder only those at z = -h.
    const Trimmed* t = trimmed("blind_hole");
    ASSERT_TRUE(t);
    const trim::TrimSet& ts = t->trim.trim;
    const curve::CurveSet& cs = t->object.curves;
    const std::vector<uint32_t> curves = region_curves(cs);
    for (const trim::Span& sp : ts.spans) {
        const bake::PairDesc& pd = t->module.pairs[cs.curves[curves[sp.region]].pair];
        const int sa = place(t->module, pd.a).first, sb = place(t->module, pd.b).first;
        EXPECT_FALSE(sa == 0 && sb == 2) << "a span of the sphere's curve with the box's face";
        if (sa == 0 && sb == 1) {
            EXPECT_LT(ts.curve_vertices[sp.v0].p[2], 0) << "a span of the circle z = +h";
        }
    }
}

// ---------------------------------------------------------------- 3. seams

// Every curve edge drawn (an NN1 triangle's corners 1-2) is drawn by the two
// patches of one CSG pair, bit for bit, in opposite directions once each
// patch's orientation is applied; and every span of the TrimSet has one
// curve triangle on each side, so the NN1 triangles are 2 sum m over spans.
void check_seams(const std::string& name) {
    const Trimmed* t = trimmed(name);
    ASSERT_TRUE(t);
    const trim::TrimSet& ts = t->trim.trim;
    const double edge = 0.125;
    const tess::TrimmedInstances ti = tessellate(*t, edge, kN);
    std::vector<std::array<int, 2>> sides(ts.spans.size(), {0, 0});
    for (const trim::Triangle& tr : ts.triangles)
        if (tr.span != trim::none) ++sides[tr.span][tr.side];
    size_t expected_nn1 = 0;
    const std::vector<uint32_t> regions_curve = region_curves(t->object.curves);
    for (size_t s = 0; s < ts.spans.size(); ++s) {
        EXPECT_EQ(sides[s][0], 1) << name << ": span " << s << ": curve triangles on side a";
        EXPECT_EQ(sides[s][1], 1) << name << ": span " << s << ": curve triangles on side b";
        expected_nn1 += size_t(sides[s][0] + sides[s][1]) *
                        size_t(segments(*t, regions_curve, ts.spans[s], edge / kN));
    }
    EXPECT_EQ(ti.nn1.size(), expected_nn1) << name << ": NN1 triangles";
    using Bits = std::array<uint32_t, 3>;
    const auto bits = [](const float q[3]) {
        Bits out{};
        for (int k = 0; k < 3; ++k)
            out[size_t(k)] = std::bit_cast<uint32_t>(q[k] + 0.0f); // -0 as +0
        return out;
    };
    struct Use {
        int patch;
        bool along; // drawn from the key's first point to its second
    };
    std::map<std::pair<Bits, Bits>, std::vector<Use>> uses;
    for (const tess::ExplicitTriangle& e : ti.nn1) {
        EXPECT_EQ(e.mask & 6u, 6u)
            << name << ": an NN1 triangle's corners 1-2 are not curve points";
        // As drawn facing outward: 1 -> 2, or 2 -> 1 where the triangle faces in.
        const bool out = orientation(t->module, e) > 0;
        const Bits a = bits(e.q[out ? 1 : 2]), b = bits(e.q[out ? 2 : 1]);
        const bool along = a < b;
        const std::pair<Bits, Bits> k = along ? std::pair{a, b} : std::pair{b, a};
        uses[k].push_back({e.t.patch, along});
    }
    std::set<std::pair<int, int>> pairs;
    for (const bake::PairDesc& p : t->module.pairs)
        pairs.insert({std::min(p.a, p.b), std::max(p.a, p.b)});
    size_t bad = 0;
    for (const auto& [k, u] : uses) {
        const bool ok =
            u.size() == 2 && u[0].patch != u[1].patch && u[0].along != u[1].along &&
            pairs.count({std::min(u[0].patch, u[1].patch), std::max(u[0].patch, u[1].patch)});
        if (!ok && bad++ < 5) {
            std::string who;
            for (const Use& x : u)
                who += " " + t->module.patches[size_t(x.patch)].name + (x.along ? "+" : "-");
            ADD_FAILURE() << name << ": the curve edge from (" << std::bit_cast<float>(k.first[0])
                          << ", " << std::bit_cast<float>(k.first[1]) << ", "
                          << std::bit_cast<float>(k.first[2]) << ") is drawn by" << who
                          << " (expected two patches of a pair, in opposite directions)";
        }
    }
    std::printf("[ %s ] %zu curve edges at edge %g, each drawn by two patches: %zu bad\n",
                name.c_str(), uses.size(), edge, bad);
    EXPECT_EQ(uses.size() * 2, ti.nn1.size()) << name;
}

TEST(TrimSeams, SphereMinusCylinder) {
    check_seams("sphere_cylinder");
}

TEST(TrimSeams, CylindersIntersection) {
    check_seams("steinmetz");
}

TEST(TrimSeams, CylindersUnion) {
    check_seams("cylinders");
}

TEST(TrimSeams, TorusMinusBox) {
    check_seams("torus_box");
}

TEST(TrimSeams, TorusWithHoles) {
    check_seams("torus_holes");
}

TEST(TrimSeams, BlindHole) {
    check_seams("blind_hole");
}

// ---------------------------------------------------------------- 4. winding numbers

TEST(TrimWinding, KnownPointsAndVolumes) {
    const SceneCode* code = find_scene_code("sphere_cylinder");
    ASSERT_TRUE(code);
    const bake::Module m = code->module();
    const int sphere = m.patches[0].solid, cyl = m.patches[1].solid;
    ASSERT_NE(sphere, cyl);
    struct Point {
        int solid;
        V3 x;
        double w;
    };
    const Point points[] = {
        {sphere, {0, 0, 0}, 1},   {sphere, {2, 0, 0}, 0},     {sphere, {0.9, 0, 0}, 1},
        {sphere, {0, 0, 1.1}, 0}, {sphere, {0, 0, -0.95}, 1}, {cyl, {0, 0, 0}, 1},
        {cyl, {0.8, 0, 0}, 0},    {cyl, {0, 0.45, 1.9}, 1},   {cyl, {0, 0, 2.5}, 0},
    };
    for (const Point& p : points) {
        const double w = bake::winding_number(m, p.solid, p.x);
        std::printf("[ winding ] solid %d at (%g, %g, %g): %.3e off %g\n", p.solid, p.x[0], p.x[1],
                    p.x[2], w - p.w, p.w);
        EXPECT_NEAR(w, p.w, 1e-6) << "solid " << p.solid << " at (" << p.x[0] << ", " << p.x[1]
                                  << ", " << p.x[2] << ")";
    }
    EXPECT_NEAR(bake::solid_volume(m, sphere), 4 * M_PI / 3, 4 * M_PI / 3 * 1e-6);
    EXPECT_NEAR(bake::solid_volume(m, cyl), M_PI, M_PI * 1e-6); // r 0.5, height 4
    const SceneCode* tb = find_scene_code("torus_box");
    ASSERT_TRUE(tb);
    const bake::Module mt = tb->module();
    const double torus = 2 * M_PI * M_PI * 0.09;
    EXPECT_NEAR(bake::solid_volume(mt, mt.patches[0].solid), torus, torus * 1e-6);
    EXPECT_NEAR(bake::solid_volume(mt, mt.patches[1].solid), 16, 16e-6);
    EXPECT_NEAR(bake::winding_number(mt, mt.patches[0].solid, {1, 0, 0}), 1, 1e-6);
    EXPECT_NEAR(bake::winding_number(mt, mt.patches[0].solid, {0, 0, 0}), 0, 1e-6);
}

} // namespace
