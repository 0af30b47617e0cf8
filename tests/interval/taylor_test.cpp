// shapes/taylor.hpp (the centred forms the interval code generator writes
// for polynomials of one parameter) against MPFI:
//  - soundness: for random polynomial expression trees of degree up to 6,
//    written with the same operations the generated kernels use, range()
//    over a random interval U must contain MPFI's enclosure of the
//    polynomial at every sampled point of U (its ends, its midpoint and
//    random points);
//  - tightness: on cubic Bernstein segments (the profile segments of the
//    samples) over narrow intervals, range() is second-order tight: its width
//    exceeds |p(b) - p(a)| by at most C w^2, where the natural interval
//    extension exceeds it by a multiple of w.
#include "mpfi_reference.hpp"

#include <shapes/taylor.hpp>

namespace shapes::test {
namespace {

constexpr int kDegree = 6;
using T6 = Taylor<kDegree>;

// A polynomial expression tree in one variable x.
struct Node {
    enum Op { Const, X, Add, Sub, Mul, Neg, Pow } op;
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
    // MPFI's enclosure at a point.
    Interval at(double x) const {
        Ref r;
        eval_ref(root_, x, r.get());
        return r.outward();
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
        if (pick < 0.85) {
            const int a = grow(budget, depth + 1);
            return add({Node::Neg, 0, a, -1, 0, nodes_[a].deg});
        }
        const int k = s_.integer(0, 3);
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
        case Node::Neg:
            return -eval_t(n.a, x);
        case Node::Pow:
            return powi(eval_t(n.a, x), n.k);
        }
        return x;
    }
    void eval_ref(int i, double x, mpfi_ptr out) const {
        const Node& n = nodes_[i];
        Ref a, b;
        switch (n.op) {
        case Node::Const:
            mpfi_set_d(out, n.c);
            return;
        case Node::X:
            mpfi_set_d(out, x);
            return;
        case Node::Add:
        case Node::Sub:
        case Node::Mul:
            eval_ref(n.a, x, a.get());
            eval_ref(n.b, x, b.get());
            if (n.op == Node::Add) mpfi_add(out, a.get(), b.get());
            if (n.op == Node::Sub) mpfi_sub(out, a.get(), b.get());
            if (n.op == Node::Mul) mpfi_mul(out, a.get(), b.get());
            return;
        case Node::Neg:
            eval_ref(n.a, x, a.get());
            mpfi_neg(out, a.get());
            return;
        case Node::Pow:
            eval_ref(n.a, x, a.get());
            mpfi_set_d(out, 1.0);
            for (int j = 0; j < n.k; ++j) mpfi_mul(out, out, a.get());
            return;
        }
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

} // namespace
} // namespace shapes::test
