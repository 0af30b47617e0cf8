// exp log sin cos tan asin acos atan atan2 powi pow against MPFI (and MPFR
// for powi and pow, which MPFI lacks), on 10^5 random inputs per function
// (fixed seed) and on every edge interval. Where the interval type promises
// tightness, results may exceed the reference by kElementarySlack steps. Where it deliberately
// gives up (sin and cos of intervals 3 or wider, tan over a pole, atan2 over the origin or the
// branch cut, powi with k < 0 over 0) only containment is checked.
#include "mpfi_reference.hpp"

#include <climits>

namespace shapes::test {
namespace {

constexpr int kRandomCases = 100000;
const Interval kNaNInterval(detail::kNaN, detail::kNaN);

double exp_value(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.6) return s.uniform(-750.0, 715.0);
    if (pick < 0.8) return s.uniform(-5.0, 5.0);
    return s.magnitude(-1074, 1024);
}
double positive_value(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.7) return s.magnitude(-1074, 1024, false);
    if (pick < 0.85) return s.uniform(0.0, 10.0);
    return s.uniform(-2.0, 10.0);
}
double trig_value(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.4) return s.uniform(-10.0, 10.0);
    if (pick < 0.6) return s.uniform(-1e6, 1e6);
    return s.magnitude(-1074, 1024);
}
double unit_value(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.5) return s.uniform(-1.1, 1.1);
    if (pick < 0.75)
        return (s.chance(0.5) ? -1.0 : 1.0) * (1.0 - std::ldexp(1.0, -s.integer(1, 53)));
    return s.magnitude(-1074, 0);
}
double atan_value(Sampler& s) {
    return s.chance(0.5) ? s.magnitude(-1074, 1024) : s.uniform(-20.0, 20.0);
}

double guarded_width(Interval x) {
    const RoundingGuard guard;
    return width(x);
}

Allowance no_allowance(Interval, Interval) {
    return {};
}

Allowance sincos_allowance(Interval x, Interval ref) {
    return trig_allowance(x, ref).first;
}
Allowance tan_allowance(Interval x, Interval ref) {
    return trig_allowance(x, ref).second;
}

template <class Ours, class Reference, class Tight, class Value>
void run_unary(const char* name, std::uint64_t seed, Ours ours, Reference ref, Tight tight,
               Value value, Allowance (*allowance)(Interval, Interval) = no_allowance) {
    Tally t(name);
    Sampler s(seed);
    auto one = [&](Interval x) {
        const Interval r = guarded([&] { return ours(x); });
        const Interval expected = ref(x);
        t.check(
            r, expected, tight(x), kElementarySlack, [&] { return show(x); },
            allowance(x, expected));
    };
    for (int i = 0; i < kRandomCases; ++i) one(s.interval([&] { return value(s); }));
    for (const Interval x : edge_intervals()) one(x);
    t.report();
}

auto always = [](Interval) { return true; };

// Clips x to [lo, hi] for MPFI, which is NaN for any part outside a domain.
Interval clipped_reference(Unary f, Interval x, double lo, double hi) {
    if (x.hi < lo || x.lo > hi) return kNaNInterval;
    return reference(f, {std::max(x.lo, lo), std::min(x.hi, hi)});
}

TEST(IntervalElementary, Exp) {
    run_unary(
        "exp", 11, [](Interval x) { return exp(x); },
        [](Interval x) { return reference(mpfi_exp, x); }, always, exp_value);
}

TEST(IntervalElementary, Log) {
    run_unary(
        "log", 12, [](Interval x) { return log(x); },
        [](Interval x) {
            return x.hi <= 0.0 ? kNaNInterval : clipped_reference(mpfi_log, x, 0.0, kInf);
        },
        always, positive_value);
}

TEST(IntervalElementary, Sin) {
    run_unary(
        "sin", 13, [](Interval x) { return sin(x); },
        [](Interval x) { return reference(mpfi_sin, x); },
        [](Interval x) { return guarded_width(x) < 3.0; }, trig_value, sincos_allowance);
}

TEST(IntervalElementary, Cos) {
    run_unary(
        "cos", 14, [](Interval x) { return cos(x); },
        [](Interval x) { return reference(mpfi_cos, x); },
        [](Interval x) { return guarded_width(x) < 3.0; }, trig_value, sincos_allowance);
}

// Tight wherever MPFI finds no pole; a pole our test misses shows up as a
// containment failure, a pole it imagines as a tightness failure.
TEST(IntervalElementary, Tan) {
    run_unary(
        "tan", 15, [](Interval x) { return tan(x); },
        [](Interval x) { return reference(mpfi_tan, x); },
        [](Interval x) {
            const Interval r = reference(mpfi_tan, x);
            return guarded_width(x) < 3.0 && r.lo > -kInf && r.hi < kInf;
        },
        trig_value, tan_allowance);
}

TEST(IntervalElementary, Asin) {
    run_unary(
        "asin", 16, [](Interval x) { return asin(x); },
        [](Interval x) { return clipped_reference(mpfi_asin, x, -1.0, 1.0); }, always, unit_value);
}

TEST(IntervalElementary, Acos) {
    run_unary(
        "acos", 17, [](Interval x) { return acos(x); },
        [](Interval x) { return clipped_reference(mpfi_acos, x, -1.0, 1.0); }, always, unit_value);
}

TEST(IntervalElementary, Atan) {
    run_unary(
        "atan", 18, [](Interval x) { return atan(x); },
        [](Interval x) { return reference(mpfi_atan, x); }, always, atan_value);
}

// Binary functions: random pairs, edge points x edge points, and a spread of
// edge-interval pairs (every 23rd partner).
template <class Ours, class Reference, class Tight, class Value>
void run_binary(const char* name, std::uint64_t seed, Ours ours, Reference ref, Tight tight,
                Value value_a, Value value_b) {
    Tally t(name);
    Sampler s(seed);
    auto one = [&](Interval a, Interval b) {
        const Interval r = guarded([&] { return ours(a, b); });
        t.check(r, ref(a, b), tight(a, b), kElementarySlack,
                [&] { return show(a) + ", " + show(b); });
    };
    for (int i = 0; i < kRandomCases; ++i)
        one(s.interval([&] { return value_a(s); }), s.interval([&] { return value_b(s); }));
    for (const double a : edge_values())
        for (const double b : edge_values()) one(a, b);
    const std::vector<Interval> edges = edge_intervals();
    for (std::size_t i = 0; i < edges.size(); ++i)
        for (std::size_t j = i % 23; j < edges.size(); j += 23) one(edges[i], edges[j]);
    t.report();
}

// Boxes holding the origin give [-pi, pi] by contract (MPFI 1.5.3 returns an
// inverted interval for some of them).
TEST(IntervalElementary, Atan2) {
    run_binary(
        "atan2", 19, [](Interval y, Interval x) { return atan2(y, x); },
        [](Interval y, Interval x) {
            if (contains(y, 0.0) && contains(x, 0.0))
                return Interval(-detail::kPiHi, detail::kPiHi);
            return reference(mpfi_atan2, y, x);
        },
        [](Interval y, Interval x) { return !(contains(y, 0.0) && x.lo <= 0.0); }, atan_value,
        atan_value);
}

TEST(IntervalElementary, Atan2OriginAndCutAreFullCircle) {
    const Interval full(-detail::kPiHi, detail::kPiHi);
    for (const auto& [y, x] : {std::pair<Interval, Interval>{0.0, 0.0},
                               {{-1.0, 1.0}, {-1.0, 1.0}},
                               {{0.0, 1.0}, {0.0, 1.0}},
                               {{-1.0, 1.0}, {-3.0, -2.0}},
                               {{0.0, 1.0}, {-3.0, -2.0}}}) {
        const Interval r = guarded([&] { return atan2(y, x); });
        EXPECT_EQ(r.lo, full.lo) << show(y) << ", " << show(x);
        EXPECT_EQ(r.hi, full.hi) << show(y) << ", " << show(x);
    }
}

// x^k from MPFR at the endpoints: monotone on each side of 0, and even powers
// reach 0 when x holds it. k < 0 over 0 is the entire line by contract.
Interval powi_reference(Interval x, int k) {
    if (k == 0) return {1.0, 1.0};
    if (k < 0 && contains(x, 0.0)) return detail::entire();
    mpfr_t a, r;
    mpfr_inits2(kRefPrec, a, r, static_cast<mpfr_ptr>(nullptr));
    auto at = [&](double v, mpfr_rnd_t rnd) {
        mpfr_set_d(a, v, MPFR_RNDN);
        mpfr_pow_si(r, a, k, rnd);
        return mpfr_get_d(r, rnd);
    };
    double lo = std::min(at(x.lo, MPFR_RNDD), at(x.hi, MPFR_RNDD));
    const double hi = std::max(at(x.lo, MPFR_RNDU), at(x.hi, MPFR_RNDU));
    mpfr_clears(a, r, static_cast<mpfr_ptr>(nullptr));
    if (k % 2 == 0 && contains(x, 0.0)) lo = 0.0;
    return {lo, hi};
}

TEST(IntervalElementary, Powi) {
    Tally t("powi");
    Sampler s(20);
    auto one = [&](Interval x, int k) {
        const Interval r = guarded([&] { return powi(x, k); });
        t.check(r, powi_reference(x, k), !(k < 0 && contains(x, 0.0)), kElementarySlack,
                [&] { return show(x) + " ^ " + std::to_string(k); });
    };
    const int special_k[] = {1, -1, 2, -2, 3, 64, -64, 101, 1000, -1000, INT_MAX, INT_MIN};
    auto value = [&] { return s.chance(0.5) ? s.uniform(-3.0, 3.0) : s.magnitude(-40, 40); };
    for (int i = 0; i < kRandomCases; ++i) {
        const int k = s.chance(0.9) ? s.integer(-25, 25) : special_k[s.integer(0, 11)];
        one(s.interval(value), k);
    }
    for (const Interval x : edge_intervals())
        for (const int k : special_k) one(x, k);
    t.report();
}

// exp(y log x) over x > 0 from MPFI at 128 bits where everything is finite
// and x > 0; elsewhere (x reaching 0, infinite endpoints) from MPFR's pow at
// the corners, where the extremes lie.
Interval pow_reference(Interval x, Interval y) {
    if (x.hi <= 0.0) return kNaNInterval;
    const Interval base(x.lo > 0.0 ? x.lo : 0.0, x.hi); // +0: MPFR's pow(-0, -1) is -inf
    if (base.lo > 0.0 && base.hi < kInf && y.lo > -kInf && y.hi < kInf) {
        Ref a(base), b(y), l, m, r;
        mpfi_log(l.get(), a.get());
        mpfi_mul(m.get(), b.get(), l.get());
        mpfi_exp(r.get(), m.get());
        return r.outward();
    }
    mpfr_t a, b, r;
    mpfr_inits2(kRefPrec, a, b, r, static_cast<mpfr_ptr>(nullptr));
    double lo = kInf, hi = -kInf;
    for (const double xv : {base.lo, base.hi})
        for (const double yv : {y.lo, y.hi}) {
            mpfr_set_d(a, xv, MPFR_RNDN);
            mpfr_set_d(b, yv, MPFR_RNDN);
            mpfr_pow(r, a, b, MPFR_RNDD);
            lo = std::min(lo, mpfr_get_d(r, MPFR_RNDD));
            mpfr_pow(r, a, b, MPFR_RNDU);
            hi = std::max(hi, mpfr_get_d(r, MPFR_RNDU));
        }
    mpfr_clears(a, b, r, static_cast<mpfr_ptr>(nullptr));
    return {lo, hi};
}

double pow_base(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.5) return s.magnitude(-30, 30, false);
    if (pick < 0.8) return s.uniform(0.0, 4.0);
    return s.uniform(-1.0, 4.0);
}
double pow_exponent(Sampler& s) {
    const double pick = s.uniform(0.0, 1.0);
    if (pick < 0.6) return s.uniform(-10.0, 10.0);
    if (pick < 0.8) return s.uniform(-200.0, 200.0);
    return s.magnitude(-30, 10);
}

TEST(IntervalElementary, Pow) {
    Tally t("pow");
    Sampler s(21);
    auto one = [&](Interval x, Interval y) {
        const Interval r = guarded([&] { return pow(x, y); });
        t.check(r, pow_reference(x, y), true, kElementarySlack,
                [&] { return show(x) + " ^ " + show(y); });
    };
    for (int i = 0; i < kRandomCases; ++i)
        one(s.interval([&] { return pow_base(s); }), s.interval([&] { return pow_exponent(s); }));
    for (const double a : edge_values())
        for (const double b : edge_values()) one(a, b);
    const std::vector<Interval> edges = edge_intervals();
    for (std::size_t i = 0; i < edges.size(); ++i)
        for (std::size_t j = i % 23; j < edges.size(); j += 23) one(edges[i], edges[j]);
    t.report();
}

} // namespace
} // namespace shapes::test
