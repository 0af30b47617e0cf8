// The run-time curve evaluator (shapes/newton.hpp, shapes/curve_eval.hpp) on
// hand-built CurveSets over generated code (scenes.hpp): points against the
// analytic curves in long double, iteration counts, the region look-up, the
// batch against the scalar path bit for bit, and failures reported as such.
// The hand-built regions are not certified (the bake will certify); their
// start points are the analytic solution, perturbed.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "cross_cylinders.hpp"
#include "scenes.hpp"
#include "shapes/curve_eval.hpp"
#include "two_spheres.hpp"

namespace {

using namespace shapes::curve;
using shapes::test::HandScene;
using shapes::test::U4;
namespace sg = shapes_gen::two_spheres;
namespace cg = shapes_gen::cross;

using SpheresKernel = GeneratedKernel<sg::pairs, sg::patches, sg::pair_FJ>;
using CylindersKernel = GeneratedKernel<cg::pairs, cg::patches, cg::pair_FJ>;

constexpr double kRel = 1e-12; // relative to the model's scale

// Random parameter values over region r, plus its ends and every
// sub-interval end.
std::vector<double> samples(const CurveSet& cs, uint32_t r, int n, uint32_t seed) {
    const ParamRegion& pr = cs.regions[r];
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> dist(pr.lo, pr.hi);
    std::vector<double> c;
    for (uint32_t k = pr.first_conv; k < pr.first_conv + pr.conv_count; ++k) {
        c.push_back(cs.conv[k].lo);
        c.push_back(cs.conv[k].hi);
    }
    for (int i = 0; i < n; ++i) c.push_back(dist(rng));
    return c;
}

uint32_t curve_of(const CurveSet& cs, uint32_t r) {
    for (uint32_t i = 0; i < cs.curves.size(); ++i)
        if (r >= cs.curves[i].first_region &&
            r < cs.curves[i].first_region + cs.curves[i].region_count)
            return i;
    return no_region;
}

struct Stats {
    size_t points = 0;
    uint64_t iterations = 0;
    uint32_t max_iterations = 0;
    double max_residual = 0;
};

// Every point of every region: converged, u equal to the long double
// reference, the 3D point on the analytic curve (on_curve returns the
// largest violation of its implicit equations), few iterations.
template <class Kernel, class OnCurve>
Stats check_scene(const HandScene& sc, const Kernel& kernel, OnCurve on_curve, int n) {
    Stats st;
    const CurveSet& cs = sc.cs;
    const double tol = kRel * cs.scale;
    for (uint32_t r = 0; r < cs.regions.size(); ++r) {
        const uint32_t cv = curve_of(cs, r);
        for (double c : samples(cs, r, n, 17 + r)) {
            const CurvePoint p = evaluate(cs, cv, r, c, kernel);
            EXPECT_EQ(p.status, Status::Converged) << "region " << r << " c " << c;
            EXPECT_LE(p.residual, tol);
            EXPECT_EQ(p.u[cs.regions[r].var], c);
            const U4 ref = sc.reference(r, c);
            for (int j = 0; j < 4; ++j)
                EXPECT_NEAR(p.u[j], double(ref[j]), kRel * std::max(1.0L, std::fabs(ref[j])))
                    << "region " << r << " c " << c << " u" << j;
            EXPECT_LE(on_curve(p.p), tol) << "region " << r << " c " << c;
            EXPECT_LE(p.iterations, 6u) << "region " << r << " c " << c;
            ++st.points;
            st.iterations += p.iterations;
            st.max_iterations = std::max(st.max_iterations, p.iterations);
            st.max_residual = std::max(st.max_residual, p.residual);
        }
    }
    return st;
}

void print(const char* what, const Stats& st) {
    std::printf("%s: %zu points, %.2f Newton steps per point (max %u), max |F| %.2e\n", what,
                st.points, double(st.iterations) / double(st.points), st.max_iterations,
                st.max_residual);
}

// |p| = 1, |p - (0, 0.9, 0)| = 0.8, p.y = y0.
double off_circle(const std::array<double, 3>& p) {
    namespace s = shapes::test::spheres;
    const long double x = p[0], y = p[1], z = p[2];
    const long double ra = std::sqrt(x * x + y * y + z * z);
    const long double rb = std::sqrt(x * x + (y - s::d) * (y - s::d) + z * z);
    return double(std::max({std::fabs(ra - 1), std::fabs(rb - s::rb), std::fabs(y - s::y0)}));
}

// x^2 + y^2 = 1, y^2 + z^2 = 0.25, x > 0.
double off_steinmetz(const std::array<double, 3>& p) {
    const long double x = p[0], y = p[1], z = p[2];
    if (!(x > 0)) return 1;
    return double(std::max(std::fabs(std::sqrt(x * x + y * y) - 1),
                           std::fabs(std::sqrt(y * y + z * z) - 0.5L)));
}

TEST(CurveEval, SphereSphereCircle) {
    const HandScene sc = shapes::test::spheres::scene();
    const Stats st = check_scene(sc, SpheresKernel{}, off_circle, 500);
    print("sphere-sphere", st);
    EXPECT_LE(double(st.iterations) / double(st.points), 5.0);
}

TEST(CurveEval, PerpendicularCylinders) {
    const HandScene sc = shapes::test::cylinders::scene();
    const Stats st = check_scene(sc, CylindersKernel{}, off_steinmetz, 500);
    print("cylinders", st);
    EXPECT_LE(double(st.iterations) / double(st.points), 5.0);
}

// A compile-time pair (the table look-ups fold to direct calls) computes the
// same bits as the run-time pair.
TEST(CurveEval, StaticPairKernelSameBits) {
    const HandScene sc = shapes::test::cylinders::scene();
    const GeneratedPairKernel<cg::pairs, cg::patches, cg::pair_FJ, 0> k0;
    for (double c : samples(sc.cs, 0, 200, 5)) {
        const CurvePoint a = evaluate(sc.cs, 0, 0, c, CylindersKernel{});
        const CurvePoint b = evaluate(sc.cs, 0, 0, c, k0);
        for (int j = 0; j < 4; ++j)
            EXPECT_EQ(std::bit_cast<uint64_t>(a.u[j]), std::bit_cast<uint64_t>(b.u[j]));
        for (int j = 0; j < 3; ++j)
            EXPECT_EQ(std::bit_cast<uint64_t>(a.p[j]), std::bit_cast<uint64_t>(b.p[j]));
        EXPECT_EQ(std::bit_cast<uint64_t>(a.residual), std::bit_cast<uint64_t>(b.residual));
        EXPECT_EQ(a.iterations, b.iterations);
    }
}

// The binary search: ends go to the later sub-interval, values off the
// region or in a gap (broken tiling) find nothing.
TEST(CurveEval, FindConvergenceRegion) {
    CurveSet cs;
    ParamRegion pr;
    pr.lo = 0;
    pr.hi = 5;
    pr.first_conv = 0;
    pr.conv_count = 5;
    for (int k = 0; k < 5; ++k) cs.conv.push_back({double(k), double(k + 1), {}});
    for (int k = 0; k < 5; ++k) {
        EXPECT_EQ(find_convergence_region(cs, pr, k + 0.5), uint32_t(k));
        EXPECT_EQ(find_convergence_region(cs, pr, double(k)), uint32_t(k));
    }
    EXPECT_EQ(find_convergence_region(cs, pr, 5.0), 4u);
    EXPECT_EQ(find_convergence_region(cs, pr, std::nextafter(0.0, -1.0)), no_region);
    EXPECT_EQ(find_convergence_region(cs, pr, std::nextafter(5.0, 6.0)), no_region);
    EXPECT_EQ(find_convergence_region(cs, pr, std::nan("")), no_region);
    // Region with an offset into conv and a single sub-interval.
    cs.conv.push_back({7.0, 8.0, {}});
    ParamRegion one{0, 7.0, 8.0, 5, 1};
    EXPECT_EQ(find_convergence_region(cs, one, 7.5), 5u);
    // A gap between sub-intervals 1 and 2.
    cs.conv[1].hi = 1.5;
    EXPECT_EQ(find_convergence_region(cs, pr, 1.75), no_region);
    EXPECT_EQ(find_convergence_region(cs, pr, 1.25), 1u);
    ParamRegion empty{0, 0.0, 1.0, 0, 0};
    EXPECT_EQ(find_convergence_region(cs, empty, 0.5), no_region);
}

// Relative to the scale, floored at what double resolves far from the origin.
TEST(CurveEval, AbsoluteTolerance) {
    CurveSet cs;
    cs.scale = 1e6;
    EXPECT_EQ(absolute_tolerance(cs, {}), 1e-14 * 1e6);
    cs.scale = 1e-6;
    EXPECT_EQ(absolute_tolerance(cs, {}), 1e-14 * 1e-6);
    cs.origin = {0, -1000, 2};
    EXPECT_GT(absolute_tolerance(cs, {}), 1000 * 4 * std::numeric_limits<double>::epsilon());
    EXPECT_LT(absolute_tolerance(cs, {}), 1e-11);
}

TEST(CurveEval, OutOfRange) {
    const HandScene sc = shapes::test::spheres::scene();
    const ParamRegion& pr = sc.cs.regions[0];
    for (double c : {pr.lo - 1e-3, std::nextafter(pr.hi, 10.0), std::nan("")}) {
        const CurvePoint p = evaluate(sc.cs, 0, 0, c, SpheresKernel{});
        EXPECT_EQ(p.status, Status::OutOfRange);
        EXPECT_EQ(p.iterations, 0u);
        EXPECT_TRUE(std::isnan(p.p[0]) && std::isnan(p.u[0]) && std::isnan(p.residual));
        EXPECT_EQ(std::bit_cast<uint64_t>(p.u[1]), std::bit_cast<uint64_t>(c)); // u_var = c
    }
}

// Failures are reported, never returned as points.
TEST(CurveEval, FarStartIsReported) {
    HandScene sc = shapes::test::cylinders::scene();
    // Curve 0 is parameterized by a; its dependents are (zA, b, v). At b = pi/2
    // the b column of D_{-a}F, (0, -0.5 cos b, -0.5 sin b), is parallel to the
    // zA column (0, 0, 1) up to rounding: a singular start.
    const ConvergenceRegion saved = sc.cs.conv[1];
    sc.cs.conv[1].start = {1.0, double(shapes::test::cylinders::pi / 2), 2.9};
    const double c = (saved.lo + saved.hi) / 2;
    const CurvePoint p = evaluate(sc.cs, 0, 0, c, CylindersKernel{});
    EXPECT_EQ(p.status, Status::NotConverged);
    EXPECT_FALSE(p.residual <= kRel * sc.cs.scale);
    // Garbage start data.
    sc.cs.conv[1].start = {std::nan(""), 0.0, 0.0};
    const CurvePoint q = evaluate(sc.cs, 0, 0, c, CylindersKernel{});
    EXPECT_EQ(q.status, Status::NotConverged);
    EXPECT_TRUE(std::isnan(q.residual));
    // A reasonable start and too small an iteration bound.
    sc.cs.conv[1] = saved;
    sc.cs.conv[1].start[1] += 0.3;
    NewtonOptions two;
    two.max_iterations = 2;
    const CurvePoint r = evaluate(sc.cs, 0, 0, c, CylindersKernel{}, two);
    EXPECT_EQ(r.status, Status::NotConverged);
    EXPECT_EQ(r.iterations, 2u);
    EXPECT_GT(r.residual, kRel * sc.cs.scale);
    // The same start with the default bound converges.
    EXPECT_EQ(evaluate(sc.cs, 0, 0, c, CylindersKernel{}).status, Status::Converged);
}

// The batch's instruction sets this processor has (BatchIsa): each is
// compiled into every test binary, and checked where it can run.
std::vector<BatchIsa> runnable_isas() {
    std::vector<BatchIsa> v;
    for (BatchIsa i : {BatchIsa::Baseline, BatchIsa::Avx2, BatchIsa::Avx512})
        if (batch_isa(i) == i) v.push_back(i);
    return v;
}

// Batch results against scalar ones, bit for bit, including out-of-range
// values, non-converging lanes and a short last block; on every instruction
// set the batch can run on here.
template <class Kernel>
void check_batch_equals_scalar(const HandScene& sc, const Kernel& kernel, NewtonOptions opt,
                               uint32_t only_curve = no_region) {
    const CurveSet& cs = sc.cs;
    for (BatchIsa isa : runnable_isas())
        for (uint32_t r = 0; r < cs.regions.size(); ++r) {
            SCOPED_TRACE("instruction set " + std::to_string(int(isa)));
            opt.isa = isa;
            const uint32_t cv = curve_of(cs, r);
            if (only_curve != no_region && cv != only_curve) continue;
            std::vector<double> c = samples(cs, r, 1003 + 2 * int(r), 99 + r);
            c.insert(c.begin() + 5, cs.regions[r].hi + 1.0);
            c.push_back(std::nan(""));
            const size_t n = c.size();
            ASSERT_NE(n % batch_lanes, 0u);
            std::vector<double> u[4], p[3], res(n);
            std::vector<uint8_t> it(n);
            std::vector<Status> status(n);
            CurvePointArrays out;
            for (int j = 0; j < 4; ++j) out.u[j] = (u[j].resize(n), u[j].data());
            for (int j = 0; j < 3; ++j) out.p[j] = (p[j].resize(n), p[j].data());
            out.residual = res.data();
            out.iterations = it.data();
            out.status = status.data();
            const BatchSummary sum = evaluate_batch(cs, cv, r, c, out, kernel, opt);
            EXPECT_EQ(sum.isa, isa);
            EXPECT_EQ(sum.converged + sum.not_converged + sum.out_of_range, n);
            EXPECT_EQ(sum.out_of_range, 2u);
            for (size_t i = 0; i < n; ++i) {
                const CurvePoint s = evaluate(cs, cv, r, c[i], kernel, opt);
                ASSERT_EQ(status[i], s.status) << "region " << r << " point " << i;
                for (int j = 0; j < 4; ++j)
                    ASSERT_EQ(std::bit_cast<uint64_t>(u[j][i]), std::bit_cast<uint64_t>(s.u[j]))
                        << "region " << r << " point " << i << " u" << j;
                for (int j = 0; j < 3; ++j)
                    ASSERT_EQ(std::bit_cast<uint64_t>(p[j][i]), std::bit_cast<uint64_t>(s.p[j]));
                ASSERT_EQ(std::bit_cast<uint64_t>(res[i]), std::bit_cast<uint64_t>(s.residual));
                ASSERT_EQ(it[i], s.iterations);
            }
        }
}

TEST(CurveBatch, EqualsScalarBitForBit) {
    check_batch_equals_scalar(shapes::test::spheres::scene(), SpheresKernel{}, {});
    check_batch_equals_scalar(shapes::test::cylinders::scene(), CylindersKernel{}, {});
}

// The same with the compile-time pair kernels, whose point comes out of the
// last evaluation (fj_point) instead of a separate one.
TEST(CurveBatch, EqualsScalarBitForBitInlineKernels) {
    check_batch_equals_scalar(shapes::test::spheres::scene(),
                              GeneratedPairKernel<sg::pairs, sg::patches, sg::pair_FJ, 0>{}, {});
    NewtonOptions three;
    three.max_iterations = 3;
    check_batch_equals_scalar(shapes::test::spheres::scene(0.2),
                              GeneratedPairKernel<sg::pairs, sg::patches, sg::pair_FJ, 0>{}, three);
    const HandScene cyl = shapes::test::cylinders::scene();
    check_batch_equals_scalar(cyl, GeneratedPairKernel<cg::pairs, cg::patches, cg::pair_FJ, 2>{},
                              {}, 2);
}

TEST(CurveBatch, EqualsScalarWhenLanesFail) {
    // Far starts and a tight bound: a mix of converged and failed lanes.
    NewtonOptions three;
    three.max_iterations = 3;
    check_batch_equals_scalar(shapes::test::spheres::scene(0.2), SpheresKernel{}, three);
    check_batch_equals_scalar(shapes::test::cylinders::scene(0.3), CylindersKernel{}, three);
}

// A sloped start (ConvergenceRegion::slope): Newton starts at start_at, and
// the batch's lanes start there too, bit for bit.
TEST(CurveBatch, SlopedStartsMoveWithTheParameter) {
    HandScene sc = shapes::test::spheres::scene(0.2);
    const ConvergenceRegion& r0 = sc.cs.conv[0];
    ConvergenceRegion r = r0;
    r.slope = {0.25, -0.5, 1.0};
    double x[3];
    const double m = 0.5 * r.lo + 0.5 * r.hi;
    start_at(r, m, x);
    for (int n = 0; n < 3; ++n) EXPECT_EQ(x[n], r.start[n]);
    start_at(r, r.hi, x);
    for (int n = 0; n < 3; ++n) EXPECT_EQ(x[n], r.start[n] + r.slope[n] * (r.hi - m));
    ConvergenceRegion flat = r0;
    start_at(flat, r.lo, x);
    for (int n = 0; n < 3; ++n)
        EXPECT_EQ(std::bit_cast<uint64_t>(x[n]), std::bit_cast<uint64_t>(r0.start[n] + 0.0));
    // Slopes on every region: the batch equals the scalar path.
    for (ConvergenceRegion& v : sc.cs.conv) v.slope = {1e-3, -2e-3, 0.5e-3};
    NewtonOptions three;
    three.max_iterations = 3;
    check_batch_equals_scalar(sc, SpheresKernel{}, three);
    check_batch_equals_scalar(sc, SpheresKernel{}, {});
}

// Auto runs on the best instruction set there is; a request never runs on
// one the processor lacks.
TEST(CurveBatch, InstructionSetDispatch) {
    const std::vector<BatchIsa> sets = runnable_isas();
    ASSERT_FALSE(sets.empty());
    EXPECT_EQ(sets.front(), BatchIsa::Baseline);
    EXPECT_EQ(batch_isa(BatchIsa::Auto), sets.back());
    EXPECT_EQ(batch_isa_available(), sets.back());
    for (BatchIsa i : {BatchIsa::Baseline, BatchIsa::Avx2, BatchIsa::Avx512})
        EXPECT_LE(int(batch_isa(i)), int(i));
    const HandScene sc = shapes::test::spheres::scene();
    std::vector<double> c = samples(sc.cs, 0, 40, 5), u1(c.size());
    CurvePointArrays out;
    out.u[1] = u1.data();
    EXPECT_EQ(evaluate_batch(sc.cs, 0, 0, c, out, SpheresKernel{}).isa, sets.back());
}

TEST(CurveBatch, OnlyRequestedOutputs) {
    const HandScene sc = shapes::test::spheres::scene();
    std::vector<double> c = samples(sc.cs, 1, 40, 3), u1(c.size());
    CurvePointArrays out;
    out.u[1] = u1.data();
    const BatchSummary sum = evaluate_batch(sc.cs, 0, 1, c, out, SpheresKernel{});
    EXPECT_EQ(sum.converged, c.size());
    for (size_t i = 0; i < c.size(); ++i)
        EXPECT_EQ(u1[i], evaluate(sc.cs, 0, 1, c[i], SpheresKernel{}).u[1]);
}

} // namespace
