// Centred forms with the degree in the type, for the generated interval
// kernels: Poly<D> is Taylor<N>'s p(m + r) = a_0 + a_1 r + ... + a_D r^D
// (shapes/taylor.hpp, which says why and how these enclose), with D a bound
// on the degree known when the code is generated, so that every loop of
// every operation has constant bounds and unrolls, and no operation tests a
// degree at run time. The code generator knows each value's degree bound
// (compiler/back/c_like.cpp, poly_of); the operations derive the result's
// from the operands' (a product's is the sum), and the kernels declare
// their temporaries `auto`.
//
// Each operation performs the same Interval operations in the same order
// as Taylor<N>'s on a form of degree bound D, so the two give the same bits
// (tests/interval/taylor_test.cpp checks this against Taylor, and Taylor
// against MPFI). Over a point (r = [0, 0], which the bake's evaluations at
// box midpoints are), the products and range() compute only a_0, the whole
// range there, by the same operations: the same value (a zero bound's sign
// aside), and measured on wheel2's bake 9% of its time. The including translation unit needs the
// interval flags and a live RoundingGuard, as for interval.hpp.
#pragma once

#include "shapes/interval.hpp"

namespace shapes {

template <int D> struct Poly {
    static_assert(D >= 0 && D <= 16, "a centred form's degree bound is 0..16");
    Interval a[D + 1]; // a[k]: the coefficient of r^k
    Interval r;        // U - m: the range of r

    // The parameter itself over U: m + r.
    static Poly seed(Interval u) {
        static_assert(D == 1, "the parameter is of degree 1");
        Poly t;
        const double m = mid(u);
        t.a[0] = Interval(m);
        t.a[1] = Interval(1.0);
        t.r = u - Interval(m);
        return t;
    }
};

namespace poly_detail {

constexpr int max(int a, int b) {
    return a > b ? a : b;
}
constexpr int min(int a, int b) {
    return a < b ? a : b;
}

// A form over a point (r = [0, 0], the bake's F at a box's midpoint): its
// range is a_0, so the operations below compute only a_0 there (the others
// stay [0, 0]). a_0 comes out of the same operations either way, so the
// range has the same value as the full computation's (a zero bound's sign
// aside).
template <int D> inline bool at_point(const Poly<D>& x) {
    return x.r.lo == 0.0 && x.r.hi == 0.0;
}

} // namespace poly_detail

// p(U): the sum of a_k R^k, each power enclosed by powi.
template <int D> Interval range(const Poly<D>& t) {
    if (poly_detail::at_point(t)) return t.a[0];
    if constexpr (D == 0) {
        return t.a[0] + Interval(0.0) * t.r;
    } else {
        Interval s = t.a[0] + t.a[1] * t.r;
#pragma GCC unroll 17
        for (int k = 2; k <= D; ++k) s += t.a[k] * powi(t.r, k);
        return s;
    }
}

template <int D> Poly<D> operator-(const Poly<D>& x) {
    Poly<D> t;
#pragma GCC unroll 17
    for (int k = 0; k <= D; ++k) t.a[k] = -x.a[k];
    t.r = x.r;
    return t;
}
template <int D, int E> Poly<poly_detail::max(D, E)> operator+(const Poly<D>& x, const Poly<E>& y) {
    constexpr int M = poly_detail::max(D, E);
    Poly<M> t;
#pragma GCC unroll 17
    for (int k = 0; k <= M; ++k)
        t.a[k] = (k <= D ? x.a[k] : Interval(0.0)) + (k <= E ? y.a[k] : Interval(0.0));
    t.r = x.r;
    return t;
}
template <int D, int E> Poly<poly_detail::max(D, E)> operator-(const Poly<D>& x, const Poly<E>& y) {
    constexpr int M = poly_detail::max(D, E);
    Poly<M> t;
#pragma GCC unroll 17
    for (int k = 0; k <= M; ++k)
        t.a[k] = (k <= D ? x.a[k] : Interval(0.0)) - (k <= E ? y.a[k] : Interval(0.0));
    t.r = x.r;
    return t;
}
template <int D> Poly<D> operator+(const Poly<D>& x, Interval c) {
    Poly<D> t = x;
    t.a[0] = x.a[0] + c;
    return t;
}
template <int D> Poly<D> operator+(Interval c, const Poly<D>& x) {
    return x + c;
}
template <int D> Poly<D> operator-(const Poly<D>& x, Interval c) {
    Poly<D> t = x;
    t.a[0] = x.a[0] - c;
    return t;
}
template <int D> Poly<D> operator-(Interval c, const Poly<D>& x) {
    Poly<D> t = -x;
    t.a[0] = c - x.a[0];
    return t;
}
// The exact product: no coefficient is cut off.
template <int D, int E> Poly<D + E> operator*(const Poly<D>& x, const Poly<E>& y) {
    Poly<D + E> t;
    t.r = x.r;
    if (poly_detail::at_point(x)) {
        t.a[0] = x.a[0] * y.a[0];
        return t;
    }
#pragma GCC unroll 17
    for (int k = 0; k <= D + E; ++k) {
        // a_k = sum of x_i y_(k-i) over i <= D, k - i <= E.
        const int lo = poly_detail::max(k - E, 0), hi = poly_detail::min(k, D);
        Interval s = x.a[lo] * y.a[k - lo];
#pragma GCC unroll 17
        for (int i = lo + 1; i <= hi; ++i) s += x.a[i] * y.a[k - i];
        t.a[k] = s;
    }
    t.r = x.r;
    return t;
}
template <int D> Poly<D> operator*(Interval c, const Poly<D>& x) {
    Poly<D> t;
    if (poly_detail::at_point(x)) {
        t.a[0] = c * x.a[0];
    } else if (c.lo == c.hi && std::isfinite(c.lo)) {
        // A point factor (the generated code's constants): the bounds of c
        // a_k are c times a_k's ends, so two products give the four that
        // Interval's product takes the extremes of, with the same bits.
#pragma GCC unroll 17
        for (int k = 0; k <= D; ++k) t.a[k] = detail::point_times(c.lo, x.a[k]);
    } else {
#pragma GCC unroll 17
        for (int k = 0; k <= D; ++k) t.a[k] = c * x.a[k];
    }
    t.r = x.r;
    return t;
}
template <int D> Poly<D> operator*(const Poly<D>& x, Interval c) {
    return c * x;
}
// Division by a constant (x / 2): each coefficient.
template <int D> Poly<D> operator/(const Poly<D>& x, Interval c) {
    Poly<D> t;
#pragma GCC unroll 17
    for (int k = 0; k <= D; ++k) t.a[k] = x.a[k] / c;
    t.r = x.r;
    return t;
}
// x^2: each cross product once (doubled) and the squares by sqr.
template <int D> Poly<2 * D> sqr(const Poly<D>& x) {
    Poly<2 * D> t;
    t.r = x.r;
    if (poly_detail::at_point(x)) {
        t.a[0] = sqr(x.a[0]);
        return t;
    }
#pragma GCC unroll 17
    for (int k = 0; k <= 2 * D; ++k) {
        const int lo = poly_detail::max(k - D, 0);
        Interval s = k % 2 == 0 ? sqr(x.a[k / 2]) : Interval(0.0);
#pragma GCC unroll 17
        for (int i = lo; 2 * i < k; ++i) s += detail::point_times(2.0, x.a[i] * x.a[k - i]);
        t.a[k] = s;
    }
    t.r = x.r;
    return t;
}
// x^K for K >= 0: squares and products, as Taylor's powi.
template <int K, int D> Poly<K * D> powi(const Poly<D>& x) {
    static_assert(K >= 0, "a negative power is not a polynomial");
    if constexpr (K == 0) {
        Poly<0> t;
        t.a[0] = Interval(1.0);
        t.r = x.r;
        return t;
    } else if constexpr (K == 1) {
        return x;
    } else if constexpr (K % 2 == 0) {
        return sqr(powi<K / 2>(x));
    } else {
        return sqr(powi<K / 2>(x)) * x;
    }
}

} // namespace shapes
