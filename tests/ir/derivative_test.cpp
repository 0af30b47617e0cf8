// Derivative rules against central finite differences for every opcode, and
// the memo keeping derivatives of shared DAGs linear in size.
#include "ir/derivative.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace shapes::ir;

namespace {

// f built from u only; compares df/du with a central difference at u0.
void check(const char* what, const std::function<NodeId(Graph&, NodeId)>& build, double u0) {
    Graph g;
    NodeId u = g.var(0);
    NodeId f = build(g, u);
    Differentiator d(g, 0);
    NodeId df = d.d(f);
    Differentiator d2(g, 0);
    NodeId ddf = d2.d(df);
    auto at = [&](NodeId n, double x) { return evaluate(g, {x}, n)[n]; };
    const double h = 1e-5;
    double fd = (at(f, u0 + h) - at(f, u0 - h)) / (2 * h);
    double fd2 = (at(df, u0 + h) - at(df, u0 - h)) / (2 * h);
    EXPECT_NEAR(at(df, u0), fd, 1e-7 * (1 + std::fabs(fd))) << what;
    EXPECT_NEAR(at(ddf, u0), fd2, 1e-6 * (1 + std::fabs(fd2))) << what;
}

} // namespace

TEST(Derivative, EveryOpcodeAgreesWithFiniteDifferences) {
    auto c = [](Graph& g, double x) { return g.constant(x); };
    check(
        "add", [&](Graph& g, NodeId u) { return g.add(u, g.mul(u, u)); }, 0.7);
    check(
        "sub", [&](Graph& g, NodeId u) { return g.sub(c(g, 2.0), g.powi(u, 3)); }, 0.7);
    check(
        "mul", [&](Graph& g, NodeId u) { return g.mul(g.unary(Op::Sin, u), g.unary(Op::Exp, u)); },
        0.4);
    check(
        "div", [&](Graph& g, NodeId u) { return g.div(g.unary(Op::Sin, u), g.add(u, c(g, 2.0))); },
        0.4);
    check(
        "neg", [&](Graph& g, NodeId u) { return g.neg(g.powi(u, 2)); }, 0.4);
    check(
        "sqrt", [&](Graph& g, NodeId u) { return g.unary(Op::Sqrt, g.add(u, c(g, 1.0))); }, 0.4);
    check(
        "exp", [&](Graph& g, NodeId u) { return g.unary(Op::Exp, g.mul(c(g, 2.0), u)); }, 0.4);
    check(
        "log", [&](Graph& g, NodeId u) { return g.unary(Op::Log, g.add(u, c(g, 2.0))); }, 0.4);
    check(
        "sin", [&](Graph& g, NodeId u) { return g.unary(Op::Sin, g.powi(u, 2)); }, 0.9);
    check(
        "cos", [&](Graph& g, NodeId u) { return g.unary(Op::Cos, g.powi(u, 2)); }, 0.9);
    check(
        "tan", [&](Graph& g, NodeId u) { return g.unary(Op::Tan, u); }, 0.5);
    check(
        "asin", [&](Graph& g, NodeId u) { return g.unary(Op::Asin, u); }, 0.3);
    check(
        "acos", [&](Graph& g, NodeId u) { return g.unary(Op::Acos, u); }, 0.3);
    check(
        "atan", [&](Graph& g, NodeId u) { return g.unary(Op::Atan, g.mul(c(g, 3.0), u)); }, 0.3);
    check(
        "atan2",
        [&](Graph& g, NodeId u) {
            return g.make(Op::Atan2, g.unary(Op::Sin, u), g.add(u, c(g, 1.0)));
        },
        0.3);
    check(
        "powi", [&](Graph& g, NodeId u) { return g.powi(u, 5); }, 0.8);
    check(
        "powi<0", [&](Graph& g, NodeId u) { return g.powi(g.add(u, c(g, 1.0)), -3); }, 0.8);
    check(
        "pow", [&](Graph& g, NodeId u) { return g.make(Op::Pow, g.add(u, c(g, 1.0)), c(g, 2.5)); },
        0.8);
    check(
        "pow(x,x)", [&](Graph& g, NodeId u) { return g.make(Op::Pow, u, u); }, 0.8);
}

TEST(Derivative, PartialOfOtherVariableIsZero) {
    Graph g;
    NodeId f = g.mul(g.unary(Op::Sin, g.var(0)), g.constant(3.0));
    Differentiator dv(g, 1);
    EXPECT_TRUE(g.is_const(dv.d(f), 0.0));
}

TEST(Derivative, SharedDagStaysLinearWhereTreesExplode) {
    Graph g;
    NodeId x = g.var(0);
    for (int i = 0; i < 40; ++i) x = g.add(g.unary(Op::Sin, x), g.unary(Op::Cos, x));
    Differentiator d(g, 0);
    NodeId dx = d.d(x);
    EXPECT_LT(dag_size(g, {dx}), 40u * 12u);
    EXPECT_GT(tree_size(g, {dx}), 1e12); // the unshared tree is exponential
}
