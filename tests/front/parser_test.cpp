// Parser: precedence and desugaring (through the one-line AST dump), the
// module structure, error recovery and the nesting limit.
#include "front/parser.hpp"

#include "front/frontend.hpp"

#include <gtest/gtest.h>

using namespace shapes::front;

namespace {

// The one-line dump of `text` parsed as one expression, or "ERROR: codes".
std::string expr(const std::string& text) {
    Diagnostics diags;
    int file = diags.add_file("t.shape", text);
    ExprPtr e = parse_expression(file, diags);
    if (!e || diags.has_errors()) {
        std::string codes = "ERROR:";
        for (const std::string& c : diags.codes()) codes += " " + c;
        return codes;
    }
    return dump_expr(*e);
}

std::vector<std::string> module_errors(const std::string& text) {
    Diagnostics diags;
    int file = diags.add_file("t.shape", text);
    parse_module(file, diags);
    return diags.codes();
}

TEST(Parser, ArithmeticPrecedenceAndAssociativity) {
    EXPECT_EQ(expr("1 + 2 * 3"), "(+ 1 (* 2 3))");
    EXPECT_EQ(expr("1 - 2 - 3"), "(- (- 1 2) 3)");
    EXPECT_EQ(expr("8 / 4 / 2"), "(/ (/ 8 4) 2)");
    EXPECT_EQ(expr("(1 + 2) * 3"), "(* (+ 1 2) 3)");
    EXPECT_EQ(expr("-a * b"), "(* (- a) b)");
    EXPECT_EQ(expr("-v.x"), "(- (.x v))");
    EXPECT_EQ(expr("--x"), "(- (- x))");
}

TEST(Parser, LogicAndComparisonLevels) {
    EXPECT_EQ(expr("a < b == c"), "(== (< a b) c)");
    EXPECT_EQ(expr("a || b && c"), "(|| a (&& b c))");
    EXPECT_EQ(expr("!a && b"), "(&& (! a) b)");
    EXPECT_EQ(expr("a + 1 <= b * 2"), "(<= (+ a 1) (* b 2))");
}

TEST(Parser, PipeIsACallWithTheLeftSideFirst) {
    EXPECT_EQ(expr("a |> f(b)"), "(call|> f a b)");
    EXPECT_EQ(expr("a |> f"), "(call|> f a)");
    EXPECT_EQ(expr("x |> g(1) |> h(2)"), "(call|> h (call|> g x 1) 2)");
    EXPECT_EQ(expr("a + b |> f(r: 2)"), "(call|> f (+ a b) r: 2)");
    EXPECT_EQ(expr("x |> f() + 1"), "(+ (call|> f x) 1)");
}

TEST(Parser, PostfixChains) {
    EXPECT_EQ(expr("f(1)(2)"), "(call (call f 1) 2)");
    EXPECT_EQ(expr("l[0].xy"), "(.xy (index l 0))");
    EXPECT_EQ(expr("f(a, r: 1, h: 2)"), "(call f a r: 1 h: 2)");
    EXPECT_EQ(expr("f(a,)"), "(call f a)");
}

TEST(Parser, TuplesListsAndComprehensions) {
    EXPECT_EQ(expr("(1, 2)"), "(tuple 1 2)");
    EXPECT_EQ(expr("(1, 2, 3,)"), "(tuple 1 2 3)");
    EXPECT_EQ(expr("(1)"), "1");
    EXPECT_EQ(expr("[]"), "(list)");
    EXPECT_EQ(expr("[1, [2], 3,]"), "(list 1 (list 2) 3)");
    EXPECT_EQ(expr("[for i in 0..n + 1: i * 2]"), "(for (i .. 0 (+ n 1)) (* i 2))");
    EXPECT_EQ(expr("[for i in 0..=2, p in pts: p]"), "(for (i ..= 0 2) (p in pts) p)");
}

TEST(Parser, IfBlocksAndLambdas) {
    EXPECT_EQ(expr("if a { 1 } else if b { 2 } else { 3 }"),
              "(if a (block 1) (if b (block 2) (block 3)))");
    EXPECT_EQ(expr("{ let x = 1; const y: float = x; x + y }"),
              "(block (let x 1) (let y : float x) (+ x y))");
    EXPECT_EQ(expr("|p: vec3, s| p * s + t"), "(lambda ((p vec3) (s any)) (+ (* p s) t))");
    EXPECT_EQ(expr("|| 1"), "(lambda () 1)");
    EXPECT_EQ(expr("(|x| x * 2)(3)"), "(call (lambda ((x any)) (* x 2)) 3)");
}

TEST(Parser, PatchItemsKeepTheirOrder) {
    EXPECT_EQ(
        expr("patch(u in [0, 1], a in [0, 2 * pi] periodic) { let q = u; position: (q, a, 0), "
             "let w = 2; uv: (u, w) }"),
        "(patch (u in 0 1) (a in 0 (* 2 pi) periodic) (let q u) position: (tuple q a 0) "
        "(let w 2) uv: (tuple u w))");
}

TEST(Parser, Module) {
    std::string dump = dump_ast("t.shape", "import std.primitives (sphere, cylinder,);\n"
                                           "import \"parts/gear.shape\";\n"
                                           "param n: float = 3;;\n"
                                           "fn f(a: float, b: csg = 2) -> patch { a }\n"
                                           "object o = f(1);\n");
    EXPECT_EQ(dump, "(import std.primitives (sphere cylinder))\n"
                    "(import \"parts/gear.shape\")\n"
                    "(param n : float 3)\n"
                    "(fn f\n"
                    "  ((a float) (b csg = 2))\n"
                    "  -> patch\n"
                    "  (block a))\n"
                    "(object o (call f 1))\n");
}

TEST(Parser, TypesIncludeFnSignatures) {
    EXPECT_TRUE(module_errors("fn w(f: fn(vec3) -> vec3, g: fn, h: patch) -> fn { f }").empty());
    EXPECT_EQ(module_errors("fn w(x: int) -> float { x }"), std::vector<std::string>{"E0209"});
}

TEST(Parser, SyntaxErrors) {
    EXPECT_EQ(expr("(1, 2, 3, 4)"), "ERROR: E0205");
    EXPECT_EQ(expr("(1,)"), "ERROR: E0205");
    EXPECT_EQ(expr("()"), "ERROR: E0202");
    EXPECT_EQ(expr("patch(u in [0, 1]) { position: (u, 0, 0) }"), "ERROR: E0206");
    EXPECT_EQ(expr("{ let x = 1; }"), "ERROR: E0207");
    EXPECT_EQ(expr("\"s\""), "ERROR: E0208");
    EXPECT_EQ(expr("f(a: 1, 2)"), "ERROR: E0210");
    EXPECT_EQ(expr("if a { 1 }"), "ERROR: E0201");
    EXPECT_EQ(expr("1 +"), "ERROR: E0202");
    EXPECT_EQ(expr("1 2"), "ERROR: E0201");
}

TEST(Parser, RecoveryReportsOneErrorPerBrokenDeclaration) {
    EXPECT_EQ(module_errors("const a = ;\n"
                            "const b = 2;\n"
                            "fn f() -> float { let x = ; x }\n"
                            "object o = (1;\n"
                            "let ok = 1;\n"
                            "x = 2;\n"),
              (std::vector<std::string>{"E0202", "E0202", "E0201", "E0203"}));
}

TEST(Parser, RecoveryAfterAnUnclosedBlock) {
    // The missing `}` is noticed at the next top-level keyword on its own line.
    EXPECT_EQ(module_errors("fn f() -> float {\n"
                            "    let x = 1;\n"
                            "fn g() -> float { 2 }\n"
                            "const c = ;\n"),
              (std::vector<std::string>{"E0202", "E0202"}));
}

TEST(Parser, MissingSemicolonIsReportedAfterThePreviousToken) {
    Diagnostics diags;
    int file = diags.add_file("t.shape", "const a = 1\nconst b = 2;\n");
    parse_module(file, diags);
    ASSERT_EQ(diags.errors().size(), 1u);
    EXPECT_EQ(diags.errors()[0].line, 1);
    EXPECT_EQ(diags.errors()[0].col, 12);
}

TEST(Parser, NestingIsBounded) {
    auto nested = [](int n) { return std::string(n, '(') + "1" + std::string(n, ')'); };
    EXPECT_EQ(expr(nested(200)), "1");
    EXPECT_EQ(expr(nested(256)), "ERROR: E0204");
    EXPECT_EQ(expr(nested(100000)), "ERROR: E0204");
    EXPECT_EQ(expr(std::string(100000, '-') + "1"), "ERROR: E0204");
    EXPECT_EQ(expr(std::string(100000, '[') + "1"), "ERROR: E0204");
    std::string blocks;
    for (int i = 0; i < 1000; ++i) blocks += "{ ";
    EXPECT_EQ(expr(blocks + "1" + std::string(1000, '}')), "ERROR: E0204");
}

TEST(Parser, LongOperatorChainsAreBoundedToo) {
    // A left-associative chain nests in the tree even without parentheses.
    std::string sum = "1";
    for (int i = 0; i < 100; ++i) sum += " + 1";
    EXPECT_NE(expr(sum), "ERROR: E0204");
    for (int i = 0; i < 100000; ++i) sum += " + 1";
    EXPECT_EQ(expr(sum), "ERROR: E0204");
    std::string calls = "f";
    for (int i = 0; i < 100000; ++i) calls += "()";
    EXPECT_EQ(expr(calls), "ERROR: E0204");
    std::string pipes = "x";
    for (int i = 0; i < 100000; ++i) pipes += " |> f";
    EXPECT_EQ(expr(pipes), "ERROR: E0204");
}

TEST(Parser, AFileWithLexicalErrorsIsNotParsed) {
    // Only the lexical error: the parser would mostly report its echoes.
    EXPECT_EQ(module_errors("const a = 1 $ 2;\nconst b = ;\n"), std::vector<std::string>{"E0105"});
}

} // namespace
