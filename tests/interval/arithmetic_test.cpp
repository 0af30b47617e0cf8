// + - * /, unary -, sqr and sqrt against MPFI, on 10^5 random inputs per
// operation (fixed seed) and on every combination of edge values. These are
// exactly rounded, so they must match MPFI's enclosure to the last bit
// (slack 0), except division by an interval containing 0 (the entire line).
#include "mpfi_reference.hpp"

namespace shapes::test {
namespace {

constexpr int kRandomCases = 100000;

double arithmetic_value(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.4) return s.magnitude(-1074, 1024);
    if (pick < 0.8) return s.uniform(-100.0, 100.0);
    return s.any_finite();
}

template <class Ours, class Reference, class Tight>
void check_binary(Tally& t, Interval a, Interval b, Ours ours, Reference ref, Tight tight) {
    const Interval r = guarded([&] { return ours(a, b); });
    t.check(r, ref(a, b), tight(a, b), 0, [&] { return show(a) + ", " + show(b); });
}

// Random pairs, then points x points over the edge values, then a spread of
// edge-interval pairs (every 11th partner, about 2 * 10^5 pairs).
template <class Ours, class Reference, class Tight>
void run_binary(const char* name, std::uint64_t seed, Ours ours, Reference ref, Tight tight) {
    Tally t(name);
    Sampler s(seed);
    auto value = [&] { return arithmetic_value(s); };
    for (int i = 0; i < kRandomCases; ++i)
        check_binary(t, s.interval(value), s.interval(value), ours, ref, tight);
    for (const double a : edge_values())
        for (const double b : edge_values()) check_binary(t, a, b, ours, ref, tight);
    const std::vector<Interval> edges = edge_intervals();
    for (std::size_t i = 0; i < edges.size(); ++i)
        for (std::size_t j = i % 11; j < edges.size(); j += 11)
            check_binary(t, edges[i], edges[j], ours, ref, tight);
    t.report();
}

auto always = [](Interval, Interval) { return true; };

TEST(IntervalArithmetic, Add) {
    run_binary(
        "add", 1, [](Interval a, Interval b) { return a + b; },
        [](Interval a, Interval b) { return reference(mpfi_add, a, b); }, always);
}

TEST(IntervalArithmetic, Sub) {
    run_binary(
        "sub", 2, [](Interval a, Interval b) { return a - b; },
        [](Interval a, Interval b) { return reference(mpfi_sub, a, b); }, always);
}

TEST(IntervalArithmetic, Mul) {
    run_binary(
        "mul", 3, [](Interval a, Interval b) { return a * b; },
        [](Interval a, Interval b) { return reference(mpfi_mul, a, b); }, always);
}

// detail::point_times(c, x), the generated kernels' product of a constant
// and an interval (shapes/poly.hpp), gives Interval(c) * x's bits, signed
// zeros and infinities included: it is as sound as the product above.
TEST(IntervalArithmetic, PointTimesIsTheProductBitForBit) {
    Sampler s(71);
    const std::vector<double> edges = edge_values();
    auto value = [&] {
        if (s.chance(0.3)) return edges[size_t(s.integer(0, int(edges.size()) - 1))];
        return s.chance(0.5) ? s.magnitude(-30, 30) : s.any_finite();
    };
    long cases = 0;
    for (int k = 0; k < 200000; ++k) {
        const double c = value();
        Interval x = s.interval(value);
        if (s.chance(0.05)) x = {-kInf, s.chance(0.5) ? x.hi : kInf};
        if (s.chance(0.05)) x = {x.lo, kInf};
        const Interval ours = guarded([&] { return detail::point_times(c, x); });
        const Interval ref = guarded([&] { return Interval(c) * x; });
        ASSERT_EQ(std::bit_cast<std::uint64_t>(ours.lo), std::bit_cast<std::uint64_t>(ref.lo))
            << c << " * " << show(x);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(ours.hi), std::bit_cast<std::uint64_t>(ref.hi))
            << c << " * " << show(x);
        ++cases;
    }
    const Interval nan = guarded([] { return detail::point_times(2.0, detail::nan_interval()); });
    EXPECT_TRUE(is_nan(nan));
    EXPECT_EQ(cases, 200000);
}

// The widening of libm values takes kLibmSteps next_up steps at once where it
// can; it must give the steps' bits everywhere, the boundaries of its fast
// path included (DBL_MIN, DBL_MAX - k ulp, zero, subnormals, infinities).
TEST(IntervalArithmetic, WideningIsKLibmStepsOfNextUp) {
    auto steps_up = [](double x) {
        for (int i = 0; i < detail::kLibmSteps; ++i) x = detail::next_up(x);
        return x;
    };
    auto steps_down = [](double x) {
        for (int i = 0; i < detail::kLibmSteps; ++i) x = detail::next_down(x);
        return x;
    };
    std::vector<double> xs = edge_values();
    for (const double b : {DBL_MIN, DBL_MAX, std::numeric_limits<double>::denorm_min(), 0.0, 1.0})
        for (int d = -8; d <= 8; ++d) {
            const auto bits = std::bit_cast<std::uint64_t>(b) + std::uint64_t(std::int64_t(d));
            const double x = std::bit_cast<double>(bits);
            if (x == x) {
                xs.push_back(x);
                xs.push_back(-x);
            }
        }
    xs.push_back(kInf);
    xs.push_back(-kInf);
    Sampler s(97);
    for (int k = 0; k < 100000; ++k)
        xs.push_back(s.chance(0.5) ? s.magnitude(-320, 308) : s.any_finite());
    for (const double x : xs) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(detail::widen_up(x)),
                  std::bit_cast<std::uint64_t>(steps_up(x)))
            << x;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(detail::widen_down(x)),
                  std::bit_cast<std::uint64_t>(steps_down(x)))
            << x;
    }
    EXPECT_TRUE(std::isnan(detail::widen_up(detail::kNaN)));
    EXPECT_GT(xs.size(), 100000u);
}

// A divisor containing 0 gives the entire line by contract (MPFI: NaN for
// [0, 0] / [0, 0], a half-line for [1, 2] / [0, 1]).
TEST(IntervalArithmetic, Div) {
    run_binary(
        "div", 4, [](Interval a, Interval b) { return a / b; },
        [](Interval a, Interval b) {
            return contains(b, 0.0) ? detail::entire() : reference(mpfi_div, a, b);
        },
        [](Interval, Interval b) { return !contains(b, 0.0); });
}

TEST(IntervalArithmetic, DivByZeroIsEntire) {
    for (const Interval b :
         {Interval(0.0), Interval(0.0, 1.0), Interval(-1.0, 0.0), Interval(-1.0, 2.0)}) {
        const Interval r = guarded([&] { return Interval(1.0, 2.0) / b; });
        EXPECT_EQ(r.lo, -kInf) << show(b);
        EXPECT_EQ(r.hi, kInf) << show(b);
    }
}

// Unary operations over random intervals and every edge interval.
template <class Ours, class Reference>
void run_unary(const char* name, std::uint64_t seed, Ours ours, Reference ref) {
    Tally t(name);
    Sampler s(seed);
    auto value = [&] { return arithmetic_value(s); };
    auto one = [&](Interval x) {
        const Interval r = guarded([&] { return ours(x); });
        t.check(r, ref(x), true, 0, [&] { return show(x); });
    };
    for (int i = 0; i < kRandomCases; ++i) one(s.interval(value));
    for (const Interval x : edge_intervals()) one(x);
    t.report();
}

TEST(IntervalArithmetic, Neg) {
    run_unary(
        "neg", 5, [](Interval x) { return -x; }, [](Interval x) { return reference(mpfi_neg, x); });
}

TEST(IntervalArithmetic, Sqr) {
    run_unary(
        "sqr", 6, [](Interval x) { return sqr(x); },
        [](Interval x) { return reference(mpfi_sqr, x); });
}

// Our sqrt clips to [0, inf) and is NaN only for intervals entirely below 0;
// MPFI is NaN for any negative part, so it gets the clipped interval.
TEST(IntervalArithmetic, Sqrt) {
    run_unary(
        "sqrt", 7, [](Interval x) { return sqrt(x); },
        [](Interval x) {
            if (x.hi < 0.0) return Interval(detail::kNaN, detail::kNaN);
            return reference(mpfi_sqrt, {std::max(x.lo, 0.0), x.hi});
        });
}

TEST(IntervalArithmetic, MixedWithDouble) {
    const Interval x(1.0, 2.0);
    const Interval r = guarded([&] { return 2.0 * x + 1.0 - x / 4.0; });
    // 2x + 1 - x/4 over [1, 2] by interval rules: [3, 5] - [0.25, 0.5].
    EXPECT_EQ(r.lo, 2.5);
    EXPECT_EQ(r.hi, 4.75);
    const Interval third = guarded([] { return 1.0 / Interval(3.0); });
    EXPECT_LT(third.lo, third.hi);
}

} // namespace
} // namespace shapes::test
