// Generated C++ interval code, run (this translation unit is built with
// -frounding-math -ffp-contract=off): on at least 10^5 random boxes per
// primitive, every interval result (position, first and second derivatives)
// contains the point results at random points of the box. A double point
// result may differ from the exact value by its own rounding, so a point
// result outside the interval is re-checked exactly: the high-precision value
// (MPFR, compared exactly against the interval's double endpoints) must lie
// inside, or the test fails.
#include "model.hpp"
#include "primitives.hpp"
#include "primitives.interval.hpp"
#include "support/mpfr_graph.hpp"

#include <map>

namespace gen = shapes_gen::prims;
namespace iv = shapes_gen::prims::iv;
using shapes::Interval;
using shapes::test::model;

TEST(Interval, SelfTestProvesDirectedRounding) {
    EXPECT_TRUE(shapes::interval_self_test());
}

TEST(Interval, EveryPrimitiveHasIntervalCode) {
    ASSERT_TRUE(model().ok) << model().errors;
    int with_code = 0;
    for (int i = 0; i < iv::patch_count; ++i) with_code += iv::patches[i].eval != nullptr;
    EXPECT_GT(with_code, 0);
    EXPECT_EQ(static_cast<size_t>(gen::pair_count), model().plan.pairs.size());
}

TEST(Interval, BoxesContainPointResults) {
    ASSERT_TRUE(model().ok) << model().errors;
    const auto& plan = model().plan;
    shapes::test::MpfrGraph ref(model().scene.graph);
    // Boxes per primitive (object), shared among its patches.
    std::map<std::string, int> patches_of;
    for (int i = 0; i < iv::patch_count; ++i)
        if (iv::patches[i].eval) patches_of[shapes::test::object_of(iv::patches[i].name)]++;
    constexpr int kBoxesPerPrimitive = 100000;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    long boxes = 0, points = 0, rounding_only = 0;
    for (int i = 0; i < iv::patch_count; ++i) {
        const auto& ip = iv::patches[i];
        if (!ip.eval) continue;
        const auto& pp = gen::patches[i];
        const auto& nodes = plan.patches[i];
        const int n = (kBoxesPerPrimitive + patches_of[shapes::test::object_of(ip.name)] - 1) /
                      patches_of[shapes::test::object_of(ip.name)];
        for (int b = 0; b < n; ++b, ++boxes) {
            // Widths from 1e-6 of the domain up to all of it.
            auto side = [&](double lo, double hi) {
                double w = (hi - lo) * std::pow(10.0, -6.0 * unit(rng));
                double a = lo + (hi - lo - w) * unit(rng);
                return Interval(a, a + w);
            };
            Interval U = side(pp.u_lo, pp.u_hi), V = side(pp.v_lo, pp.v_hi);
            Interval P[3], Pe[3], Pu[3], Pv[3], Puu[3], Puv[3], Pvv[3];
            ip.eval(U, V, P);
            ip.ed1(U, V, Pe, Pu, Pv); // the position again, with the first derivatives
            ip.d2(U, V, Puu, Puv, Pvv);
            for (int s = 0; s < 3; ++s, ++points) {
                double u = U.lo + (U.hi - U.lo) * unit(rng), v = V.lo + (V.hi - V.lo) * unit(rng);
                u = std::min(std::max(u, U.lo), U.hi);
                v = std::min(std::max(v, V.lo), V.hi);
                double p[3], pu[3], pv[3], puu[3], puv[3], pvv[3];
                pp.eval(u, v, p);
                pp.d1(u, v, pu, pv);
                pp.d2(u, v, puu, puv, pvv);
                struct Check {
                    const Interval* box;
                    const double* point;
                    const std::array<shapes::ir::NodeId, 3>* node;
                    const char* what;
                } checks[] = {{P, p, &nodes.position, "P"},  {Pe, p, &nodes.position, "P of ed1"},
                              {Pu, pu, &nodes.du, "Pu"},     {Pv, pv, &nodes.dv, "Pv"},
                              {Puu, puu, &nodes.duu, "Puu"}, {Puv, puv, &nodes.duv, "Puv"},
                              {Pvv, pvv, &nodes.dvv, "Pvv"}};
                for (const Check& c : checks)
                    for (int k = 0; k < 3; ++k) {
                        if (shapes::contains(c.box[k], c.point[k])) continue;
                        ++rounding_only;
                        ASSERT_TRUE(ref.within((*c.node)[k], u, v, c.box[k].lo, c.box[k].hi))
                            << ip.name << " " << c.what << "[" << k << "] over u=[" << U.lo << ","
                            << U.hi << "] v=[" << V.lo << "," << V.hi << "] = [" << c.box[k].lo
                            << ", " << c.box[k].hi << "] misses the exact value at (" << u << ", "
                            << v << "), point code gave " << c.point[k];
                    }
            }
        }
        EXPECT_GE(n * patches_of[shapes::test::object_of(ip.name)], kBoxesPerPrimitive);
    }
    std::printf("[ interval ] %ld boxes, %ld points, %ld point results outside only by their own "
                "rounding (exact value inside)\n",
                boxes, points, rounding_only);
    EXPECT_GE(boxes, static_cast<long>(kBoxesPerPrimitive));
}

TEST(Interval, PairJacobianEnclosesPointJacobian) {
    ASSERT_TRUE(model().ok) << model().errors;
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < gen::pair_count; ++k) {
        const auto& pr = gen::pairs[k];
        const auto& a = gen::patches[pr.a];
        const auto& b = gen::patches[pr.b];
        for (int s = 0; s < 200; ++s) {
            double lo[4] = {a.u_lo, a.v_lo, b.u_lo, b.v_lo},
                   hi[4] = {a.u_hi, a.v_hi, b.u_hi, b.v_hi};
            Interval U[4];
            double u[4];
            for (int j = 0; j < 4; ++j) {
                double w = (hi[j] - lo[j]) * 0.05 * unit(rng);
                double x = lo[j] + (hi[j] - lo[j] - w) * unit(rng);
                U[j] = Interval(x, x + w);
                u[j] = x + w * unit(rng);
                u[j] = std::min(std::max(u[j], U[j].lo), U[j].hi);
            }
            // F, J and H over the box from the two patches' interval
            // kernels, composed as the bake composes them (bake::Kernels).
            Interval F[3], J[3][4], H[3][4][4];
            {
                const shapes::RoundingGuard guard;
                Interval A[3], Au[3], Av[3], B[3], Bu[3], Bv[3];
                Interval Auu[3], Auv[3], Avv[3], Buu[3], Buv[3], Bvv[3];
                iv::patches[pr.a].ed1(U[0], U[1], A, Au, Av);
                iv::patches[pr.b].ed1(U[2], U[3], B, Bu, Bv);
                iv::patches[pr.a].d2(U[0], U[1], Auu, Auv, Avv);
                iv::patches[pr.b].d2(U[2], U[3], Buu, Buv, Bvv);
                for (int i = 0; i < 3; ++i) {
                    F[i] = A[i] - B[i];
                    const Interval row[4] = {Au[i], Av[i], -Bu[i], -Bv[i]};
                    for (int j = 0; j < 4; ++j) J[i][j] = row[j];
                    for (int j = 0; j < 4; ++j)
                        for (int l = 0; l < 4; ++l) H[i][j][l] = Interval(0.0);
                    H[i][0][0] = Auu[i];
                    H[i][0][1] = H[i][1][0] = Auv[i];
                    H[i][1][1] = Avv[i];
                    H[i][2][2] = -Buu[i];
                    H[i][2][3] = H[i][3][2] = -Buv[i];
                    H[i][3][3] = -Bvv[i];
                }
            }
            double f[3], jac[3][4], h[3][4][4];
            gen::pair_FJ(k, u, f, jac);
            gen::pair_D2(k, u, h);
            for (int i = 0; i < 3; ++i) {
                EXPECT_TRUE(shapes::contains(F[i], f[i])) << "pair " << k;
                for (int j = 0; j < 4; ++j) {
                    EXPECT_TRUE(shapes::contains(J[i][j], jac[i][j]))
                        << "pair " << k << " J " << i << j;
                    for (int l = 0; l < 4; ++l)
                        EXPECT_TRUE(shapes::contains(H[i][j][l], h[i][j][l])) << "pair " << k;
                }
            }
        }
    }
}
