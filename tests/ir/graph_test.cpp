// The graph's construction invariants: hash-consing, simplification, folding.
#include "ir/graph.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace shapes::ir;

TEST(Graph, HashConsingSharesEqualNodes) {
    Graph g;
    NodeId u = g.var(0), v = g.var(1);
    NodeId a = g.mul(g.unary(Op::Sin, u), v);
    NodeId b = g.mul(v, g.unary(Op::Sin, u)); // commuted
    EXPECT_EQ(a, b);
    size_t n = g.size();
    EXPECT_EQ(g.add(a, u), g.add(u, b));
    EXPECT_EQ(g.size(), n + 1);
}

TEST(Graph, OperandsPrecedeUsers) {
    Graph g;
    NodeId x = g.var(0);
    for (int i = 0; i < 50; ++i) x = g.add(g.mul(x, x), g.unary(Op::Cos, x));
    for (size_t i = 0; i < g.size(); ++i) {
        const Node& n = g.node(static_cast<NodeId>(i));
        if (n.a != kNoNode) {
            EXPECT_LT(n.a, static_cast<NodeId>(i));
        }
        if (n.b != kNoNode) {
            EXPECT_LT(n.b, static_cast<NodeId>(i));
        }
    }
}

TEST(Graph, SimplifiesIdentities) {
    Graph g;
    NodeId x = g.var(0);
    EXPECT_EQ(g.mul(x, g.constant(1.0)), x);
    EXPECT_EQ(g.add(g.constant(0.0), x), x);
    EXPECT_TRUE(g.is_const(g.mul(g.constant(0.0), x), 0.0));
    EXPECT_TRUE(g.is_const(g.sub(x, x), 0.0));
    EXPECT_EQ(g.neg(g.neg(x)), x);
    EXPECT_EQ(g.div(x, g.constant(1.0)), x);
    EXPECT_EQ(g.node(g.mul(x, x)).op, Op::Powi);
    EXPECT_EQ(g.powi(x, 1), x);
    EXPECT_TRUE(g.is_const(g.powi(x, 0), 1.0));
    EXPECT_EQ(g.make(Op::Pow, x, g.constant(3.0)), g.powi(x, 3));
    // Signs of constants are left where they are: rotated copies whose sines
    // differ in sign keep one structure and share a kernel template.
    NodeId s = g.add(x, g.constant(-2.0));
    EXPECT_EQ(g.node(s).op, Op::Add);
}

TEST(Graph, FoldsConstantsButNotDomainErrors) {
    Graph g;
    EXPECT_TRUE(g.is_const(g.add(g.constant(2.0), g.constant(3.0)), 5.0));
    EXPECT_TRUE(g.is_const(g.unary(Op::Sin, g.constant(0.0)), 0.0));
    NodeId bad = g.unary(Op::Sqrt, g.constant(-1.0));
    EXPECT_FALSE(g.is_const(bad));
    EXPECT_FALSE(g.depends_on_var(bad));
    NodeId inf = g.div(g.constant(1.0), g.constant(0.0));
    EXPECT_FALSE(g.is_const(inf));
}

TEST(Graph, SignedZerosAreDistinctLiterals) {
    Graph g;
    EXPECT_NE(g.constant(0.0), g.constant(-0.0));
    EXPECT_EQ(g.constant(0.5), g.constant(0.5));
}

TEST(Graph, EvaluateMatchesDirectComputation) {
    Graph g;
    NodeId u = g.var(0), v = g.var(1);
    NodeId f = g.add(g.mul(g.unary(Op::Cos, u), g.unary(Op::Exp, v)), g.make(Op::Atan2, v, u));
    std::vector<double> val = evaluate(g, {0.3, -0.7}, f);
    EXPECT_DOUBLE_EQ(val[f], std::cos(0.3) * std::exp(-0.7) + std::atan2(-0.7, 0.3));
}

TEST(Graph, CollectsConstantMultiplesOfOneTerm) {
    Graph g;
    NodeId x = g.unary(Op::Sin, g.var(0));
    NodeId s = g.add(g.mul(g.constant(0.25), x), g.mul(g.constant(0.75), x));
    EXPECT_EQ(s, x); // 0.25 x + 0.75 x = 1 x = x
    NodeId d = g.sub(g.mul(g.constant(3.0), x), x);
    EXPECT_EQ(d, g.mul(g.constant(2.0), x));
    // Constants go last in sums, whichever operand was built first.
    NodeId c = g.constant(0.5);
    EXPECT_EQ(g.add(c, x), g.add(x, c));
    EXPECT_EQ(g.node(g.add(c, x)).b, c);
}

TEST(Graph, FoldsConstantFactors) {
    Graph g;
    NodeId x = g.unary(Op::Sin, g.var(0));
    EXPECT_EQ(g.mul(g.constant(3.0), g.mul(g.constant(0.5), x)), g.mul(g.constant(1.5), x));
    EXPECT_EQ(g.mul(g.mul(x, g.constant(-2.0)), g.constant(4.0)), g.mul(g.constant(-8.0), x));
}
