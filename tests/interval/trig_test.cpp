// sin, cos and tan at and around the doubles nearest k pi/2, where the
// quadrant logic, the sign of libm's results and argument reduction are all
// tested hardest: every k up to 2000, random k up to 10^6, and k = m 2^j with
// 53-bit m, reaching 10^300. Each x_k is tried as a point, with its
// neighbours, and inside intervals of a few ulps and of widths up to 2.
#include "mpfi_reference.hpp"

namespace shapes::test {
namespace {

// The double nearest k pi/2 for k = m 2^j.
double nearest_multiple_of_half_pi(std::uint64_t m, long j) {
    mpfr_t pi;
    mpfr_init2(pi, 256 + 64 + j);
    mpfr_const_pi(pi, MPFR_RNDN);
    mpfr_mul_ui(pi, pi, static_cast<unsigned long>(m), MPFR_RNDN);
    mpfr_mul_2si(pi, pi, j - 1, MPFR_RNDN);
    const double x = mpfr_get_d(pi, MPFR_RNDN);
    mpfr_clear(pi);
    return x;
}

std::vector<double> multiples_of_half_pi() {
    std::vector<double> xs;
    for (std::uint64_t k = 1; k <= 2000; ++k) xs.push_back(nearest_multiple_of_half_pi(k, 0));
    Sampler s(31);
    for (int i = 0; i < 2000; ++i)
        xs.push_back(
            nearest_multiple_of_half_pi(static_cast<std::uint64_t>(s.integer(2001, 1000000)), 0));
    xs.push_back(nearest_multiple_of_half_pi(1000000, 0));
    for (int i = 0; i < 2000; ++i) {
        const std::uint64_t m = (std::uint64_t{1} << 52) | (s.bits() >> 12);
        xs.push_back(nearest_multiple_of_half_pi(m, s.integer(0, 940)));
    }
    return xs;
}

// Intervals around x: the point, its neighbours, a few ulps either side, and
// (while x's ulp is small enough for it to mean anything) widths 0.25 and 2.
std::vector<Interval> around(double x) {
    using detail::next_down, detail::next_up;
    std::vector<Interval> out = {
        x, next_up(x), next_down(x), {next_down(x), next_up(x)}, {x, next_up(next_up(next_up(x)))}};
    if (x < 1e15) {
        out.push_back({x - 0.25, x});
        out.push_back({x, x + 0.25});
        out.push_back({x - 1.0, x + 1.0});
    }
    const std::size_t n = out.size();
    for (std::size_t i = 0; i < n; ++i) out.push_back(-out[i]);
    return out;
}

TEST(IntervalTrig, NearMultiplesOfHalfPi) {
    Tally ts("sin k*pi/2"), tc("cos k*pi/2"), tt("tan k*pi/2");
    for (const double x : multiples_of_half_pi()) {
        for (const Interval v : around(x)) {
            const std::string what = show(v);
            auto describe = [&] { return what; };
            const Interval rs = reference(mpfi_sin, v), rc = reference(mpfi_cos, v),
                           rt = reference(mpfi_tan, v);
            const auto [sincos, tan_allowance] = trig_allowance(v, rt);
            // Width 3 or more (x + 3 ulps once ulps reach 1) is [-1, 1] by contract.
            const bool narrow = guarded([&] { return Interval(width(v)); }).lo < 3.0;
            ts.check(guarded([&] { return sin(v); }), rs, narrow, kElementarySlack, describe,
                     sincos);
            tc.check(guarded([&] { return cos(v); }), rc, narrow, kElementarySlack, describe,
                     sincos);
            tt.check(guarded([&] { return tan(v); }), rt, narrow && rt.lo > -kInf && rt.hi < kInf,
                     kElementarySlack, describe, tan_allowance);
        }
    }
    ts.report();
    tc.report();
    tt.report();
}

// A maximum or minimum strictly inside: the result must reach +-1 exactly.
TEST(IntervalTrig, InteriorExtremesAreExact) {
    const double half_pi = detail::kHalfPiLo;
    const Interval s = guarded([&] { return sin(Interval(half_pi - 0.5, half_pi + 0.5)); });
    EXPECT_EQ(s.hi, 1.0);
    const Interval c = guarded([&] { return cos(Interval(2 * half_pi - 0.5, 2 * half_pi + 0.5)); });
    EXPECT_EQ(c.lo, -1.0);
    const Interval wide = guarded([] { return sin(Interval(0.0, 3.0)); });
    EXPECT_EQ(wide.lo, -1.0);
    EXPECT_EQ(wide.hi, 1.0);
}

} // namespace
} // namespace shapes::test
