// The shared C-like emitter: precedence, temporaries for shared values.
#include "back/c_like.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace shapes;
using ir::Op;

namespace {
back::Dialect plain() {
    return back::Dialect{"double",
                         "const double",
                         back::double_literal,
                         [](Op op) { return std::string(ir::op_info(op).text); },
                         false,
                         {"double"}};
}
std::string emit(const ir::Graph& g, ir::NodeId n) {
    back::Dialect d = plain();
    back::KernelEmitter em(g, d);
    std::ostringstream os;
    em.emit(os, {"u", "v"}, {{"r", n}}, 0);
    return os.str();
}
} // namespace

TEST(Emitter, ParenthesisesByPrecedence) {
    ir::Graph g;
    ir::NodeId u = g.var(0), v = g.var(1);
    EXPECT_EQ(emit(g, g.mul(g.add(u, v), g.sub(u, v))), "r = (u - v) * (u + v);\n");
    EXPECT_EQ(emit(g, g.sub(u, g.sub(v, u))), "r = u - (v - u);\n");
    EXPECT_EQ(emit(g, g.div(u, g.mul(v, u))), "r = u / (u * v);\n");
    EXPECT_EQ(emit(g, g.neg(g.add(u, v))), "r = -(u + v);\n");
}

TEST(Emitter, SharedValuesBecomeTemporaries) {
    ir::Graph g;
    ir::NodeId s = g.unary(Op::Sin, g.var(0));
    std::string text = emit(g, g.add(g.mul(s, g.var(1)), s));
    EXPECT_EQ(text, "const double t0 = sin(u);\nr = t0 + t0 * v;\n");
}

TEST(Emitter, LiteralsRoundTrip) {
    EXPECT_EQ(back::double_literal(0.1), "0.1");
    EXPECT_EQ(back::double_literal(2.0), "2.0");
    EXPECT_EQ(back::double_literal(1e300), "1e+300");
    EXPECT_EQ(back::float_literal(0.1), "0.1");
    back::Dialect d = plain();
    EXPECT_EQ(back::safe_name(d, "double"), "double_");
}
