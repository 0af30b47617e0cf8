// Sound interval arithmetic for generated interval kernels.
//
// An Interval [lo, hi] encloses every real value an expression can take over a
// parameter box. Every operation here returns a superset of the exact image of
// its arguments, never a subset: the bake's proofs (no zero in a box,
// Kantorovich's K < 1/2) are only as good as this. Invariants of every value:
//   - lo <= hi, lo < +inf, hi > -inf; an infinite endpoint means "unbounded"
//     (division by an interval containing 0 gives [-inf, inf]);
//   - or both endpoints NaN: "the operation's domain was violated" (sqrt of
//     an interval entirely below 0, log of one entirely <= 0, asin beyond
//     [-1, 1], pow with base entirely <= 0). NaN propagates through every
//     operation and is tested with is_nan(); nothing ever returns an empty or
//     inverted interval silently. An argument that only partly leaves a
//     domain is clipped to it: sqrt([-1, 4]) = [0, 2], log([-1, e]) =
//     [-inf, 1], asin([0, 2]) = [0, pi/2].
// How soundness is obtained:
//   - Arithmetic uses the hardware's directed rounding. RoundingGuard sets
//     FE_UPWARD once per kernel call; upper bounds are plain a op b, lower
//     bounds -((-a) op b). Every operation that rounds asserts (debug builds)
//     that the mode is FE_UPWARD. Translation units that use this header need
//     SHAPES_INTERVAL_FLAGS (-frounding-math -ffp-contract=off
//     -fno-fast-math): without -frounding-math the compiler may fold
//     -((-a) op b) into a op b. interval_self_test() catches that at start-up.
//   - Elementary functions call glibc's libm in round-to-nearest, the only
//     mode its error bounds are analysed for (libms' argument reductions have
//     lost all accuracy in directed modes), and widen each endpoint outward
//     by kLibmSteps representable numbers; see that constant for why 3.
//     Results are clamped to the function's range (sin in [-1, 1], exp >= 0,
//     asin in [-pi/2, pi/2] with pi/2 rounded up, ...).
//   - sin, cos and tan never reduce arguments in double: the quadrant of each
//     endpoint is read off the signs of glibc's sin and cos, whose argument
//     reduction is accurate enough for every double to get the sign right.
//     It is not always accurate to 1 ulp (kReductionError).
// Targets IEEE binary64 with FLT_EVAL_METHOD == 0 (x86_64 SSE2, AArch64).
#pragma once

#include <bit>
#include <cassert>
#include <cfenv>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error                                                                                             \
    "shapes/interval.hpp needs IEEE semantics: -frounding-math -ffp-contract=off, never -ffast-math"
#endif

static_assert(std::numeric_limits<double>::is_iec559, "interval arithmetic needs IEEE doubles");
static_assert(FLT_EVAL_METHOD == 0, "x87 excess precision would round twice; use SSE2 or AArch64");

namespace shapes {

struct Interval {
    double lo, hi;

    // [0, 0], like double{}.
    constexpr Interval() : lo(0.0), hi(0.0) {}
    // The point [x, x]. A decimal literal is not exactly its double: the code
    // generator encloses such constants itself.
    constexpr Interval(double x) : lo(x), hi(x) {
        assert(x != std::numeric_limits<double>::infinity() &&
               x != -std::numeric_limits<double>::infinity() && "a point must be finite");
    }
    constexpr Interval(double lo_, double hi_) : lo(lo_), hi(hi_) {
        assert(!(lo_ > hi_) && "Interval(lo, hi) needs lo <= hi");
    }
};

namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The doubles nearest pi and pi/2 lie below them, so these bracket them.
inline constexpr double kPiLo = 0x1.921fb54442d18p+1;
inline constexpr double kPiHi = 0x1.921fb54442d19p+1;
inline constexpr double kHalfPiLo = 0x1.921fb54442d18p+0;
inline constexpr double kHalfPiHi = 0x1.921fb54442d19p+0;

// glibc documents (manual, "Known Maximum Errors in Math Functions", from
// sysdeps/x86_64/fpu/libm-test-ulps) at most 1 ulp for exp, log, pow, sin,
// cos, tan, asin, acos, atan and atan2 in double, round-to-nearest; the
// current implementations carry error analyses near 0.52-0.55 ulp. glibc
// measures an error in ulps of the correctly rounded result r. The exact value
// is within 1/2 ulp(r) of r and the returned value v within 1 ulp(r), so
// stepping from v towards the exact value crosses at most 2 spacings below r
// (the spacing halves when r is a power of two) and 1 above it: 3 steps cover
// a 1-ulp function in every binade. The MPFI tests in tests/interval still
// pass with 1 step: 3 is what the documented bound needs, not what was seen.
inline constexpr int kLibmSteps = 3;

// glibc reduces sin and cos arguments of magnitude >= 105414357 (tan: > 1e8)
// with branred, in double-double arithmetic, so the reduced argument carries
// an absolute error the 1-ulp figure does not cover where the result is tiny.
// At 0x1.6ac5b262ca1ffp+849, the double closest to a multiple of pi/2 (reduced
// argument 2^-61), that error is 2^-110: glibc 2.36's cos is 8 ulps off and
// tan 14. Past 2^26 we therefore allow an argument error of 2^-90, a margin of
// 2^20 over what was observed: sin and cos move by at most that much, tan by
// at most that times 1 + tan^2. Only results within about 2^-37 of zero (or,
// for tan, of a pole) get measurably wider. Below 2^26 glibc's reduction is
// far more accurate than the 1-ulp bound needs. This rests on glibc's
// behaviour, not on a published bound for branred.
inline constexpr double kLargeArgument = 0x1p26;
inline constexpr double kReductionError = 0x1p-90;

constexpr double next_up(double x) {
    if (x != x || x == kInf) return x;
    if (x == 0.0) return std::numeric_limits<double>::denorm_min();
    const auto bits = std::bit_cast<std::uint64_t>(x);
    return std::bit_cast<double>(x > 0.0 ? bits + 1 : bits - 1);
}
constexpr double next_down(double x) {
    return -next_up(-x);
}

// kLibmSteps next_up steps. Away from zero and infinity (the values libm
// returns almost always) that is kLibmSteps added to the magnitude's bits of a
// positive x or taken from a negative one's, as one integer operation; the
// steps themselves are taken only near zero, at the largest doubles, and for
// NaN and infinities. Each gives the loop's bits (tested on every boundary).
constexpr double widen_up(double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    constexpr std::uint64_t k = kLibmSteps, lowest = 0x0010000000000000ull, // DBL_MIN
        top = 0x7fefffffffffffffull - k;                                    // DBL_MAX - k ulp
    const std::uint64_t mag = bits & 0x7fffffffffffffffull;
    if (mag >= lowest && mag <= top) return std::bit_cast<double>(x > 0.0 ? bits + k : bits - k);
    for (int i = 0; i < kLibmSteps; ++i) x = next_up(x);
    return x;
}
constexpr double widen_down(double x) {
    return -widen_up(-x);
}

constexpr double min2(double a, double b) {
    return b < a ? b : a;
}
constexpr double max2(double a, double b) {
    return b > a ? b : a;
}
constexpr double abs1(double a) {
    return a < 0.0 ? -a : a;
}

inline double reduction_error(double x) {
    return abs1(x) >= kLargeArgument ? kReductionError : 0.0;
}
// The argument error times tan' = 1 + tan^2, taken at the libm value t and
// quadrupled: over the at most 2^-90 between the two, tan^2 changes by far
// less (|t| < 2^62 for any double).
inline double tan_reduction_error(double x, double t) {
    const double e = reduction_error(x);
    return e == 0.0 ? 0.0 : 4.0 * e * (1.0 + t * t);
}
// A libm value v widened by kLibmSteps and then by an absolute error e >= 0,
// rounded outward (upward mode: -(e - w) <= w - e).
inline double below(double v, double e) {
    return -(e - widen_down(v));
}
inline double above(double v, double e) {
    return widen_up(v) + e;
}

constexpr Interval nan_interval() {
    return {kNaN, kNaN};
}
constexpr Interval entire() {
    return {-kInf, kInf};
}

// The rounding mode double arithmetic uses, as an FE_ constant. On x86-64
// that is the SSE control register's (MXCSR): reading it is one instruction,
// where glibc's fegetround is a call that reads the x87 control word, and a
// guard nested in a live one (every generated kernel the bake calls) only
// reads the mode. MXCSR's rounding field (bits 13-14) shifted right by 3 is
// the x87 field's FE_ value. Elsewhere, fegetround.
#if defined(__x86_64__) && defined(__SSE2__)
inline int rounding_mode() {
    unsigned csr;
    asm volatile("stmxcsr %0" : "=m"(csr) : : "memory");
    return static_cast<int>((csr & 0x6000u) >> 3);
}
static_assert(FE_UPWARD == (0x4000 >> 3) && FE_DOWNWARD == (0x2000 >> 3) &&
                  FE_TOWARDZERO == (0x6000 >> 3) && FE_TONEAREST == 0,
              "x86-64's FE_ values are the x87 rounding field");
#else
inline int rounding_mode() {
    return std::fegetround();
}
#endif

inline void check_rounding() {
    assert(rounding_mode() == FE_UPWARD && "shapes::Interval operations need a live RoundingGuard");
}

// Rounded-down and rounded-up endpoint products, with 0 * inf = 0: an
// infinite endpoint stands for unbounded finite values, and any of them times
// an exact zero is zero.
inline double mul_down(double a, double b) {
    return (a == 0.0 || b == 0.0) ? 0.0 : -((-a) * b);
}
inline double mul_up(double a, double b) {
    return (a == 0.0 || b == 0.0) ? 0.0 : a * b;
}
inline double div_down(double a, double b) {
    return -((-a) / b);
}

// x^n for x >= 0 by binary powering, rounded down (up). Every partial product
// is a lower (upper) bound of a non-negative number and products of
// non-negative numbers are monotone, so rounding each step keeps the bound.
// Partial products move monotonically away from 1, so 0 * inf never occurs.
inline double pow_down(double x, unsigned n) {
    double r = 1.0;
    for (double b = x; n != 0; n >>= 1) {
        if (n & 1u) r = -((-r) * b);
        if (n > 1) b = -((-b) * b);
    }
    return r;
}
inline double pow_up(double x, unsigned n) {
    double r = 1.0;
    for (double b = x; n != 0; n >>= 1) {
        if (n & 1u) r = r * b;
        if (n > 1) b = b * b;
    }
    return r;
}

// --- libm in round-to-nearest ------------------------------------------------
// Each window is a separate non-inlined function: GCC does not treat
// fesetround as a barrier for floating-point arithmetic (PR 34678), so the
// caller's upward-rounded operations must not be able to move into it. The
// volatile copies pin the libm calls between the two mode switches even
// where -fno-math-errno lets GCC treat them as pure.

// The switches themselves: on x86-64 only the SSE control register (MXCSR)
// is changed, which is all that double arithmetic and glibc's double libm
// read; fesetround also rewrites the x87 control word and costs several
// times more, and at two switches per elementary function it was half of
// the bake's time. The x87 word keeps FE_UPWARD, so fegetround() still
// reports the interval mode. Elsewhere, fesetround.
#if defined(__x86_64__) && defined(__SSE2__)
inline void libm_window_open() {
    unsigned csr;
    asm volatile("stmxcsr %0" : "=m"(csr) : : "memory");
    csr &= ~0x6000u; // rounding control 00: to nearest
    asm volatile("ldmxcsr %0" : : "m"(csr) : "memory");
}
inline void libm_window_close() {
    unsigned csr;
    asm volatile("stmxcsr %0" : "=m"(csr) : : "memory");
    csr = (csr & ~0x6000u) | 0x4000u; // rounding control 10: upward
    asm volatile("ldmxcsr %0" : : "m"(csr) : "memory");
}
#else
inline void libm_window_open() {
    std::fesetround(FE_TONEAREST);
}
inline void libm_window_close() {
    std::fesetround(FE_UPWARD);
}
#endif

enum class Libm { exp, log, sin, cos, tan, asin, acos, atan };
enum class Libm2 { atan2, pow };

struct Pair {
    double a, b;
};
struct Quad {
    double v[4];
};

inline double call(Libm f, double x) {
    switch (f) {
    case Libm::exp:
        return std::exp(x);
    case Libm::log:
        return std::log(x);
    case Libm::sin:
        return std::sin(x);
    case Libm::cos:
        return std::cos(x);
    case Libm::tan:
        return std::tan(x);
    case Libm::asin:
        return std::asin(x);
    case Libm::acos:
        return std::acos(x);
    case Libm::atan:
        return std::atan(x);
    }
    return kNaN;
}
inline double call(Libm2 f, double a, double b) {
    switch (f) {
    case Libm2::atan2:
        return std::atan2(a, b);
    case Libm2::pow:
        return std::pow(a, b);
    }
    return kNaN;
}

// f(a), f(b).
[[gnu::noinline]] inline Pair nearest(Libm f, double a, double b) {
    volatile double in[2] = {a, b};
    libm_window_open();
    volatile double out[2] = {call(f, in[0]), call(f, in[1])};
    libm_window_close();
    return {out[0], out[1]};
}
// f(a), g(a), f(b), g(b).
[[gnu::noinline]] inline Quad nearest(Libm f, Libm g, double a, double b) {
    volatile double in[2] = {a, b};
    libm_window_open();
    volatile double out[4] = {call(f, in[0]), call(g, in[0]), call(f, in[1]), call(g, in[1])};
    libm_window_close();
    return {{out[0], out[1], out[2], out[3]}};
}

// sin(a), cos(a), sin(b), cos(b): what both interval sin and cos need. Kernels
// take sin and cos of the same argument (a revolution's angle) in a row and
// again in each derivative, so the last few results are kept, per thread,
// keyed by the arguments' bits; a value is the same whichever call computed
// it. glibc's sincos shares sin's and cos's reduction and kernels (and their
// error bounds) and costs little more than one of them.
struct SinCosMemo {
    static constexpr int size = 4;
    uint64_t key[size][2] = {};
    Quad value[size] = {};
    bool used[size] = {};
    int next = 0;
};
inline SinCosMemo& sincos_memo() {
    static thread_local SinCosMemo memo;
    return memo;
}
[[gnu::noinline]] inline Quad sincos_window(double a, double b) {
    volatile double in[2] = {a, b};
    libm_window_open();
    double s0, c0, s1, c1;
#if defined(__GLIBC__)
    ::sincos(in[0], &s0, &c0);
    ::sincos(in[1], &s1, &c1);
#else
    s0 = std::sin(in[0]), c0 = std::cos(in[0]), s1 = std::sin(in[1]), c1 = std::cos(in[1]);
#endif
    volatile double out[4] = {s0, c0, s1, c1};
    libm_window_close();
    return {{out[0], out[1], out[2], out[3]}};
}
inline Quad nearest_sincos(double a, double b) {
    SinCosMemo& m = sincos_memo();
    const uint64_t ka = std::bit_cast<uint64_t>(a), kb = std::bit_cast<uint64_t>(b);
    for (int i = 0; i < SinCosMemo::size; ++i)
        if (m.used[i] && m.key[i][0] == ka && m.key[i][1] == kb) return m.value[i];
    const Quad q = sincos_window(a, b);
    const int i = m.next;
    m.next = (m.next + 1) % SinCosMemo::size;
    m.key[i][0] = ka;
    m.key[i][1] = kb;
    m.value[i] = q;
    m.used[i] = true;
    return q;
}
// f(a0, b), f(a1, b).
[[gnu::noinline]] inline Pair nearest(Libm2 f, double a0, double a1, double b) {
    volatile double in[3] = {a0, a1, b};
    libm_window_open();
    volatile double out[2] = {call(f, in[0], in[2]), call(f, in[1], in[2])};
    libm_window_close();
    return {out[0], out[1]};
}
// f at the four corners: (a0, b0), (a0, b1), (a1, b0), (a1, b1).
[[gnu::noinline]] inline Quad nearest(Libm2 f, double a0, double a1, double b0, double b1) {
    volatile double in[4] = {a0, a1, b0, b1};
    libm_window_open();
    volatile double out[4] = {call(f, in[0], in[2]), call(f, in[0], in[3]), call(f, in[1], in[2]),
                              call(f, in[1], in[3])};
    libm_window_close();
    return {{out[0], out[1], out[2], out[3]}};
}

// Quadrant of x mod 2pi, 0 for [0, pi/2) up to 3 for [3pi/2, 2pi), from the
// signs of glibc's sin x and cos x. Those signs are exact: no double lies
// closer than 2^-61 to a multiple of pi/2, far beyond glibc's reduction error
// (kReductionError), so its results never cross zero; cos of a double is
// never zero, and sin of a double is zero only at 0 (quadrant 0).
inline int quadrant(double s, double c) {
    if (c > 0.0) return s >= 0.0 ? 0 : 3;
    return s > 0.0 ? 1 : 2;
}

} // namespace detail

// --- helpers (exact; usable without a guard except width) -------------------

inline bool is_nan(Interval x) {
    return x.lo != x.lo || x.hi != x.hi;
}
inline bool contains(Interval x, double v) {
    return x.lo <= v && v <= x.hi;
}
// hi - lo rounded up; needs a RoundingGuard.
inline double width(Interval x) {
    detail::check_rounding();
    return x.hi - x.lo;
}
// A point of x: the midpoint for bounded x, 0 for the entire line, and
// -+DBL_MAX for half-bounded intervals (as IEEE 1788 mid).
inline double mid(Interval x) {
    if (is_nan(x)) return detail::kNaN;
    if (x.lo == -detail::kInf) return x.hi == detail::kInf ? 0.0 : -DBL_MAX;
    if (x.hi == detail::kInf) return DBL_MAX;
    const double m = 0.5 * x.lo + 0.5 * x.hi;
    return detail::min2(detail::max2(m, x.lo), x.hi);
}
// Smallest interval holding both; NaN if either is.
inline Interval hull(Interval a, Interval b) {
    if (is_nan(a) || is_nan(b)) return detail::nan_interval();
    return {detail::min2(a.lo, b.lo), detail::max2(a.hi, b.hi)};
}
// Common part; NaN if either is NaN or they are disjoint (the empty set).
inline Interval intersect(Interval a, Interval b) {
    if (is_nan(a) || is_nan(b)) return detail::nan_interval();
    const double lo = detail::max2(a.lo, b.lo), hi = detail::min2(a.hi, b.hi);
    if (lo > hi) return detail::nan_interval();
    return {lo, hi};
}
// max |x| over x.
inline double mag(Interval x) {
    if (is_nan(x)) return detail::kNaN;
    return detail::max2(detail::abs1(x.lo), detail::abs1(x.hi));
}
// min |x| over x.
inline double mig(Interval x) {
    if (is_nan(x)) return detail::kNaN;
    if (contains(x, 0.0)) return 0.0;
    return detail::min2(detail::abs1(x.lo), detail::abs1(x.hi));
}

// --- RoundingGuard ------------------------------------------------------------

// Sets FE_UPWARD for its lifetime and restores the previous mode, so the
// rounding mode does not leak into the host (Mesa, the host's own math).
// The mode is per thread. Generated kernels create one per call; guards nest.
class RoundingGuard {
  public:
    // Nested in a live guard (a kernel called from the bake), it only reads
    // the mode: fesetround rewrites both control words and costs far more.
    RoundingGuard() noexcept : previous_(detail::rounding_mode()) {
        if (previous_ != FE_UPWARD) std::fesetround(FE_UPWARD);
    }
    ~RoundingGuard() {
        if (previous_ != FE_UPWARD) std::fesetround(previous_);
    }
    RoundingGuard(const RoundingGuard&) = delete;
    RoundingGuard& operator=(const RoundingGuard&) = delete;

  private:
    int previous_;
};

// --- arithmetic ---------------------------------------------------------------

inline Interval operator-(Interval a) {
    return {-a.hi, -a.lo};
}

// No inf - inf can occur: lo < +inf and hi > -inf.
inline Interval operator+(Interval a, Interval b) {
    detail::check_rounding();
    return {-((-a.lo) - b.lo), a.hi + b.hi};
}
inline Interval operator-(Interval a, Interval b) {
    detail::check_rounding();
    return {-(b.hi - a.lo), a.hi - b.lo};
}

// By the signs of the factors (the classic nine cases): each bound is the
// product of the two endpoints that give the exact extreme, so the result is
// that of the min and max over all four endpoint products, rounded outward,
// with two products instead of eight except where both factors hold 0.
inline Interval operator*(Interval a, Interval b) {
    detail::check_rounding();
    if (is_nan(a) || is_nan(b)) return detail::nan_interval();
#if defined(__SSE2__)
    // Without branches: the four endpoint products up (the upper bound is
    // their maximum) and the four negated ones up (the lower bound is minus
    // their maximum), two at a time. A NaN among them can only be 0 * inf
    // (the inputs are not NaN), which counts as 0 as in mul_down and mul_up.
    // The bounds are the same products the sign cases below pick, so the
    // same bits; the sign cases mispredict on the bake's mixed-sign Taylor
    // coefficients, and this form made wheel2's bake 6% faster.
    {
        const __m128d bb = _mm_set_pd(b.hi, b.lo);
        const __m128d lo = _mm_set1_pd(a.lo), hi = _mm_set1_pd(a.hi);
        __m128d p1 = _mm_mul_pd(lo, bb), p2 = _mm_mul_pd(hi, bb);
        __m128d n1 = _mm_mul_pd(_mm_sub_pd(_mm_setzero_pd(), lo), bb);
        __m128d n2 = _mm_mul_pd(_mm_sub_pd(_mm_setzero_pd(), hi), bb);
        p1 = _mm_and_pd(p1, _mm_cmpord_pd(p1, p1));
        p2 = _mm_and_pd(p2, _mm_cmpord_pd(p2, p2));
        n1 = _mm_and_pd(n1, _mm_cmpord_pd(n1, n1));
        n2 = _mm_and_pd(n2, _mm_cmpord_pd(n2, n2));
        const __m128d p = _mm_max_pd(p1, p2), n = _mm_max_pd(n1, n2);
        const __m128d m = _mm_max_pd(_mm_unpacklo_pd(p, n), _mm_unpackhi_pd(p, n));
        double r[2];
        _mm_storeu_pd(r, m);
        return {-r[1], r[0]};
    }
#endif
    using detail::max2, detail::min2, detail::mul_down, detail::mul_up;
    if (a.lo >= 0.0) {
        if (b.lo >= 0.0) return {mul_down(a.lo, b.lo), mul_up(a.hi, b.hi)};
        if (b.hi <= 0.0) return {mul_down(a.hi, b.lo), mul_up(a.lo, b.hi)};
        return {mul_down(a.hi, b.lo), mul_up(a.hi, b.hi)};
    }
    if (a.hi <= 0.0) {
        if (b.lo >= 0.0) return {mul_down(a.lo, b.hi), mul_up(a.hi, b.lo)};
        if (b.hi <= 0.0) return {mul_down(a.hi, b.hi), mul_up(a.lo, b.lo)};
        return {mul_down(a.lo, b.hi), mul_up(a.lo, b.lo)};
    }
    if (b.lo >= 0.0) return {mul_down(a.lo, b.hi), mul_up(a.hi, b.hi)};
    if (b.hi <= 0.0) return {mul_down(a.hi, b.lo), mul_up(a.lo, b.lo)};
    return {min2(mul_down(a.lo, b.hi), mul_down(a.hi, b.lo)),
            max2(mul_up(a.lo, b.lo), mul_up(a.hi, b.hi))};
}

namespace detail {

// Interval(c) * x for a finite double c: the same bits as operator*, which
// takes the extremes of four endpoint products that here are two, so half
// the multiplications (the generated kernels' constant factors).
inline Interval point_times(double c, Interval x) {
    check_rounding();
    if (is_nan(x)) return nan_interval();
#if defined(__SSE2__)
    const __m128d bb = _mm_set_pd(x.hi, x.lo);
    __m128d p = _mm_mul_pd(_mm_set1_pd(c), bb);
    // -c as 0 - c, as operator* negates: the same zero's sign.
    __m128d n = _mm_mul_pd(_mm_sub_pd(_mm_setzero_pd(), _mm_set1_pd(c)), bb);
    p = _mm_and_pd(p, _mm_cmpord_pd(p, p)); // 0 * inf counts as 0, as in operator*
    n = _mm_and_pd(n, _mm_cmpord_pd(n, n));
    const __m128d m = _mm_max_pd(_mm_unpacklo_pd(p, n), _mm_unpackhi_pd(p, n));
    double r[2];
    _mm_storeu_pd(r, m);
    return {-r[1], r[0]};
#else
    return Interval(c) * x;
#endif
}

} // namespace detail

// A divisor containing 0 gives the entire line [-inf, inf], even where a
// half-line would do ([1, 2] / [0, 1] = [1, inf]) and for [0, 0]. The cases
// below never form inf / inf: the endpoint divided by is finite whenever the
// dividend's endpoint can be infinite.
inline Interval operator/(Interval a, Interval b) {
    detail::check_rounding();
    if (is_nan(a) || is_nan(b)) return detail::nan_interval();
    if (b.lo <= 0.0 && b.hi >= 0.0) return detail::entire();
    using detail::div_down;
    if (b.lo > 0.0) {
        if (a.lo >= 0.0) return {div_down(a.lo, b.hi), a.hi / b.lo};
        if (a.hi <= 0.0) return {div_down(a.lo, b.lo), a.hi / b.hi};
        return {div_down(a.lo, b.lo), a.hi / b.lo};
    }
    if (a.lo >= 0.0) return {div_down(a.hi, b.hi), a.lo / b.lo};
    if (a.hi <= 0.0) return {div_down(a.hi, b.lo), a.lo / b.hi};
    return {div_down(a.hi, b.hi), a.lo / b.hi};
}

inline Interval& operator+=(Interval& a, Interval b) {
    return a = a + b;
}
inline Interval& operator-=(Interval& a, Interval b) {
    return a = a - b;
}
inline Interval& operator*=(Interval& a, Interval b) {
    return a = a * b;
}
inline Interval& operator/=(Interval& a, Interval b) {
    return a = a / b;
}

// x * x without the dependency loss of x * x: sqr([-1, 2]) = [0, 4].
inline Interval sqr(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    if (x.lo >= 0.0) return {-((-x.lo) * x.lo), x.hi * x.hi};
    if (x.hi <= 0.0) return {-((-x.hi) * x.hi), x.lo * x.lo};
    return {0.0, detail::max2(x.lo * x.lo, x.hi * x.hi)};
}

// Hardware sqrt is correctly rounded in the current (upward) mode. Its lower
// bound: r = RU(sqrt(lo)) is exact iff RU(r * r) <= lo; otherwise the double
// below r is below sqrt(lo).
inline Interval sqrt(Interval x) {
    detail::check_rounding();
    if (is_nan(x) || x.hi < 0.0) return detail::nan_interval();
    const double lo = x.lo > 0.0 ? x.lo : 0.0;
    const double r = std::sqrt(lo);
    return {r * r <= lo ? r : detail::next_down(r), std::sqrt(x.hi)};
}

// --- elementary functions -----------------------------------------------------
// Each takes glibc's round-to-nearest values at the endpoints, where the
// function is monotone, and widens them by kLibmSteps. Results known exactly
// (exp 0 = 1, log 1 = 0, sin 0 = 0, ...) are not widened.

inline Interval exp(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    const auto [a, b] = detail::nearest(detail::Libm::exp, x.lo, x.hi);
    return {x.lo == 0.0 ? 1.0 : detail::max2(detail::widen_down(a), 0.0),
            x.hi == 0.0 ? 1.0 : detail::widen_up(b)};
}

inline Interval log(Interval x) {
    detail::check_rounding();
    if (is_nan(x) || x.hi <= 0.0) return detail::nan_interval();
    const double lo = x.lo > 0.0 ? x.lo : 0.0;
    const auto [a, b] = detail::nearest(detail::Libm::log, lo, x.hi);
    return {lo == 1.0 ? 0.0 : detail::widen_down(a), x.hi == 1.0 ? 0.0 : detail::widen_up(b)};
}

// sin and cos: an interval narrower than 3 (< pi) spans at most two quadrant
// boundaries, so (q_hi - q_lo) mod 4 counts the boundaries it crosses and
// which ones; between boundaries both functions are monotone. Boundary k lies
// between quadrants k-1 and k: 1 is a maximum of sin, 3 a minimum of sin, 0 a
// maximum of cos, 2 a minimum of cos. Wider intervals give [-1, 1].
inline Interval sin(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    if (!(x.hi - x.lo < 3.0)) return {-1.0, 1.0};
    const detail::Quad values = detail::nearest_sincos(x.lo, x.hi);
    const double* q = values.v;
    const int qa = detail::quadrant(q[0], q[1]), qb = detail::quadrant(q[2], q[3]);
    const double ea = detail::reduction_error(x.lo), eb = detail::reduction_error(x.hi);
    double lo = detail::min2(x.lo == 0.0 ? 0.0 : detail::below(q[0], ea),
                             x.hi == 0.0 ? 0.0 : detail::below(q[2], eb));
    double hi = detail::max2(x.lo == 0.0 ? 0.0 : detail::above(q[0], ea),
                             x.hi == 0.0 ? 0.0 : detail::above(q[2], eb));
    for (int i = 1; i <= (qb - qa + 4) % 4; ++i) {
        const int boundary = (qa + i) % 4;
        if (boundary == 1) hi = 1.0;
        if (boundary == 3) lo = -1.0;
    }
    return {detail::max2(lo, -1.0), detail::min2(hi, 1.0)};
}

inline Interval cos(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    if (!(x.hi - x.lo < 3.0)) return {-1.0, 1.0};
    const detail::Quad values = detail::nearest_sincos(x.lo, x.hi);
    const double* q = values.v;
    const int qa = detail::quadrant(q[0], q[1]), qb = detail::quadrant(q[2], q[3]);
    const double ea = detail::reduction_error(x.lo), eb = detail::reduction_error(x.hi);
    double lo = detail::min2(x.lo == 0.0 ? 1.0 : detail::below(q[1], ea),
                             x.hi == 0.0 ? 1.0 : detail::below(q[3], eb));
    double hi = detail::max2(detail::above(q[1], ea), detail::above(q[3], eb));
    for (int i = 1; i <= (qb - qa + 4) % 4; ++i) {
        const int boundary = (qa + i) % 4;
        if (boundary == 0) hi = 1.0;
        if (boundary == 2) lo = -1.0;
    }
    return {detail::max2(lo, -1.0), detail::min2(hi, 1.0)};
}

// tan is increasing between poles. An interval narrower than 3 (< pi) holds at
// most one pole, and holds one iff cos changes sign between its endpoints
// (signs exact, as for sin and cos); then, or when wider, the result is the
// entire line.
inline Interval tan(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    if (!(x.hi - x.lo < 3.0)) return detail::entire();
    const detail::Quad values = detail::nearest(detail::Libm::tan, detail::Libm::cos, x.lo, x.hi);
    const double* q = values.v;
    if ((q[1] > 0.0) != (q[3] > 0.0)) return detail::entire();
    const double ea = detail::tan_reduction_error(x.lo, q[0]);
    const double eb = detail::tan_reduction_error(x.hi, q[2]);
    return {x.lo == 0.0 ? 0.0 : detail::below(q[0], ea),
            x.hi == 0.0 ? 0.0 : detail::above(q[2], eb)};
}

inline Interval asin(Interval x) {
    detail::check_rounding();
    if (is_nan(x) || x.hi < -1.0 || x.lo > 1.0) return detail::nan_interval();
    const double lo = detail::max2(x.lo, -1.0), hi = detail::min2(x.hi, 1.0);
    const auto [a, b] = detail::nearest(detail::Libm::asin, lo, hi);
    return {lo == 0.0 ? 0.0 : detail::max2(detail::widen_down(a), -detail::kHalfPiHi),
            hi == 0.0 ? 0.0 : detail::min2(detail::widen_up(b), detail::kHalfPiHi)};
}

// Decreasing: the lower bound comes from hi.
inline Interval acos(Interval x) {
    detail::check_rounding();
    if (is_nan(x) || x.hi < -1.0 || x.lo > 1.0) return detail::nan_interval();
    const double lo = detail::max2(x.lo, -1.0), hi = detail::min2(x.hi, 1.0);
    const auto [a, b] = detail::nearest(detail::Libm::acos, lo, hi);
    return {hi == 1.0 ? 0.0 : detail::max2(detail::widen_down(b), 0.0),
            detail::min2(detail::widen_up(a), detail::kPiHi)};
}

inline Interval atan(Interval x) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    const auto [a, b] = detail::nearest(detail::Libm::atan, x.lo, x.hi);
    return {x.lo == 0.0 ? 0.0 : detail::max2(detail::widen_down(a), -detail::kHalfPiHi),
            x.hi == 0.0 ? 0.0 : detail::min2(detail::widen_up(b), detail::kHalfPiHi)};
}

// The angle of (x, y) in [-pi, pi]. A box that holds the origin or meets the
// branch cut (x.lo < 0 and 0 in y: atan2 jumps from pi to -pi there, and a
// signed zero picks the side) gives [-pi, pi]. Elsewhere the angle is
// continuous, and over a box that misses the origin it is extreme at corners.
inline Interval atan2(Interval y, Interval x) {
    detail::check_rounding();
    if (is_nan(y) || is_nan(x)) return detail::nan_interval();
    if (contains(y, 0.0) && x.lo <= 0.0) return {-detail::kPiHi, detail::kPiHi};
    const detail::Quad corners = detail::nearest(detail::Libm2::atan2, y.lo, y.hi, x.lo, x.hi);
    const double* q = corners.v;
    const double ys[4] = {y.lo, y.lo, y.hi, y.hi};
    double lo = detail::kInf, hi = -detail::kInf;
    for (int i = 0; i < 4; ++i) {
        const bool exact = ys[i] == 0.0; // atan2(+-0, x > 0) = +-0
        lo = detail::min2(lo, exact ? q[i] : detail::widen_down(q[i]));
        hi = detail::max2(hi, exact ? q[i] : detail::widen_up(q[i]));
    }
    return {detail::max2(lo, -detail::kPiHi), detail::min2(hi, detail::kPiHi)};
}

// x^k for an integer k. |x|^k is monotone in |x| (increasing for k > 0,
// decreasing for k < 0), so the bounds come from |x| at the ends: [mig, mag]
// for even k, each endpoint with its sign for odd k. k in [-2, 3] multiplies
// (and divides) with directed rounding: at most 2 roundings, within 4 steps.
// Other k take glibc's pow at the endpoints (1 ulp, widened by kLibmSteps):
// a chain of multiplications loses about |k| - 1 ulps. k < 0 with x containing
// 0 gives the entire line. powi(x, 0) = [1, 1], as C's pow(x, 0).
inline Interval powi(Interval x, int k) {
    detail::check_rounding();
    if (is_nan(x)) return detail::nan_interval();
    if (k == 0) return {1.0, 1.0};
    if (k < 0 && contains(x, 0.0)) return detail::entire();
    const bool odd = k % 2 != 0;
    // a, b >= 0 are the |x| at which the lower and upper bounds of |x|^k lie,
    // sa and sb the signs they carry.
    double a, b, sa = 1.0, sb = 1.0;
    if (!odd) {
        a = k > 0 ? mig(x) : mag(x);
        b = k > 0 ? mag(x) : mig(x);
    } else if (k > 0) {
        a = detail::abs1(x.lo), b = detail::abs1(x.hi);
        sa = x.lo < 0.0 ? -1.0 : 1.0, sb = x.hi < 0.0 ? -1.0 : 1.0;
    } else if (x.lo > 0.0) {
        a = x.hi, b = x.lo;
    } else {
        a = -x.lo, b = -x.hi, sa = sb = -1.0;
    }
    // Bounds on a^k and b^k (down for the lower bound of |x|^k, up for the
    // upper) and then x^k's bounds: sign -1 swaps the roles.
    double a_down, a_up, b_down, b_up;
    if (k > 0 && k <= 3) {
        const auto n = static_cast<unsigned>(k);
        a_down = detail::pow_down(a, n), a_up = detail::pow_up(a, n);
        b_down = detail::pow_down(b, n), b_up = detail::pow_up(b, n);
    } else if (k < 0 && k >= -2) {
        // (1/a)^n with a > 0: reciprocal first, so that overflow and underflow
        // of a^n cannot saturate a bound (1 / RD(a^2) = 1 / DBL_MAX for huge a).
        const auto n = static_cast<unsigned>(-k);
        a_down = detail::pow_down(detail::div_down(1.0, a), n), a_up = detail::pow_up(1.0 / a, n);
        b_down = detail::pow_down(detail::div_down(1.0, b), n), b_up = detail::pow_up(1.0 / b, n);
    } else {
        const auto [pa, pb] = detail::nearest(detail::Libm2::pow, a, b, static_cast<double>(k));
        auto exact = [](double v) { return v == 0.0 || v == 1.0; };
        a_down = exact(a) ? pa : detail::max2(detail::widen_down(pa), 0.0);
        a_up = exact(a) ? pa : detail::widen_up(pa);
        b_down = exact(b) ? pb : detail::max2(detail::widen_down(pb), 0.0);
        b_up = exact(b) ? pb : detail::widen_up(pb);
    }
    if (!odd || k < 0) {
        // Even k: x^k = |x|^k; odd k < 0: x lies on one side of 0, x^k = sa |x|^k.
        if (sa > 0.0) return {a_down, b_up};
        return {-b_up, -a_down};
    }
    return {sa > 0.0 ? a_down : -a_up, sb > 0.0 ? b_up : -b_down};
}

// x^y = exp(y log x) over x > 0: a base entirely <= 0 is NaN, one partly <= 0
// is clipped to [0, x.hi]. For fixed y it is monotone in x and for fixed x in
// y, so the extremes lie at the corners, taken from glibc's pow (1 ulp, one
// rounding instead of the error of log amplified by |y log x|). At x = 0 C's
// pow gives the limits from x > 0: 0 for y > 0, inf for y < 0, 1 for y = 0.
inline Interval pow(Interval x, Interval y) {
    detail::check_rounding();
    if (is_nan(x) || is_nan(y) || x.hi <= 0.0) return detail::nan_interval();
    const double xlo = x.lo > 0.0 ? x.lo : 0.0;
    const detail::Quad corners = detail::nearest(detail::Libm2::pow, xlo, x.hi, y.lo, y.hi);
    const double* q = corners.v;
    const double xs[4] = {xlo, xlo, x.hi, x.hi}, ys[4] = {y.lo, y.hi, y.lo, y.hi};
    double lo = detail::kInf, hi = -detail::kInf;
    for (int i = 0; i < 4; ++i) {
        // 0^y (0, 1 or inf), 1^y and x^0 are exact.
        const bool exact = xs[i] == 0.0 || xs[i] == 1.0 || ys[i] == 0.0;
        lo = detail::min2(lo, exact ? q[i] : detail::widen_down(q[i]));
        hi = detail::max2(hi, exact ? q[i] : detail::widen_up(q[i]));
    }
    return {detail::max2(lo, 0.0), hi};
}

// --- start-up self-test -------------------------------------------------------

// True when directed rounding really is in effect in this build: [1,1]/[3,3]
// must be the two doubles around 1/3 (lo is the round-to-nearest 1/3, hi the
// next double), 1 + 2^-60 must straddle, subnormals must not be flushed
// (FTZ/DAZ, as set by objects built with -ffast-math), and a libm window must
// hand the mode back. Fails when the compiler folded -((-a) op b) into a op b
// (no -frounding-math) or the rounding mode did not take. Generated code calls
// it once at start-up; it makes its own guard.
inline bool interval_self_test() {
    const RoundingGuard guard;
    const Interval third = Interval(1.0) / Interval(3.0);
    const double third_nearest = 0x1.5555555555555p-2; // below 1/3
    const bool division = third.lo == third_nearest && third.hi == detail::next_up(third_nearest);
    const Interval sum = Interval(1.0) + Interval(0x1p-60);
    const bool addition = sum.lo == 1.0 && sum.hi == detail::next_up(1.0);
    const Interval tiny = Interval(std::numeric_limits<double>::denorm_min()) * Interval(0.5);
    const bool gradual = tiny.lo == 0.0 && tiny.hi == std::numeric_limits<double>::denorm_min();
    const Interval e = exp(Interval(1.0));
    const double e_nearest = 0x1.5bf0a8b145769p+1; // below e
    const bool elementary = e.lo <= e_nearest && e_nearest < e.hi;
    return division && addition && gradual && elementary && std::fegetround() == FE_UPWARD;
}

} // namespace shapes
