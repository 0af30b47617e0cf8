// Centred forms of univariate polynomials, for the generated interval kernels.
//
// The natural interval extension of a polynomial in one parameter loses much
// of its tightness to the dependency problem. A cubic profile segment in
// Bernstein form, b0 (1-u)^3 + 3 b1 u (1-u)^2 + ..., has every factor enclose
// its own range over u in [a, b], and the sum carries each control value's
// magnitude: over a box of width w the enclosure is about sum |b_i| |B_i'| w
// wide, where the function moves by |p'| w. On the wheel samples the slope of
// a web segment came out as [0, 0.16] around a true 0.072 over w = 0.023, so
// boxes had to be split far below the size at which the surfaces are
// regular.
//
// Taylor<N> holds p(m + r) = a_0 + a_1 r + ... + a_N r^N about the midpoint m
// of the parameter's interval U, with interval coefficients (enclosures of
// the exact ones) and R = U - m. For a polynomial of degree at most N the
// expansion is exact (no remainder term), so
//     p(U) is inside a_0 + a_1 R + a_2 R^2 + ... + a_N R^N,
// every term enclosed soundly by Interval's operations. Its width is
// 2 |a_1| rad(U) + O(rad(U)^2): second order, where the natural extension is
// first order with a much larger constant. Nothing is ever truncated: a
// product or power whose degree bound exceeds N, or a negative power, gives
// the form of the entire line (sound, and never made by the code generator,
// which picks N as the largest degree of any value it writes in this type).
//
// The code generator (compiler/back/c_like.cpp, Dialect::taylor) writes every
// polynomial subexpression of one parameter in which the parameter occurs
// more than once as such a form and converts it with range() where a
// non-polynomial operation or a kernel output uses it: as shapes::Poly<D>
// (shapes/poly.hpp), the same forms with each value's degree bound in its
// type, which give these bits. Taylor<N> keeps the degree at run time, for
// expressions whose shape is only known then (the tests' random trees).
// Everything here rounds through Interval, so the including translation unit
// needs the interval flags and a RoundingGuard, as for interval.hpp.
#pragma once

#include <cassert>
#include <limits>

#include "shapes/interval.hpp"

namespace shapes {

// The coefficients above d are [0, 0] (Interval's default), and the
// operations loop only up to d: the factors of a Bernstein product, (1 - u)
// and u, are of degree 1, and their products then cost a fraction of the
// full (N + 1)(N + 2) / 2 coefficient products.
template <int N> struct Taylor {
    static_assert(N >= 1, "a Taylor form of degree 0 is a constant");
    Interval a[N + 1]; // a[k]: the coefficient of r^k
    Interval r;        // U - m: the range of r
    int d = 0;         // a bound on the degree: a[k] = 0 for k > d

    // The parameter itself over U: m + r.
    static Taylor seed(Interval u) {
        Taylor t;
        const double m = mid(u);
        t.a[0] = Interval(m);
        t.a[1] = Interval(1.0);
        t.r = u - Interval(m);
        t.d = 1;
        return t;
    }
    static Taylor constant(Interval c, Interval r) {
        Taylor t;
        t.a[0] = c;
        t.r = r;
        return t;
    }
    // Every value: what an operation returns where it cannot be exact.
    static Taylor entire(Interval r) {
        return constant(Interval(-std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::infinity()),
                        r);
    }
};

// p(U): the sum of a_k R^k, each power enclosed by powi (tight for a
// symmetric R: R^2 is [0, rad^2]).
template <int N> Interval range(const Taylor<N>& t) {
    Interval s = t.a[0] + t.a[1] * t.r;
    for (int k = 2; k <= t.d; ++k) s += t.a[k] * powi(t.r, k);
    return s;
}

template <int N> Taylor<N> operator-(const Taylor<N>& x) {
    Taylor<N> t;
    for (int k = 0; k <= x.d; ++k) t.a[k] = -x.a[k];
    t.r = x.r;
    t.d = x.d;
    return t;
}
template <int N> Taylor<N> operator+(const Taylor<N>& x, const Taylor<N>& y) {
    Taylor<N> t;
    t.d = x.d > y.d ? x.d : y.d;
    for (int k = 0; k <= t.d; ++k) t.a[k] = x.a[k] + y.a[k];
    t.r = x.r;
    return t;
}
template <int N> Taylor<N> operator-(const Taylor<N>& x, const Taylor<N>& y) {
    Taylor<N> t;
    t.d = x.d > y.d ? x.d : y.d;
    for (int k = 0; k <= t.d; ++k) t.a[k] = x.a[k] - y.a[k];
    t.r = x.r;
    return t;
}
template <int N> Taylor<N> operator+(const Taylor<N>& x, Interval c) {
    Taylor<N> t = x;
    t.a[0] = x.a[0] + c;
    return t;
}
template <int N> Taylor<N> operator+(Interval c, const Taylor<N>& x) {
    return x + c;
}
template <int N> Taylor<N> operator-(const Taylor<N>& x, Interval c) {
    Taylor<N> t = x;
    t.a[0] = x.a[0] - c;
    return t;
}
template <int N> Taylor<N> operator-(Interval c, const Taylor<N>& x) {
    Taylor<N> t = -x;
    t.a[0] = c - x.a[0];
    return t;
}
// The product truncated at degree N (see the header comment for why that is
// exact here).
template <int N> Taylor<N> operator*(const Taylor<N>& x, const Taylor<N>& y) {
    assert(x.d + y.d <= N && "a Taylor product beyond the form's degree");
    if (x.d + y.d > N) return Taylor<N>::entire(x.r);
    Taylor<N> t;
    t.d = x.d + y.d;
    for (int k = 0; k <= t.d; ++k) {
        // a_k = sum of x_i y_(k-i) over i <= x.d, k - i <= y.d.
        const int lo = k - y.d > 0 ? k - y.d : 0, hi = k < x.d ? k : x.d;
        Interval s = x.a[lo] * y.a[k - lo];
        for (int i = lo + 1; i <= hi; ++i) s += x.a[i] * y.a[k - i];
        t.a[k] = s;
    }
    t.r = x.r;
    return t;
}
template <int N> Taylor<N> operator*(Interval c, const Taylor<N>& x) {
    Taylor<N> t;
    for (int k = 0; k <= x.d; ++k) t.a[k] = c * x.a[k];
    t.r = x.r;
    t.d = x.d;
    return t;
}
template <int N> Taylor<N> operator*(const Taylor<N>& x, Interval c) {
    return c * x;
}
// Division by a constant (x / 2): each coefficient.
template <int N> Taylor<N> operator/(const Taylor<N>& x, Interval c) {
    Taylor<N> t;
    for (int k = 0; k <= x.d; ++k) t.a[k] = x.a[k] / c;
    t.r = x.r;
    t.d = x.d;
    return t;
}
// x^2: each cross product once (doubled) and the squares by sqr, which
// is tighter than a product of an interval with itself and never negative.
template <int N> Taylor<N> sqr(const Taylor<N>& x) {
    assert(2 * x.d <= N && "a Taylor square beyond the form's degree");
    if (2 * x.d > N) return Taylor<N>::entire(x.r);
    Taylor<N> t;
    t.d = 2 * x.d;
    for (int k = 0; k <= t.d; ++k) {
        const int lo = k - x.d > 0 ? k - x.d : 0;
        Interval s = k % 2 == 0 ? sqr(x.a[k / 2]) : Interval(0.0);
        for (int i = lo; 2 * i < k; ++i) s += Interval(2.0) * (x.a[i] * x.a[k - i]);
        t.a[k] = s;
    }
    t.r = x.r;
    return t;
}
// x^k for k >= 0: squares and products. (A negative k is not a polynomial.)
template <int N> Taylor<N> powi(const Taylor<N>& x, int k) {
    assert(k >= 0 && "a negative power of a Taylor form");
    if (k < 0) return Taylor<N>::entire(x.r);
    if (k == 0) return Taylor<N>::constant(Interval(1.0), x.r);
    if (k == 1) return x;
    const Taylor<N> h = powi(x, k / 2);
    return k % 2 == 0 ? sqr(h) : sqr(h) * x;
}

} // namespace shapes
