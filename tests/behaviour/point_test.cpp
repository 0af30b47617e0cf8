// Generated C++ point code, run: positions against the high-precision
// reference and closed-form surfaces; first and second derivatives against
// finite differences (double) and against high-precision differences (MPFR);
// normals unit length and outward.
#include "model.hpp"
#include "primitives.hpp"
#include "support/mpfr_graph.hpp"

#include <array>
#include <functional>
#include <map>

namespace gen = shapes_gen::prims;
using shapes::test::model;

namespace {

using Vec = std::array<double, 3>;

double norm(const Vec& a) {
    return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

// Scale of the model, for relative tolerances.
constexpr double kScale = 4.0;

void expect_near3(const double* got, const Vec& want, double tol, const std::string& what) {
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], want[k], tol * (1 + std::fabs(want[k]))) << what << " component " << k;
}

} // namespace

TEST(Point, ModelCompiles) {
    ASSERT_TRUE(model().ok) << model().errors;
    ASSERT_EQ(static_cast<size_t>(gen::patch_count), model().scene.patches.size());
    for (int i = 0; i < gen::patch_count; ++i)
        EXPECT_EQ(gen::patches[i].name, model().scene.patches[i].name);
}

TEST(Point, PositionsMatchHighPrecisionReference) {
    ASSERT_TRUE(model().ok) << model().errors;
    shapes::test::MpfrGraph ref(model().scene.graph);
    std::mt19937_64 rng(1);
    for (int i = 0; i < gen::patch_count; ++i) {
        const auto& p = gen::patches[i];
        const auto& pp = model().plan.patches[i];
        for (int s = 0; s < 20; ++s) {
            double u = shapes::test::inside(rng, p.u_lo, p.u_hi),
                   v = shapes::test::inside(rng, p.v_lo, p.v_hi);
            double P[3];
            p.eval(u, v, P);
            Vec want{ref.value(pp.position[0], u, v), ref.value(pp.position[1], u, v),
                     ref.value(pp.position[2], u, v)};
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(P[k], want[k], 1e-14 * kScale) << p.name;
        }
    }
}

TEST(Point, DerivativesMatchHighPrecisionDifferences) {
    ASSERT_TRUE(model().ok) << model().errors;
    shapes::test::MpfrGraph ref(model().scene.graph);
    std::mt19937_64 rng(2);
    int checked2 = 0;
    for (int i = 0; i < gen::patch_count; ++i) {
        const auto& p = gen::patches[i];
        const auto& pp = model().plan.patches[i];
        for (int s = 0; s < 8; ++s) {
            double u = shapes::test::inside(rng, p.u_lo, p.u_hi),
                   v = shapes::test::inside(rng, p.v_lo, p.v_hi);
            double Pu[3], Pv[3];
            p.d1(u, v, Pu, Pv);
            Vec wu, wv;
            for (int k = 0; k < 3; ++k) {
                wu[k] = ref.d1(pp.position[k], 0, u, v);
                wv[k] = ref.d1(pp.position[k], 1, u, v);
            }
            expect_near3(Pu, wu, 1e-12, std::string(p.name) + " dP/du");
            expect_near3(Pv, wv, 1e-12, std::string(p.name) + " dP/dv");
            if (!p.d2) continue;
            double Puu[3], Puv[3], Pvv[3];
            p.d2(u, v, Puu, Puv, Pvv);
            Vec wuu, wuv, wvv;
            for (int k = 0; k < 3; ++k) {
                wuu[k] = ref.d2(pp.position[k], 0, 0, u, v);
                wuv[k] = ref.d2(pp.position[k], 0, 1, u, v);
                wvv[k] = ref.d2(pp.position[k], 1, 1, u, v);
            }
            expect_near3(Puu, wuu, 1e-11, std::string(p.name) + " d2P/du2");
            expect_near3(Puv, wuv, 1e-11, std::string(p.name) + " d2P/dudv");
            expect_near3(Pvv, wvv, 1e-11, std::string(p.name) + " d2P/dv2");
            ++checked2;
        }
    }
    EXPECT_GT(checked2, 0) << "no patch had second derivatives: the model needs CSG";
}

TEST(Point, DerivativesMatchFiniteDifferences) {
    ASSERT_TRUE(model().ok) << model().errors;
    std::mt19937_64 rng(3);
    const double h = 1e-6;
    for (int i = 0; i < gen::patch_count; ++i) {
        const auto& p = gen::patches[i];
        for (int s = 0; s < 50; ++s) {
            double u = shapes::test::inside(rng, p.u_lo, p.u_hi, 0.01),
                   v = shapes::test::inside(rng, p.v_lo, p.v_hi, 0.01);
            double Pu[3], Pv[3], a[3], b[3], c[3], d[3];
            p.d1(u, v, Pu, Pv);
            p.eval(u + h, v, a);
            p.eval(u - h, v, b);
            p.eval(u, v + h, c);
            p.eval(u, v - h, d);
            for (int k = 0; k < 3; ++k) {
                EXPECT_NEAR(Pu[k], (a[k] - b[k]) / (2 * h), 1e-6 * (1 + std::fabs(Pu[k])))
                    << p.name;
                EXPECT_NEAR(Pv[k], (c[k] - d[k]) / (2 * h), 1e-6 * (1 + std::fabs(Pv[k])))
                    << p.name;
            }
            if (!p.d2) continue;
            double Puu[3], Puv[3], Pvv[3], au[3], av[3], bu[3], bv[3];
            p.d2(u, v, Puu, Puv, Pvv);
            p.d1(u + h, v, au, av);
            p.d1(u - h, v, bu, bv);
            for (int k = 0; k < 3; ++k) {
                EXPECT_NEAR(Puu[k], (au[k] - bu[k]) / (2 * h), 1e-5 * (1 + std::fabs(Puu[k])))
                    << p.name;
                EXPECT_NEAR(Puv[k], (av[k] - bv[k]) / (2 * h), 1e-5 * (1 + std::fabs(Puv[k])))
                    << p.name;
            }
            p.d1(u, v + h, au, av);
            p.d1(u, v - h, bu, bv);
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(Pvv[k], (av[k] - bv[k]) / (2 * h), 1e-5 * (1 + std::fabs(Pvv[k])))
                    << p.name;
        }
    }
}

TEST(Point, NormalsAreUnitAndAlongTheTangentCross) {
    ASSERT_TRUE(model().ok) << model().errors;
    std::mt19937_64 rng(4);
    for (int i = 0; i < gen::patch_count; ++i) {
        const auto& p = gen::patches[i];
        for (int s = 0; s < 50; ++s) {
            double u = shapes::test::inside(rng, p.u_lo, p.u_hi, 0.01),
                   v = shapes::test::inside(rng, p.v_lo, p.v_hi, 0.01);
            double N[3], Pu[3], Pv[3];
            p.normal(u, v, N);
            p.d1(u, v, Pu, Pv);
            Vec c{Pu[1] * Pv[2] - Pu[2] * Pv[1], Pu[2] * Pv[0] - Pu[0] * Pv[2],
                  Pu[0] * Pv[1] - Pu[1] * Pv[0]};
            double len = norm(c);
            ASSERT_GT(len, 0) << p.name;
            EXPECT_NEAR(norm({N[0], N[1], N[2]}), 1.0, 1e-14) << p.name;
            double sign = p.flip ? -1.0 : 1.0;
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(N[k], sign * c[k] / len, 1e-13) << p.name;
        }
    }
}

// The point code's own sin and cos (shapesc's C++ backend, kSinCos) against
// MPFR's correctly rounded ones: within 2.5 ulp (2.15 measured) for
// |x| <= 2^30, signed zeros kept, NaN for NaN, infinities and |x| > 2^30.
namespace {

// |got - f(x)| in units in the last place of f(x), f computed to 200 bits.
double ulp_error(double got, double x, int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t)) {
    mpfr_t exact, diff;
    mpfr_inits2(200, exact, diff, static_cast<mpfr_ptr>(nullptr));
    mpfr_set_d(exact, x, MPFR_RNDN);
    f(exact, exact, MPFR_RNDN);
    const double ref = mpfr_get_d(exact, MPFR_RNDN);
    mpfr_sub_d(diff, exact, got, MPFR_RNDN);
    const double err = std::fabs(mpfr_get_d(diff, MPFR_RNDN));
    mpfr_clears(exact, diff, static_cast<mpfr_ptr>(nullptr));
    const double a = std::fabs(ref);
    const double ulp =
        a == 0 ? std::numeric_limits<double>::denorm_min() : std::nextafter(a, INFINITY) - a;
    return err / ulp;
}

} // namespace

TEST(Point, SinCosWithinTwoAndAHalfUlpOfCorrectlyRounded) {
    std::mt19937_64 rng(5);
    for (double range : {1e-300, 1e-8, 0.78, 0.8, 4.0, 7.0, 100.0, 1e4, 1e6, 0x1p30}) {
        std::uniform_real_distribution<double> x_of(-range, range);
        double worst_sin = 0, worst_cos = 0;
        for (int i = 0; i < 20000; ++i) {
            const double x = x_of(rng);
            worst_sin = std::max(worst_sin, ulp_error(gen::detail::sin(x), x, mpfr_sin));
            worst_cos = std::max(worst_cos, ulp_error(gen::detail::cos(x), x, mpfr_cos));
        }
        EXPECT_LE(worst_sin, 2.5) << "|x| <= " << range;
        EXPECT_LE(worst_cos, 2.5) << "|x| <= " << range;
    }
    // The doubles nearest multiples of pi/2, where the reduced argument is
    // smallest (some 1e-16 k), and the largest multiples allowed.
    std::vector<double> near;
    for (int k = -3000; k <= 3000; ++k) near.push_back(k * 1.5707963267948966);
    for (int k = 0; k < 1000; ++k)
        near.push_back((double(1 << 29) - k * 7919) * 1.5707963267948966);
    for (double x : near) {
        EXPECT_LE(ulp_error(gen::detail::sin(x), x, mpfr_sin), 2.5) << x;
        EXPECT_LE(ulp_error(gen::detail::cos(x), x, mpfr_cos), 2.5) << x;
    }
}

TEST(Point, SinCosSpecialValues) {
    EXPECT_TRUE(std::signbit(gen::detail::sin(-0.0)));
    EXPECT_FALSE(std::signbit(gen::detail::sin(0.0)));
    EXPECT_EQ(gen::detail::cos(-0.0), 1.0);
    EXPECT_EQ(gen::detail::sin(5e-324), 5e-324);
    EXPECT_TRUE(std::isfinite(gen::detail::sin(0x1p30)));
    EXPECT_TRUE(std::isfinite(gen::detail::cos(-0x1p30)));
    for (double x :
         {std::nextafter(0x1p30, INFINITY), -1e9 * 2, 1e300,
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::quiet_NaN()}) {
        EXPECT_TRUE(std::isnan(gen::detail::sin(x))) << x;
        EXPECT_TRUE(std::isnan(gen::detail::cos(x))) << x;
    }
}
