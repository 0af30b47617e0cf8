// The interval type's contract with the code generator, built with assertions
// on: the guard sets and restores the rounding mode, the self-test passes,
// operations without a guard assert, and the documented choices at domain
// edges, NaN, division by zero and the helpers hold.
#include <gtest/gtest.h>
#include <shapes/interval.hpp>

#include <cfenv>
#include <climits>
#include <limits>

namespace shapes {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same(Interval a, Interval b) {
    return a.lo == b.lo && a.hi == b.hi;
}

TEST(IntervalGuard, SetsUpwardAndRestoresPreviousMode) {
    for (const int mode : {FE_TONEAREST, FE_DOWNWARD, FE_TOWARDZERO, FE_UPWARD}) {
        ASSERT_EQ(std::fesetround(mode), 0);
        {
            const RoundingGuard guard;
            EXPECT_EQ(std::fegetround(), FE_UPWARD);
        }
        EXPECT_EQ(std::fegetround(), mode);
    }
    std::fesetround(FE_TONEAREST);
}

TEST(IntervalGuard, Nests) {
    {
        const RoundingGuard outer;
        {
            const RoundingGuard inner;
            EXPECT_EQ(std::fegetround(), FE_UPWARD);
        }
        EXPECT_EQ(std::fegetround(), FE_UPWARD);
    }
    EXPECT_EQ(std::fegetround(), FE_TONEAREST);
}

// The round-to-nearest windows around libm hand FE_UPWARD back.
TEST(IntervalGuard, ElementaryFunctionsKeepUpwardMode) {
    const RoundingGuard guard;
    const Interval x(0.5, 0.75);
    for (const Interval r : {exp(x), log(x), sin(x), cos(x), tan(x), asin(x), acos(x), atan(x),
                             atan2(x, x), pow(x, x)}) {
        EXPECT_FALSE(is_nan(r));
        EXPECT_EQ(std::fegetround(), FE_UPWARD);
    }
}

TEST(IntervalSelfTest, PassesAndRestoresMode) {
    for (const int mode : {FE_TONEAREST, FE_DOWNWARD}) {
        std::fesetround(mode);
        EXPECT_TRUE(interval_self_test());
        EXPECT_EQ(std::fegetround(), mode);
    }
    std::fesetround(FE_TONEAREST);
}

TEST(IntervalSelfTest, OneThirdStraddles) {
    const RoundingGuard guard;
    const Interval third = Interval(1.0) / Interval(3.0);
    EXPECT_LT(third.lo, third.hi);
    EXPECT_EQ(detail::next_up(third.lo), third.hi);
}

TEST(IntervalGuardDeathTest, OperationWithoutGuardAsserts) {
    std::fesetround(FE_TONEAREST);
    volatile double sink = 0.0;
    EXPECT_DEATH(sink = (Interval(1.0) + Interval(2.0)).hi, "RoundingGuard");
    EXPECT_DEATH(sink = sin(Interval(1.0)).hi, "RoundingGuard");
    EXPECT_DEATH(sink = Interval(2.0, 1.0).lo, "lo <= hi");
    (void)sink;
}

TEST(IntervalContract, DomainEdgesClipOrGiveNaN) {
    const RoundingGuard guard;
    EXPECT_TRUE(same(sqrt(Interval(-1.0, 4.0)), {0.0, 2.0}));
    EXPECT_TRUE(same(sqrt(Interval(0.0)), {0.0, 0.0}));
    EXPECT_TRUE(same(sqrt(Interval(-1.0, 0.0)), {0.0, 0.0}));
    EXPECT_TRUE(is_nan(sqrt(Interval(-2.0, -1.0))));
    EXPECT_TRUE(same(log(Interval(0.0, 1.0)), {-kInf, 0.0}));
    EXPECT_TRUE(same(log(Interval(1.0)), {0.0, 0.0}));
    EXPECT_TRUE(is_nan(log(Interval(-1.0, 0.0))));
    EXPECT_TRUE(is_nan(log(Interval(0.0))));
    EXPECT_TRUE(same(asin(Interval(-1.0, 1.0)), {-detail::kHalfPiHi, detail::kHalfPiHi}));
    EXPECT_TRUE(same(asin(Interval(0.0, 2.0)), {0.0, detail::kHalfPiHi}));
    EXPECT_TRUE(is_nan(asin(Interval(1.5, 2.0))));
    EXPECT_TRUE(same(acos(Interval(-1.0, 1.0)), {0.0, detail::kPiHi}));
    EXPECT_TRUE(is_nan(acos(Interval(-3.0, -2.0))));
    EXPECT_TRUE(is_nan(pow(Interval(-2.0, -1.0), Interval(1.0, 2.0))));
    EXPECT_TRUE(is_nan(pow(Interval(-2.0, 0.0), Interval(1.0, 2.0))));
    const Interval root = pow(Interval(0.0, 4.0), Interval(0.5));
    EXPECT_EQ(root.lo, 0.0);
    EXPECT_TRUE(contains(root, 2.0));
}

TEST(IntervalContract, ExactValuesAreNotWidened) {
    const RoundingGuard guard;
    EXPECT_TRUE(same(exp(Interval(0.0)), {1.0, 1.0}));
    EXPECT_TRUE(same(sin(Interval(0.0)), {0.0, 0.0}));
    EXPECT_TRUE(same(tan(Interval(0.0)), {0.0, 0.0}));
    EXPECT_TRUE(same(asin(Interval(0.0)), {0.0, 0.0}));
    EXPECT_TRUE(same(atan(Interval(0.0)), {0.0, 0.0}));
    EXPECT_EQ(acos(Interval(1.0)).lo, 0.0);
    EXPECT_EQ(cos(Interval(0.0)).hi, 1.0);
    EXPECT_TRUE(same(pow(Interval(1.0), Interval(-5.0, 7.0)), {1.0, 1.0}));
    EXPECT_TRUE(same(Interval(3.0) * Interval(5.0), {15.0, 15.0}));
}

TEST(IntervalContract, DivisionByZeroAndZeroTimesInfinity) {
    const RoundingGuard guard;
    EXPECT_TRUE(same(Interval(1.0, 2.0) / Interval(0.0, 1.0), {-kInf, kInf}));
    EXPECT_TRUE(same(Interval(1.0, 2.0) / Interval(0.0), {-kInf, kInf}));
    EXPECT_TRUE(same(Interval(0.0) * Interval(-kInf, kInf), {0.0, 0.0}));
    EXPECT_TRUE(same(Interval(0.0, 1.0) * Interval(1.0, kInf), {0.0, kInf}));
    EXPECT_TRUE(same(Interval(1.0, kInf) / Interval(1.0, kInf), {0.0, kInf}));
}

TEST(IntervalContract, NaNPropagates) {
    const RoundingGuard guard;
    const Interval n(kNaN, kNaN), x(1.0, 2.0);
    for (const Interval r :
         {n + x,      x - n,          n * x,       x / n,      -n,         sqr(n),    sqrt(n),
          exp(n),     log(n),         sin(n),      cos(n),     tan(n),     asin(n),   acos(n),
          atan(n),    atan2(n, x),    atan2(x, n), powi(n, 3), powi(n, 0), pow(n, x), pow(x, n),
          hull(n, x), intersect(x, n)})
        EXPECT_TRUE(is_nan(r));
    EXPECT_FALSE(contains(n, 1.0));
    EXPECT_TRUE(is_nan(intersect(Interval(0.0, 1.0), Interval(2.0, 3.0))));
}

TEST(IntervalContract, Powi) {
    const RoundingGuard guard;
    EXPECT_TRUE(same(powi(Interval(-2.0, 3.0), 0), {1.0, 1.0}));
    EXPECT_TRUE(same(powi(Interval(-2.0, 3.0), 2), {0.0, 9.0}));
    EXPECT_TRUE(same(powi(Interval(-2.0, 3.0), 3), {-8.0, 27.0}));
    EXPECT_TRUE(same(powi(Interval(-3.0, -2.0), 2), {4.0, 9.0}));
    EXPECT_TRUE(same(powi(Interval(2.0, 4.0), -1), {0.25, 0.5}));
    EXPECT_TRUE(same(powi(Interval(-4.0, -2.0), -1), {-0.5, -0.25}));
    EXPECT_TRUE(same(powi(Interval(-1.0, 1.0), -2), {-kInf, kInf}));
    const Interval tiny = powi(Interval(2.0), INT_MIN); // 2^-(2^31): 1 / [DBL_MAX, inf]
    EXPECT_EQ(tiny.lo, 0.0);
    EXPECT_LT(tiny.hi, 1e-300);
    EXPECT_TRUE(same(powi(Interval(0.5, 2.0), INT_MAX), {0.0, kInf}));
}

// glibc reduces huge arguments accurately: the result is a few ulps wide.
TEST(IntervalContract, HugeArgumentsStayTight) {
    const RoundingGuard guard;
    for (const double x : {1e22, 1e300, std::numeric_limits<double>::max()}) {
        for (const Interval r : {sin(Interval(x)), cos(Interval(x)), tan(Interval(x))}) {
            EXPECT_LT(r.lo, r.hi);
            EXPECT_LT(r.hi - r.lo, 16 * std::abs(r.lo) * std::numeric_limits<double>::epsilon())
                << x;
        }
    }
}

// At the double closest to a multiple of pi/2, cos is 2^-61 and glibc's is 8
// ulps off; the documented reduction allowance, not the step widening, covers
// it, and makes the result about 2^-89 wide.
TEST(IntervalContract, WorstCaseReductionGetsTheAllowance) {
    const RoundingGuard guard;
    const Interval c = cos(Interval(0x1.6ac5b262ca1ffp+849));
    EXPECT_LE(c.lo, -0x1.14ae72e6ba22fp-61); // MPFR: -0x1.14ae72e6ba22f...p-61
    EXPECT_GE(c.hi, -0x1.14ae72e6ba22ep-61);
    EXPECT_GE(c.hi - c.lo, 2 * detail::kReductionError);
    EXPECT_LE(c.hi - c.lo, 3 * detail::kReductionError);
}

TEST(IntervalContract, Helpers) {
    const RoundingGuard guard;
    const Interval x(-1.0, 3.0), y(2.0, 5.0);
    EXPECT_TRUE(contains(x, -1.0));
    EXPECT_FALSE(contains(x, 3.5));
    EXPECT_EQ(width(x), 4.0);
    EXPECT_EQ(width(Interval(-kInf, 0.0)), kInf);
    EXPECT_EQ(mid(x), 1.0);
    EXPECT_EQ(mid(Interval(-kInf, kInf)), 0.0);
    EXPECT_EQ(mid(Interval(0.0, kInf)), std::numeric_limits<double>::max());
    EXPECT_EQ(mid(Interval(std::numeric_limits<double>::denorm_min())),
              std::numeric_limits<double>::denorm_min());
    EXPECT_EQ(
        mid(Interval(-std::numeric_limits<double>::max(), std::numeric_limits<double>::max())),
        0.0);
    EXPECT_TRUE(same(hull(x, y), {-1.0, 5.0}));
    EXPECT_TRUE(same(intersect(x, y), {2.0, 3.0}));
    EXPECT_EQ(mag(x), 3.0);
    EXPECT_EQ(mig(x), 0.0);
    EXPECT_EQ(mig(Interval(-4.0, -2.0)), 2.0);
    EXPECT_EQ(mag(Interval(-4.0, -2.0)), 4.0);
    EXPECT_TRUE(same(-x, {-3.0, 1.0}));
    Interval z = x;
    z += 1.0;
    z *= 2.0;
    EXPECT_TRUE(same(z, {0.0, 8.0}));
}

} // namespace
} // namespace shapes
