// What the interval tests share: reference enclosures from MPFI, a distance in
// representable doubles, random and edge inputs, and the tally that checks
// containment and tightness and reports the worst case.
//
// A reference is computed at kRefPrec bits and rounded outward to doubles: it
// encloses the exact image and is the tightest double interval that does, up
// to one step where an endpoint of the exact image lies within 2^-128 of a
// double without being one. Our result must contain it (soundness) and, where
// the interval type promises tightness, exceed it by at most a few steps: a
// result of [-inf, inf] fails.
#pragma once

#include <gtest/gtest.h>
#include <mpfi.h>
#include <shapes/interval.hpp>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace shapes::test {

inline constexpr mpfr_prec_t kRefPrec = 128;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kTrueMin = std::numeric_limits<double>::denorm_min();

// Steps the elementary functions may exceed the reference by: the widening,
// one step of libm error, one of rounding the reference.
inline constexpr std::int64_t kElementarySlack = detail::kLibmSteps + 2;

// An MPFI interval at kRefPrec bits.
class Ref {
  public:
    Ref() { mpfi_init2(v_, kRefPrec); }
    explicit Ref(Interval x) : Ref() { mpfi_interv_d(v_, x.lo, x.hi); }
    Ref(const Ref&) = delete;
    Ref& operator=(const Ref&) = delete;
    ~Ref() { mpfi_clear(v_); }
    mpfi_ptr get() { return v_; }

    // The smallest double interval containing this one. Built field by field:
    // an inverted result (MPFI 1.5.3's atan2 gives [pi, 0] for y = [0, 1],
    // x = [0, 0]) must reach Tally as a failure, not trip our assertion.
    Interval outward() const {
        if (mpfi_nan_p(v_)) return {detail::kNaN, detail::kNaN};
        mpfr_t t;
        mpfr_init2(t, kRefPrec);
        Interval r;
        mpfi_get_left(t, v_);
        r.lo = mpfr_get_d(t, MPFR_RNDD);
        mpfi_get_right(t, v_);
        r.hi = mpfr_get_d(t, MPFR_RNDU);
        mpfr_clear(t);
        return r;
    }

  private:
    mpfi_t v_;
};

using Unary = int (*)(mpfi_ptr, mpfi_srcptr);
using Binary = int (*)(mpfi_ptr, mpfi_srcptr, mpfi_srcptr);

inline Interval reference(Unary f, Interval x) {
    Ref a(x), r;
    f(r.get(), a.get());
    return r.outward();
}
inline Interval reference(Binary f, Interval x, Interval y) {
    Ref a(x), b(y), r;
    f(r.get(), a.get(), b.get());
    return r.outward();
}

// Position of x among all doubles, so that differences count representable
// numbers; -0 and +0 share a position.
inline std::int64_t ordinal(double x) {
    const auto i = std::bit_cast<std::int64_t>(x);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
}
// Doubles stepped from a up to b (negative if b < a).
inline std::int64_t steps(double a, double b) {
    const __int128 d = static_cast<__int128>(ordinal(b)) - ordinal(a);
    const __int128 cap = std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(d > cap ? cap : d < -cap ? -cap : d);
}

inline std::string show(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", x);
    return buf;
}
inline std::string show(Interval x) {
    return "[" + show(x.lo) + ", " + show(x.hi) + "]";
}

// Absolute widening the interval type documents beyond its step slack (the
// argument-reduction error of sin, cos and tan), at each end.
struct Allowance {
    double lo = 0.0, hi = 0.0;
};

// The argument-reduction error the type allows for sin and cos (first) and
// tan (second) over x, twice: once widened on purpose, once because glibc's
// value may itself be off by that much. tan is increasing, so its lo comes
// from x.lo and its hi from x.hi; ref is the reference result.
inline std::pair<Allowance, Allowance> trig_allowance(Interval x, Interval ref) {
    const double e = 2.0 * std::max(detail::reduction_error(x.lo), detail::reduction_error(x.hi));
    return {{e, e},
            {4.0 * detail::tan_reduction_error(x.lo, ref.lo),
             4.0 * detail::tan_reduction_error(x.hi, ref.hi)}};
}

// Containment and tightness bookkeeping for one function.
class Tally {
  public:
    explicit Tally(std::string name) : name_(std::move(name)) {}

    // ours must contain ref (NaN iff ref is NaN). When `tight`, it may exceed
    // ref, widened by `allowance`, by at most `slack` steps at each end.
    // `what` names the inputs.
    template <class Describe>
    void check(Interval ours, Interval ref, bool tight, std::int64_t slack, Describe what,
               Allowance allowance = {}) {
        ++cases_;
        if (ref.lo > ref.hi) {
            fail(what(), ours, ref, "reference is not an interval (MPFI bug?)");
            return;
        }
        const bool ours_nan = is_nan(ours), ref_nan = is_nan(ref);
        if (ref_nan || ours_nan) {
            if (ref_nan != ours_nan) fail(what(), ours, ref, "NaN mismatch");
            return;
        }
        if (!(ours.lo <= ours.hi) || ours.lo == kInf || ours.hi == -kInf) {
            fail(what(), ours, ref, "not a valid interval");
            return;
        }
        if (!(ours.lo <= ref.lo && ref.hi <= ours.hi)) {
            fail(what(), ours, ref, "does not contain the reference");
            return;
        }
        if (!tight) return;
        ++tight_cases_;
        // Widened outward in round-to-nearest, then one more step.
        const double bound_lo =
            allowance.lo > 0.0 ? detail::next_down(ref.lo - allowance.lo) : ref.lo;
        const double bound_hi =
            allowance.hi > 0.0 ? detail::next_up(ref.hi + allowance.hi) : ref.hi;
        const std::int64_t excess = std::max(steps(ours.lo, bound_lo), steps(bound_hi, ours.hi));
        if (excess > worst_excess_) {
            worst_excess_ = excess;
            worst_case_ = what() + " -> " + show(ours) + " vs " + show(ref);
        }
        if (excess > slack) fail(what(), ours, ref, "wider than allowed");
        const double ref_width = ref.hi - ref.lo, our_width = ours.hi - ours.lo;
        if (ref_width > 0.0 && our_width < kInf && our_width / ref_width > worst_ratio_)
            worst_ratio_ = our_width / ref_width;
    }

    long cases() const { return cases_; }
    long failures() const { return failures_; }

    // One line for the test log; the whole test fails if any case did.
    void report() const {
        std::printf("[ tightness] %-10s %7ld cases, %7ld tight-checked: worst excess %lld steps, "
                    "worst width ratio %.4g\n",
                    name_.c_str(), cases_, tight_cases_, static_cast<long long>(worst_excess_),
                    worst_ratio_);
        if (!worst_case_.empty())
            std::printf("[ tightness] %-10s worst: %s\n", name_.c_str(), worst_case_.c_str());
        EXPECT_EQ(failures_, 0) << name_ << ": " << failures_ << " of " << cases_
                                << " cases failed";
    }

  private:
    void fail(const std::string& what, Interval ours, Interval ref, const char* why) {
        if (++failures_ <= 8)
            ADD_FAILURE() << name_ << " " << why << ": " << what << " -> ours " << show(ours)
                          << ", reference " << show(ref);
    }

    std::string name_;
    long cases_ = 0, tight_cases_ = 0, failures_ = 0;
    std::int64_t worst_excess_ = 0;
    double worst_ratio_ = 1.0;
    std::string worst_case_;
};

// Runs f under its own guard, as a generated kernel would.
template <class F> Interval guarded(F f) {
    const RoundingGuard guard;
    return f();
}

// Random inputs from a fixed seed.
class Sampler {
  public:
    explicit Sampler(std::uint64_t seed) : rng_(seed) {}

    double uniform(double a, double b) {
        return std::uniform_real_distribution<double>(a, b)(rng_);
    }
    int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
    bool chance(double p) { return uniform(0.0, 1.0) < p; }
    std::uint64_t bits() { return rng_(); }
    // |x| in [2^emin, 2^emax), log-uniform, every mantissa bit random.
    double magnitude(int emin, int emax, bool either_sign = true) {
        const double m = 1.0 + std::ldexp(static_cast<double>(rng_() >> 11), -53);
        const double x = std::ldexp(m, integer(emin, emax - 1));
        return either_sign && chance(0.5) ? -x : x;
    }
    // Any finite double, uniform over bit patterns.
    double any_finite() {
        for (;;) {
            const double x = std::bit_cast<double>(rng_());
            if (std::isfinite(x)) return x;
        }
    }
    // A point, a narrow interval or the hull of two values drawn by value().
    template <class Value> Interval interval(Value value) {
        const double pick = uniform(0.0, 1.0);
        const double c = value();
        if (pick < 0.3) return {c, c};
        double d;
        if (pick < 0.65) {
            const double scale = c == 0.0 ? 1.0 : std::fabs(c);
            d = c + scale * std::ldexp(1.0, -integer(1, 60));
            if (!std::isfinite(d)) d = c;
        } else {
            d = value();
        }
        return {std::min(c, d), std::max(c, d)};
    }

  private:
    std::mt19937_64 rng_;
};

// Doubles that break implementations: signed zeros, subnormals, the ends of
// the normal range, neighbours of 1, pi and pi/2, the exp overflow and
// underflow thresholds, huge values and the double closest to a multiple of
// pi/2 (6381956970095103 * 2^797).
inline std::vector<double> edge_values() {
    const double base[] = {0.0,
                           kTrueMin,
                           3 * kTrueMin,
                           DBL_MIN / 2,
                           detail::next_down(DBL_MIN),
                           DBL_MIN,
                           1e-300,
                           1e-20,
                           0x1p-60,
                           0.1,
                           1.0 / 3.0,
                           0.5,
                           detail::next_down(1.0),
                           1.0,
                           detail::next_up(1.0),
                           2.0,
                           0x1.5bf0a8b145769p+1,
                           3.0,
                           detail::kHalfPiLo,
                           detail::kHalfPiHi,
                           detail::kPiLo,
                           detail::kPiHi,
                           10.0,
                           100.0,
                           709.782712893384,
                           710.0,
                           745.1332191019411,
                           746.0,
                           1e22,
                           0x1p53,
                           1e300,
                           0x1.6ac5b262ca1ffp+849,
                           detail::next_down(DBL_MAX),
                           DBL_MAX};
    std::vector<double> v;
    for (const double x : base) {
        v.push_back(x);
        v.push_back(-x);
    }
    return v;
}

// Points at the edge values, every interval between two of them, half-lines
// from each, and the entire line.
inline std::vector<Interval> edge_intervals() {
    const std::vector<double> v = edge_values();
    std::vector<Interval> out;
    for (const double a : v) {
        out.push_back({a, a});
        out.push_back({-kInf, a});
        out.push_back({a, kInf});
        for (const double b : v)
            if (a < b) out.push_back({a, b});
    }
    out.push_back({-kInf, kInf});
    return out;
}

} // namespace shapes::test
