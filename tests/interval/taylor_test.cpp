// shapes/taylor.hpp (the centred forms the interval code generator writes
// for polynomials of one parameter) against MPFI:
//  - soundness: for random polynomial expression trees of degree up to 6,
//    written with the same operations the generated kernels use, range()
//    over a random interval U must contain MPFI's enclosure of the
//    polynomial at every sampled point of U (its ends, its midpoint and
//    random points);
//  - Poly<D> (shapes/poly.hpp, the degree in the type, what the generated
//    kernels use) gives Taylor<N>'s bits on the shapes the code generator
//    writes, so it inherits the soundness shown here for Taylor;
//  - tightness: on cubic Bernstein segments (the profile segments of the
//    samples) over narrow intervals, range() is second-order tight: its width
//    exceeds |p(b) - p(a)| by at most C w^2, where the natural interval
//    extension exceeds it by a multiple of w.
#include "mpfi_reference.hpp"

#include <shapes/poly.hpp>
#include <shapes/taylor.hpp>

namespace shapes::test {
namespace {

// guarded() for a function that returns several intervals.
template <class F> auto guarded_all(F f) {
    const RoundingGuard guard;
    return f();
}

constexpr int kDegree = 6;
using T6 = Taylor<kDegree>;

// A polynomial expression tree in one variable x.
struct Node {
    enum Op { Const, X, Add, Sub, Mul, Div, Neg, Pow } op;
    double c = 0.0;
    int a = -1, b = -1, k = 0;
    int deg = 0;
};

class Tree {
  public:
    explicit Tree(Sampler& s) : s_(s) { root_ = grow(kDegree, 0); }

    // Natural interval extension.
    Interval natural(Interval u) const { return eval_iv(root_, u); }
    // The centred form.
    Interval centred(Interval u) const {
        const T6 x = T6::seed(u);
        return range(eval_t(root_, x));
    }
    // MPFI's enclosure at a point, at `bits` of precision (Ref's 128 bits
    // by default; far more where x is huge, so that (c + x) - x comes out
    // as c and the reference is tight).
    Interval at(double x, mpfr_prec_t bits = kRefPrec) const {
        mpfi_t r;
        mpfi_init2(r, bits);
        eval_ref(root_, x, r, bits);
        mpfr_t e;
        mpfr_init2(e, bits);
        Interval out;
        if (mpfi_nan_p(r)) {
            out = {detail::kNaN, detail::kNaN};
        } else {
            mpfi_get_left(e, r);
            out.lo = mpfr_get_d(e, MPFR_RNDD);
            mpfi_get_right(e, r);
            out.hi = mpfr_get_d(e, MPFR_RNDU);
        }
        mpfr_clear(e);
        mpfi_clear(r);
        return out;
    }
    std::string text() const { return print(root_); }

  private:
    int add(Node n) {
        nodes_.push_back(n);
        return int(nodes_.size()) - 1;
    }
    // A random subtree of degree at most `budget`.
    int grow(int budget, int depth) {
        const double pick = s_.uniform(0.0, 1.0);
        if (depth >= 5 || budget == 0 || pick < 0.15) {
            if (budget > 0 && s_.chance(0.5)) return add({Node::X, 0, -1, -1, 0, 1});
            return add({Node::Const, s_.uniform(-4.0, 4.0), -1, -1, 0, 0});
        }
        if (pick < 0.45) {
            const int a = grow(budget, depth + 1), b = grow(budget, depth + 1);
            return add({s_.chance(0.5) ? Node::Add : Node::Sub, 0, a, b, 0,
                        std::max(nodes_[a].deg, nodes_[b].deg)});
        }
        if (pick < 0.75) {
            const int a = grow(budget / 2, depth + 1);
            const int b = grow(budget - nodes_[a].deg, depth + 1);
            return add({Node::Mul, 0, a, b, 0, nodes_[a].deg + nodes_[b].deg});
        }
        if (pick < 0.8) {
            const int a = grow(budget, depth + 1);
            return add({Node::Neg, 0, a, -1, 0, nodes_[a].deg});
        }
        if (pick < 0.87) {
            // Division by a constant, as the generated code divides (by pi/2).
            const int a = grow(budget, depth + 1);
            const int b = add({Node::Const, s_.uniform(0.25, 3.0) * (s_.chance(0.5) ? 1 : -1)});
            return add({Node::Div, 0, a, b, 0, nodes_[a].deg});
        }
        // Up to x^8: the graph merges nested powers (powi(powi(a, 2), 3) is
        // powi(a, 6)), so the generated code has them.
        const int k = s_.integer(0, 8);
        const int a = grow(k == 0 ? budget : budget / k, depth + 1);
        return add({Node::Pow, 0, a, -1, k, nodes_[a].deg * k});
    }
    Interval eval_iv(int i, Interval u) const {
        const Node& n = nodes_[i];
        switch (n.op) {
        case Node::Const:
            return Interval(n.c);
        case Node::X:
            return u;
        case Node::Add:
            return eval_iv(n.a, u) + eval_iv(n.b, u);
        case Node::Sub:
            return eval_iv(n.a, u) - eval_iv(n.b, u);
        case Node::Mul:
            return eval_iv(n.a, u) * eval_iv(n.b, u);
        case Node::Div:
            return eval_iv(n.a, u) / eval_iv(n.b, u);
        case Node::Neg:
            return -eval_iv(n.a, u);
        case Node::Pow:
            return powi(eval_iv(n.a, u), n.k);
        }
        return {};
    }
    // Constants stay Intervals and meet Taylor values through the mixed
    // operators, as in the generated code.
    T6 eval_t(int i, const T6& x) const {
        const Node& n = nodes_[i];
        auto is_const = [&](int j) { return nodes_[j].op == Node::Const; };
        switch (n.op) {
        case Node::Const:
            return T6::constant(Interval(n.c), x.r);
        case Node::X:
            return x;
        case Node::Add:
            if (is_const(n.a)) return Interval(nodes_[n.a].c) + eval_t(n.b, x);
            if (is_const(n.b)) return eval_t(n.a, x) + Interval(nodes_[n.b].c);
            return eval_t(n.a, x) + eval_t(n.b, x);
        case Node::Sub:
            if (is_const(n.a)) return Interval(nodes_[n.a].c) - eval_t(n.b, x);
            if (is_const(n.b)) return eval_t(n.a, x) - Interval(nodes_[n.b].c);
            return eval_t(n.a, x) - eval_t(n.b, x);
        case Node::Mul:
            if (is_const(n.a)) return Interval(nodes_[n.a].c) * eval_t(n.b, x);
            if (is_const(n.b)) return eval_t(n.a, x) * Interval(nodes_[n.b].c);
            return eval_t(n.a, x) * eval_t(n.b, x);
        case Node::Div:
            return eval_t(n.a, x) / Interval(nodes_[n.b].c);
        case Node::Neg:
            return -eval_t(n.a, x);
        case Node::Pow:
            return powi(eval_t(n.a, x), n.k);
        }
        return x;
    }
    void eval_ref(int i, double x, mpfi_ptr out, mpfr_prec_t bits) const {
        const Node& n = nodes_[i];
        mpfi_t a, b;
        mpfi_init2(a, bits);
        mpfi_init2(b, bits);
        switch (n.op) {
        case Node::Const:
            mpfi_set_d(out, n.c);
            break;
        case Node::X:
            mpfi_set_d(out, x);
            break;
        case Node::Add:
        case Node::Sub:
        case Node::Mul:
        case Node::Div:
            eval_ref(n.a, x, a, bits);
            eval_ref(n.b, x, b, bits);
            if (n.op == Node::Add) mpfi_add(out, a, b);
            if (n.op == Node::Sub) mpfi_sub(out, a, b);
            if (n.op == Node::Mul) mpfi_mul(out, a, b);
            if (n.op == Node::Div) mpfi_div(out, a, b);
            break;
        case Node::Neg:
            eval_ref(n.a, x, a, bits);
            mpfi_neg(out, a);
            break;
        case Node::Pow:
            eval_ref(n.a, x, a, bits);
            mpfi_set_d(out, 1.0);
            for (int j = 0; j < n.k; ++j) mpfi_mul(out, out, a);
            break;
        }
        mpfi_clear(a);
        mpfi_clear(b);
    }
    std::string print(int i) const {
        const Node& n = nodes_[i];
        switch (n.op) {
        case Node::Const:
            return show(n.c);
        case Node::X:
            return "x";
        case Node::Add:
            return "(" + print(n.a) + " + " + print(n.b) + ")";
        case Node::Sub:
            return "(" + print(n.a) + " - " + print(n.b) + ")";
        case Node::Mul:
            return "(" + print(n.a) + " * " + print(n.b) + ")";
        case Node::Div:
            return "(" + print(n.a) + " / " + print(n.b) + ")";
        case Node::Neg:
            return "-" + print(n.a);
        case Node::Pow:
            return "(" + print(n.a) + ")^" + std::to_string(n.k);
        }
        return "?";
    }

    Sampler& s_;
    std::vector<Node> nodes_;
    int root_ = -1;
};

TEST(TaylorForm, ContainsThePolynomialEverywhereSampled) {
    Tally t("taylor");
    Sampler s(41);
    for (int c = 0; c < 4000; ++c) {
        const Tree tree(s);
        const double m = s.uniform(-2.0, 2.0);
        const double w = std::ldexp(1.0, -s.integer(0, 40));
        const Interval u = s.chance(0.1) ? Interval(m) : Interval(m - w * s.uniform(0, 1), m + w);
        const Interval ours = guarded([&] { return tree.centred(u); });
        std::vector<double> xs{u.lo, u.hi, mid(u)};
        for (int j = 0; j < 24; ++j) xs.push_back(s.uniform(u.lo, u.hi));
        for (double x : xs)
            t.check(ours, tree.at(x), false, 0,
                    [&] { return tree.text() + " over " + show(u) + " at " + show(x); });
    }
    t.report();
    EXPECT_GT(t.cases(), 100000);
}

// Unbounded and huge intervals (a midpoint of +-DBL_MAX, an infinite
// radius): still a superset at every finite sampled point, or NaN.
TEST(TaylorForm, ContainsThePolynomialOverUnboundedIntervals) {
    Tally t("taylor-unbounded");
    Sampler s(53);
    const double inf = kInf;
    const Interval us[] = {{-inf, -3.0},    {2.0, inf},     {-inf, inf},
                           {-1e300, 1e300}, {1e200, 2e200}, {-0.5, 1e15}};
    for (int c = 0; c < 400; ++c) {
        const Tree tree(s);
        for (const Interval u : us) {
            const Interval ours = guarded([&] { return tree.centred(u); });
            std::vector<double> xs;
            for (double x : {u.lo, u.hi, -1e10, -3.0, 0.0, 2.0, 1e10, 1e250})
                if (std::isfinite(x) && x >= u.lo && x <= u.hi) xs.push_back(x);
            for (double x : xs) {
                // 16384 bits: the sums below are exact (powers up to x^8 of
                // |x| < 2^1024 and constants drawn from [-4, 4]).
                const Interval ref = tree.at(x, 16384);
                if (is_nan(ours) || is_nan(ref)) continue; // NaN: no claim either way
                t.check(ours, ref, false, 0,
                        [&] { return tree.text() + " over " + show(u) + " at " + show(x); });
            }
        }
    }
    t.report();
}

// Beyond the form's degree a product or a power is never cut off: an
// assertion fires (these tests keep assertions on), and without assertions
// the result is the entire line. The code generator never asks for one: it
// picks N as the largest degree of the values it writes in the form. A
// negative power is no polynomial.
TEST(TaylorForm, NoProductIsCutOffAtTheDegree) {
    using T2 = Taylor<2>;
    EXPECT_DEATH(guarded([] {
                     const T2 x = T2::seed(Interval(0.5, 0.75));
                     return range(sqr(x) * x);
                 }),
                 "beyond the form's degree");
    EXPECT_DEATH(guarded([] {
                     const T2 x = T2::seed(Interval(0.5, 0.75));
                     return range(powi(x, -1));
                 }),
                 "negative power");
}

// A point: the centred form is the polynomial's value, a few roundings wide.
TEST(TaylorForm, IsTightAtAPoint) {
    Sampler s(43);
    for (int c = 0; c < 2000; ++c) {
        const Tree tree(s);
        const double x = s.uniform(-2.0, 2.0);
        const Interval ours = guarded([&] { return tree.centred(Interval(x)); });
        const Interval ref = tree.at(x);
        ASSERT_LE(ours.lo, ref.lo) << tree.text() << " at " << show(x);
        ASSERT_GE(ours.hi, ref.hi) << tree.text() << " at " << show(x);
        const double scale = std::max({1.0, std::fabs(ref.lo), std::fabs(ref.hi)});
        EXPECT_LE(ours.hi - ours.lo, 1e-9 * scale) << tree.text() << " at " << show(x);
    }
}

// Cubic Bernstein segments written as the code generator writes them (the
// sum of c_i times the basis products, 1 - u shared), over intervals of width
// 1e-3 in [0, 1]: the centred form's excess over |p(b) - p(a)| (a lower bound
// on the width of the exact range) is below 100 w^2, where the natural
// extension's is of order w.
TEST(TaylorForm, IsSecondOrderTightOnBernsteinSegments) {
    const RoundingGuard guard; // width() rounds up
    Sampler s(47);
    const double w = 1e-3;
    double worst_ours = 0.0, worst_natural = 0.0;
    for (int c = 0; c < 5000; ++c) {
        double b[4];
        for (double& x : b) x = s.uniform(-1.0, 1.0);
        const double lo = s.uniform(0.0, 1.0 - w);
        const Interval u(lo, lo + w);
        auto bernstein = [&](auto x, auto one) {
            const auto t = one - x;
            return Interval(b[0]) * powi(t, 3) + Interval(3 * b[1]) * (x * powi(t, 2)) +
                   Interval(3 * b[2]) * (t * powi(x, 2)) + Interval(b[3]) * powi(x, 3);
        };
        const Interval ours = guarded([&] { return range(bernstein(Taylor<3>::seed(u), 1.0)); });
        const Interval natural = guarded([&] { return bernstein(u, Interval(1.0)); });
        const auto point = [&](double x) {
            return guarded([&] { return bernstein(Interval(x), Interval(1.0)); });
        };
        // Soundness is the first test's; here only the widths matter.
        const Interval pa = point(u.lo), pb = point(u.hi);
        const double moved = std::fabs(mid(pb) - mid(pa));
        worst_ours = std::max(worst_ours, (width(ours) - moved) / (w * w));
        worst_natural = std::max(worst_natural, (width(natural) - moved) / (w * w));
    }
    std::printf("[ tightness] bernstein3 excess over |p(b) - p(a)|: centred %.3g w^2, natural "
                "%.3g w^2 (w = %g)\n",
                worst_ours, worst_natural, w);
    EXPECT_LT(worst_ours, 100.0);
    EXPECT_GT(worst_natural, 1000.0); // the loss the centred form removes
}

// x^K written for each form as the generated code writes it.
template <int K, int N> Taylor<N> pw(const Taylor<N>& x) {
    return powi(x, K);
}
template <int K, int D> auto pw(const Poly<D>& x) {
    return powi<K>(x);
}

bool same_bits(Interval a, Interval b) {
    if (is_nan(a) || is_nan(b)) return is_nan(a) && is_nan(b);
    return std::bit_cast<std::uint64_t>(a.lo) == std::bit_cast<std::uint64_t>(b.lo) &&
           std::bit_cast<std::uint64_t>(a.hi) == std::bit_cast<std::uint64_t>(b.hi);
}

// Poly<D> against Taylor<N> on the shapes the generated kernels are made of:
// Bernstein segments of degrees 1-3 (1 - u shared, constants as points), a
// parameter mapped to [0, 1] first, products and sums of mixed degrees,
// powers up to 8, non-point factors (a range() result times a form),
// negation and division by a constant. Every range() has the same bits,
// over points, narrow, wide, huge and unbounded intervals.
TEST(PolyForm, GivesTaylorsBitsOnTheGeneratedShapes) {
    Sampler s(59);
    long cases = 0;
    const double inf = kInf;
    for (int c = 0; c < 20000; ++c) {
        double b[4];
        for (double& x : b) x = s.uniform(-4.0, 4.0);
        const double m = s.uniform(-3.0, 3.0);
        Interval u;
        switch (s.integer(0, 5)) {
        case 0:
            u = Interval(m);
            break;
        case 1:
            u = {m, m + std::ldexp(1.0, -s.integer(1, 50))};
            break;
        case 2:
            u = {m - s.uniform(0, 4), m + s.uniform(0, 4)};
            break;
        case 3:
            u = {-1e300, s.uniform(-1e300, 1e300)};
            break;
        case 4:
            u = {-inf, m};
            break;
        default:
            u = {m, inf};
            break;
        }
        const Interval wide(b[2] - 1.0, b[2] + 0.5);
        // Each shape once over a Taylor form of degree N, once over Poly.
        auto shapes_of = [&](auto x, auto one) {
            const auto t = one - x;
            const auto y = (x - Interval(b[0])) / Interval(1.5707963267948966);
            std::vector<Interval> out;
            out.push_back(range(Interval(b[0]) * pw<3>(t) + Interval(3 * b[1]) * (x * pw<2>(t)) +
                                Interval(3 * b[2]) * (t * pw<2>(x)) + Interval(b[3]) * pw<3>(x)));
            out.push_back(range(Interval(b[1]) * (one - y) + Interval(b[2]) * y));
            out.push_back(range(Interval(b[0]) * pw<2>(one - y) + Interval(b[1]) * (y * (one - y)) +
                                Interval(b[3]) * pw<2>(y)));
            out.push_back(range(-(pw<2>(pw<4>(x))) + x / Interval(3.0)));
            out.push_back(range(wide * (x * x - Interval(b[3]) * x) + (x - x * t)));
            out.push_back(range(pw<1>(x) * wide - pw<0>(x) * Interval(b[1]) + x * pw<3>(t)));
            return out;
        };
        const std::vector<Interval> taylor =
            guarded_all([&] { return shapes_of(Taylor<8>::seed(u), Interval(1.0)); });
        const std::vector<Interval> poly =
            guarded_all([&] { return shapes_of(Poly<1>::seed(u), Interval(1.0)); });
        ASSERT_EQ(taylor.size(), poly.size());
        for (size_t k = 0; k < taylor.size(); ++k) {
            ASSERT_TRUE(same_bits(taylor[k], poly[k]))
                << "shape " << k << " over " << show(u) << ": Taylor " << show(taylor[k])
                << ", Poly " << show(poly[k]);
            ++cases;
        }
    }
    EXPECT_EQ(cases, 120000);
}

} // namespace
} // namespace shapes::test
