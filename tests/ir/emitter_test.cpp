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

namespace {
// The interval dialect's shape (cpp_interval.cpp) with the centred forms on.
std::string emit_taylor(const ir::Graph& g, ir::NodeId n) {
    back::Dialect d{"Interval",
                    "const Interval",
                    [](double v) { return "Interval(" + back::double_literal(v) + ")"; },
                    back::math_names("shapes::", "atan2"),
                    true,
                    {},
                    "shapes::Poly"};
    back::KernelEmitter em(g, d);
    std::ostringstream os;
    em.emit(os, {"u", "v"}, {{"r", n}}, 0);
    return os.str();
}
} // namespace

// u (u + 0.5): u occurs twice, so the product is a centred form (of degree
// 2, which its type derives from the seed's 1), converted where the output
// uses it; v stays plain.
TEST(Emitter, PolynomialOfOneInputBecomesACentredForm) {
    ir::Graph g;
    ir::NodeId u = g.var(0), v = g.var(1);
    const ir::NodeId p = g.mul(u, g.add(u, g.constant(0.5)));
    EXPECT_EQ(emit_taylor(g, g.mul(p, v)),
              "const shapes::Poly<1> s_u = shapes::Poly<1>::seed(u);\n"
              "const Interval t0 = range(s_u * (s_u + Interval(0.5)));\n"
              "r = v * t0;\n");
    // One occurrence: the plain expression is already the exact range.
    EXPECT_EQ(emit_taylor(g, g.mul(g.powi(u, 3), v)), "r = v * shapes::powi(u, 3);\n");
    // A power inside the form has its exponent in the type: (u + u^2)^3.
    const std::string text = emit_taylor(g, g.powi(g.add(u, g.powi(u, 2)), 3));
    EXPECT_NE(text.find("range(shapes::powi<3>(s_u + shapes::powi<2>(s_u)))"), std::string::npos)
        << text;
}

// An exponent too large for the degree cap is no polynomial here (before,
// deg * k overflowed and passed the cap: the form then cut the power off at
// its degree and its range missed the value).
TEST(Emitter, HugePowerStaysPlain) {
    ir::Graph g;
    ir::NodeId u = g.var(0);
    const ir::NodeId p = g.mul(u, g.add(u, g.constant(0.5)));
    const std::string text = emit_taylor(g, g.unary(Op::Sin, g.powi(p, 1073741824)));
    EXPECT_NE(text.find("shapes::powi(t0, 1073741824)"), std::string::npos) << text;
    EXPECT_EQ(emit_taylor(g, g.unary(Op::Sin, g.powi(p, 1431655767))).find("powi(s_u"),
              std::string::npos);
}

// An exit with one Taylor-world user is computed once, into a temporary
// that both its range() and its user read.
TEST(Emitter, ExitUsedInsideTheFormIsComputedOnce) {
    ir::Graph g;
    ir::NodeId u = g.var(0);
    const ir::NodeId p = g.mul(u, g.add(u, g.constant(0.5)));
    const std::string text =
        emit_taylor(g, g.add(g.unary(Op::Sin, p), g.unary(Op::Cos, g.powi(p, 3))));
    size_t count = 0;
    for (size_t at = text.find("s_u + Interval(0.5)"); at != std::string::npos;
         at = text.find("s_u + Interval(0.5)", at + 1))
        ++count;
    EXPECT_EQ(count, 1u) << text;
}
