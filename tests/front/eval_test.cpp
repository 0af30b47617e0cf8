// Evaluator and lowering: what compiled programs put into the ir::Scene,
// checked by interpreting the graph (ir::evaluate) where values matter.
#include "test_util.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

using namespace shapes;
using namespace shapes::front;
using namespace shapes::front::test;

namespace {

constexpr double kPi = std::numbers::pi;

const char* kSphere = R"(
fn sphere(r: float) -> solid {
    solid(patch(th in [0, pi], ph in [0, 2 * pi] periodic) {
        position: (r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th)),
        uv: (ph / (2 * pi), th / pi)
    })
}
)";

TEST(Eval, SpherePatchEvaluatesToPointsOnTheSphere) {
    Compiled c;
    compile(c, std::string(kSphere) + "object ball = sphere(2.5);");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.patches.size(), 1u);
    const ir::Patch& p = c.scene.patches[0];
    EXPECT_EQ(p.name, "ball_0");
    EXPECT_EQ(p.u.name, "th");
    EXPECT_EQ(p.u.lo, 0.0);
    EXPECT_EQ(p.u.hi, kPi);
    EXPECT_FALSE(p.u.periodic);
    EXPECT_EQ(p.v.name, "ph");
    EXPECT_EQ(p.v.hi, 2 * kPi);
    EXPECT_TRUE(p.v.periodic);
    EXPECT_EQ(p.loc.line, 3);
    EXPECT_EQ(p.loc.col, 11);
    EXPECT_EQ(p.loc.file, "test.shape");
    ASSERT_EQ(p.attributes.size(), 1u);
    EXPECT_EQ(p.attributes[0].name, "uv");
    EXPECT_EQ(p.attributes[0].width, 2);
    EXPECT_EQ(p.attributes[0].comps[2], ir::kNoNode);
    for (double u : {0.1, 0.7, 1.9, 3.0})
        for (double v : {0.0, 1.0, 4.5}) {
            auto q = eval_position(c.scene, p, u, v);
            EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), 2.5, 1e-12);
            EXPECT_NEAR(q[2], 2.5 * std::cos(u), 1e-12);
            EXPECT_NEAR(eval_node(c.scene, p.attributes[0].comps[1], u, v), u / kPi, 1e-15);
        }
    // Positions depend only on Var 0 and Var 1.
    for (ir::NodeId n : p.position) EXPECT_TRUE(c.scene.graph.depends_on_var(n));
    ASSERT_EQ(c.scene.objects.size(), 1u);
    EXPECT_EQ(c.scene.objects[0].name, "ball");
    EXPECT_EQ(c.scene.objects[0].loc.line, 8);
    const ir::CsgNode& root = c.scene.csg[c.scene.objects[0].root];
    EXPECT_EQ(root.op, ir::CsgOp::Leaf);
    EXPECT_EQ(c.scene.solids[root.solid].patches, std::vector<int>{0});
}

TEST(Eval, LoopsUnrollIntoPatches) {
    Compiled c;
    compile(c, R"(
param n = 5;
fn strip(i: float) -> patch {
    patch(u in [i, i + 1], v in [0, 1]) { position: (u, v, i * 10) }
}
object strips = solid([for i in 0..n: strip(i)]);
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.patches.size(), 5u);
    for (int i = 0; i < 5; ++i) {
        const ir::Patch& p = c.scene.patches[i];
        EXPECT_EQ(p.name, "strips_" + std::to_string(i));
        EXPECT_EQ(p.u.lo, i);
        EXPECT_EQ(p.u.hi, i + 1);
        EXPECT_TRUE(c.scene.graph.is_const(p.position[2], i * 10.0));
        EXPECT_EQ(eval_position(c.scene, p, 0.25, 0.5)[0], 0.25);
    }
}

TEST(Eval, ComprehensionsNestAndIterateLists) {
    Compiled c;
    compile(c, R"(
const grid = [for i in 0..2, j in 0..=2: (i, j)];
const sums = [for p in grid: p.x + p.y];
const n = len(grid) + sums[5] * 100 + len([for i in 3..1: i]);
object o = solid(patch(u in [0, n], v in [0, 1]) { position: (u, v, 0) });
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 6 + 3 * 100); // grid[5] = (1, 2)
}

TEST(Eval, PipeAndNamedArgumentsBuildTheSameGraph) {
    Compiled c;
    compile(c, R"(
fn f(a: float, b: float = 1, c: float = 2) -> float { a * 3 + b * 5 + c * 7 }
object o = solid(patch(u in [0, 1], v in [0, 1]) {
    position: (f(u, 2, c: v), u |> f(c: v, b: 2), f(c: v, a: u, b: 2)),
    defaults: f(u)
});
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    const ir::Patch& p = c.scene.patches[0];
    EXPECT_EQ(p.position[0], p.position[1]);
    EXPECT_EQ(p.position[0], p.position[2]);
    EXPECT_EQ(eval_node(c.scene, p.position[0], 1.0, 0.5), 3 + 10 + 3.5);
    EXPECT_EQ(eval_node(c.scene, p.attributes[0].comps[0], 1.0, 0.5), 3 + 5 + 14);
}

TEST(Eval, HashConsingSharesCommonSubexpressions) {
    Compiled c;
    compile(c, R"(
fn wave(x: float) -> float { sin(x * 3) * 2 }
let a = patch(u in [0, 1], v in [0, 1]) { position: (wave(u), v, wave(u) + 1) };
let b = patch(s in [0, 2], t in [0, 1]) { position: (t, wave(s), 0) };
object o = solid(a, b);
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    const ir::Patch& a = c.scene.patches[0];
    const ir::Patch& b = c.scene.patches[1];
    EXPECT_EQ(a.position[0], b.position[1]); // wave(Var 0) built once
    EXPECT_EQ(c.scene.graph.node(a.position[2]).op, ir::Op::Add);
    EXPECT_TRUE(c.scene.graph.node(a.position[2]).a == a.position[0] ||
                c.scene.graph.node(a.position[2]).b == a.position[0]);
    EXPECT_EQ(a.position[1], b.position[0]); // Var 1
}

TEST(Eval, ParamOverrides) {
    const std::string src = R"(
param count = 2;
param size = (1, 2);
param hollow = false;
object o = solid([for i in 0..count: patch(u in [0, size.x], v in [0, size.y]) {
    position: (u, v, if hollow { i } else { -i })
}]);
)";
    {
        Compiled c;
        compile(c, src);
        ASSERT_TRUE(c.ok) << c.diags.render();
        EXPECT_EQ(c.scene.patches.size(), 2u);
        EXPECT_EQ(c.scene.patches[0].u.hi, 1.0);
    }
    {
        Options o;
        o.defines = {{"count", "4"}, {"size", "(3, -2e-1)"}, {"hollow", "true"}};
        Compiled c;
        compile(c, src, o);
        EXPECT_EQ(c.codes(), std::vector<std::string>{"E0411"}); // v in [0, -0.2]
        o.defines[1].second = "(3,90deg)";
        Compiled d;
        compile(d, src, o);
        ASSERT_TRUE(d.ok) << d.diags.render();
        EXPECT_EQ(d.scene.patches.size(), 4u);
        EXPECT_EQ(d.scene.patches[0].u.hi, 3.0);
        EXPECT_EQ(d.scene.patches[0].v.hi, kPi / 2);
        EXPECT_TRUE(d.scene.graph.is_const(d.scene.patches[3].position[2], 3.0));
    }
    {
        Options o;
        o.defines = {{"count", "(1,2)"}, {"colour", "1"}, {"size", "big"}};
        Compiled c;
        compile(c, src, o);
        EXPECT_EQ(c.codes(), (std::vector<std::string>{"E0306", "E0311", "E0401"}))
            << c.diags.render();
    }
}

TEST(Eval, DefaultsAreEvaluatedPerCallAtTopLevelScope) {
    Compiled c;
    compile(c, R"(
const base = 10;
fn f(x: float, y: float = base * 2) -> float { x + y }
object o = solid(patch(u in [0, f(1)], v in [0, f(1, 1)]) { position: (u, v, 0) });
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 21.0);
    EXPECT_EQ(c.scene.patches[0].v.hi, 2.0);
}

TEST(Eval, WarpMapsPositionsAndKeepsTheRest) {
    Compiled c;
    compile(c, std::string(kSphere) + R"(
fn translate(s: csg, t: vec3) -> csg { warp(s, |p: vec3| p + t) }
let s = sphere(1);
object moved = s |> translate((1, 2, 3));
object both = union(s, s |> translate((5, 0, 0)) |> translate((0, 0, 1)));
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.objects.size(), 2u);
    const ir::Patch& m = c.scene.patches[0];
    EXPECT_EQ(m.name, "moved_0");
    auto q = eval_position(c.scene, m, 1.0, 2.0);
    EXPECT_NEAR(q[0], std::sin(1.0) * std::cos(2.0) + 1, 1e-15);
    EXPECT_NEAR(q[2], std::cos(1.0) + 3, 1e-15);
    EXPECT_EQ(m.u.hi, kPi);
    EXPECT_TRUE(m.v.periodic);
    EXPECT_EQ(m.attributes.size(), 1u);
    // The second object: the untouched sphere and a twice-moved copy.
    const ir::Object& both = c.scene.objects[1];
    const ir::CsgNode& root = c.scene.csg[both.root];
    EXPECT_EQ(root.op, ir::CsgOp::Union);
    const ir::Patch& moved =
        c.scene.patches[c.scene.solids[c.scene.csg[root.right].solid].patches[0]];
    EXPECT_EQ(moved.name, "both_1");
    auto r = eval_position(c.scene, moved, 1.0, 2.0);
    EXPECT_NEAR(r[0], std::sin(1.0) * std::cos(2.0) + 5, 1e-15);
    EXPECT_NEAR(r[2], std::cos(1.0) + 1, 1e-15);
}

TEST(Eval, FlipTogglesAndSolidsFlattenTheirArguments) {
    Compiled c;
    compile(c, R"(
let p = patch(u in [0, 1], v in [0, 1]) { position: (u, v, 0) };
let q = patch(u in [0, 1], v in [0, 1]) { position: (u, 0, v) };
let s = solid([p, [flip(q)]], flip(flip(p)));
object o = flip(s);
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.patches.size(), 3u);
    EXPECT_TRUE(c.scene.patches[0].flip);
    EXPECT_FALSE(c.scene.patches[1].flip);
    EXPECT_TRUE(c.scene.patches[2].flip);
}

TEST(Eval, BsplineSpansBecomeBezierSegments) {
    Compiled c;
    compile(c, R"(
const pts = [(0, 0), (6, 0), (6, 6), (0, 6), (-6, 6)];
const prof = bspline2(pts);
const n = segments(prof);
const a = point(prof, 0, 0);   // (P0 + 4 P1 + P2) / 6
const b = point(prof, 1, 1);   // (P2 + 4 P3 + P4) / 6
const d = tangent(prof, 0, 0); // 3 (b1 - b0) = (P2 - P0) / 2
object o = solid(patch(u in [0, n], v in [0, 1]) { position: (a.x + b.x, a.y + b.y, d.x + d.y) });
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    const ir::Patch& p = c.scene.patches[0];
    EXPECT_EQ(p.u.hi, 2.0);
    EXPECT_TRUE(c.scene.graph.is_const(p.position[0], 5.0 + 0.0));
    EXPECT_TRUE(c.scene.graph.is_const(p.position[1], 1.0 + 6.0));
    EXPECT_NEAR(c.scene.graph.const_value(p.position[2]), 6.0, 1e-12);
}

TEST(Eval, TangentIsTheDerivativeOfPoint) {
    Compiled c;
    compile(c, R"(
const prof = bezier2([(1, 0), (2, 1), (2, 3), (1, 4), (0, 5), (-1, 5), (-2, 4)]);
object o = solid([for i in 0..segments(prof): patch(t in [0, 1], s in [0, 1]) {
    let q = point(prof, i, t);
    let d = tangent(prof, i, t);
    position: (q.x, q.y, s),
    dq: d
}]);
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.patches.size(), 2u);
    for (const ir::Patch& p : c.scene.patches) {
        for (double t : {0.0, 0.3, 0.75, 1.0}) {
            const double h = 1e-6;
            for (int k = 0; k < 2; ++k) {
                double fd = (eval_node(c.scene, p.position[k], t + h, 0) -
                             eval_node(c.scene, p.position[k], t - h, 0)) /
                            (2 * h);
                EXPECT_NEAR(eval_node(c.scene, p.attributes[0].comps[k], t, 0), fd, 1e-6);
            }
        }
    }
    // t = 0 and t = 1 give the end control points exactly.
    const ir::Patch& second = c.scene.patches[1];
    EXPECT_EQ(eval_node(c.scene, second.position[0], 0, 0), 1.0);
    EXPECT_EQ(eval_node(c.scene, second.position[1], 1, 0), 4.0);
}

// A coordinate whose four control values are equal (a flat face, a vertical
// edge) is that constant in the graph, its tangent 0: exact (the Bernstein
// weights sum to 1), and interval code then sees no width in it.
TEST(Eval, ConstantCoordinateOfASegmentIsAConstant) {
    Compiled c;
    compile(c, R"(
const prof = bezier2([(0.48, 0.06), (0.6, 0.06), (0.7, 0.06), (0.8, 0.06), (0.8, 0.1), (0.8, 0.2), (0.8, 0.3)]);
object o = solid([for i in 0..segments(prof): patch(t in [0, 1], s in [0, 1]) {
    let q = point(prof, i, t);
    let d = tangent(prof, i, t);
    position: (q.x, q.y, s),
    dq: d
}]);
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    ASSERT_EQ(c.scene.patches.size(), 2u);
    const ir::Patch& flat = c.scene.patches[0];
    const ir::Patch& upright = c.scene.patches[1];
    EXPECT_TRUE(c.scene.graph.is_const(flat.position[1], 0.06));
    EXPECT_TRUE(c.scene.graph.is_const(flat.attributes[0].comps[1], 0.0));
    EXPECT_FALSE(c.scene.graph.is_const(flat.position[0]));
    EXPECT_TRUE(c.scene.graph.is_const(upright.position[0], 0.8));
    EXPECT_TRUE(c.scene.graph.is_const(upright.attributes[0].comps[0], 0.0));
    EXPECT_FALSE(c.scene.graph.is_const(upright.position[1]));
    // The other coordinate still goes from end to end exactly.
    EXPECT_EQ(eval_node(c.scene, flat.position[0], 0, 0), 0.48);
    EXPECT_EQ(eval_node(c.scene, flat.position[0], 1, 0), 0.8);
}

TEST(Eval, CsgTreesAreBalancedWithChildrenFirst) {
    Compiled c;
    compile(c, R"(
fn cube(x: float) -> solid { solid(patch(u in [0, 1], v in [0, 1]) { position: (u + x, v, 0) }) }
object u5 = union([for i in 0..5: cube(i)]);
object d3 = difference(cube(0), cube(1), cube(2));
object i1 = intersection(cube(9));
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    const auto& csg = c.scene.csg;
    for (size_t i = 0; i < csg.size(); ++i) {
        if (csg[i].op == ir::CsgOp::Leaf) {
            EXPECT_GE(csg[i].solid, 0);
            continue;
        }
        EXPECT_LT(csg[i].left, static_cast<int>(i));
        EXPECT_LT(csg[i].right, static_cast<int>(i));
    }
    std::function<int(int)> depth = [&](int n) {
        if (csg[n].op == ir::CsgOp::Leaf) return 0;
        return 1 + std::max(depth(csg[n].left), depth(csg[n].right));
    };
    EXPECT_EQ(depth(c.scene.objects[0].root), 3); // ceil(log2 5)
    const ir::CsgNode& d = csg[c.scene.objects[1].root];
    EXPECT_EQ(d.op, ir::CsgOp::Difference);
    EXPECT_EQ(csg[d.left].op, ir::CsgOp::Difference); // (a - b) - c
    EXPECT_EQ(csg[d.right].op, ir::CsgOp::Leaf);
    EXPECT_EQ(csg[c.scene.objects[2].root].op, ir::CsgOp::Leaf);
    EXPECT_EQ(c.scene.patches.size(), 9u);
}

TEST(Eval, OnlyWhatObjectsReachIsEmitted) {
    Compiled c;
    compile(c, R"(
let p = patch(u in [0, 1], v in [0, 1]) { position: (u, v, 0) };
let unused = solid(patch(u in [0, 1], v in [0, 1]) { position: (v, u, 1) });
fn never() -> solid { solid(p) }
let s = solid(p);
object a = union(s, s);
object b = s;
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    // One patch and one solid per object; both leaves of `a` are the one solid.
    ASSERT_EQ(c.scene.patches.size(), 2u);
    EXPECT_EQ(c.scene.patches[0].name, "a_0");
    EXPECT_EQ(c.scene.patches[1].name, "b_0");
    EXPECT_EQ(c.scene.solids.size(), 2u);
    const ir::CsgNode& root = c.scene.csg[c.scene.objects[0].root];
    EXPECT_EQ(c.scene.csg[root.left].solid, c.scene.csg[root.right].solid);
}

TEST(Eval, LambdasCaptureValues) {
    Compiled c;
    compile(c, R"(
fn adder(k: float) -> fn { |x: float| x + k }
const fs = [for i in 0..3: adder(i * 10)];
const g = |x: float| fs[2](fs[1](x));
object o = solid(patch(u in [0, g(1)], v in [0, (|| 7)()]) { position: (u, v, 0) });
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 31.0);
    EXPECT_EQ(c.scene.patches[0].v.hi, 7.0);
}

TEST(Eval, PowUsesPowiForKnownIntegers) {
    Compiled c;
    compile(c, R"(
object o = solid(patch(u in [0.5, 1], v in [0, 1]) {
    position: (pow(u, 3), pow(u, -2.0), pow(u, v)),
    half: pow(u, 0.5)
});
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    const auto& g = c.scene.graph;
    const ir::Patch& p = c.scene.patches[0];
    EXPECT_EQ(g.node(p.position[0]).op, ir::Op::Powi);
    EXPECT_EQ(g.node(p.position[0]).k, 3);
    EXPECT_EQ(g.node(p.position[1]).op, ir::Op::Powi);
    EXPECT_EQ(g.node(p.position[1]).k, -2);
    EXPECT_EQ(g.node(p.position[2]).op, ir::Op::Pow);
    EXPECT_EQ(g.node(p.attributes[0].comps[0]).op, ir::Op::Pow);
}

TEST(Eval, KnownArithmeticFolds) {
    Compiled c;
    compile(c, R"(
const v = (1, 2, 3) * 2 - (0.5, 0.5, 0.5);
const w = v.zyx / 2;
const s = dot(v, w) + length((3, 4)) + cross(X, Y).z + abs(-2) + min(3, 1, 2) + max(1, 4)
        + clamp(5, 0, 1) + floor(2.7) + normalize((0, 5)).y;
object o = solid(patch(u in [0, s], v in [0, 1]) { position: (u, v, 0) });
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    // v = (1.5, 3.5, 5.5), w = (2.75, 1.75, 0.75): dot = 4.125 + 6.125 + 4.125
    EXPECT_EQ(c.scene.patches[0].u.hi, 14.375 + 5 + 1 + 2 + 1 + 4 + 1 + 2 + 1);
}

TEST(Eval, TypeAnnotationsCheckButDoNotConvert) {
    Compiled c;
    compile(c, R"(
fn as_csg(s: csg) -> csg { s }
let p = patch(u in [0, 1], v in [0, 1]) { position: (u, v, 0) };
object o = warp(as_csg(solid(p)), |q: vec3| q); // still a solid: warp keeps the kind
)");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.csg[c.scene.objects[0].root].op, ir::CsgOp::Leaf);
}

TEST(Eval, ErrorsInInlinedCallsCarryTheChain) {
    Compiled c;
    compile(c, R"(
fn inner(x: float) -> float { sqrt(x) }
fn outer(y: float) -> float { inner(y - 10) }
const a = outer(1);
)");
    EXPECT_EQ(c.codes(), std::vector<std::string>{"E0408"});
    ASSERT_EQ(c.diags.errors().size(), 1u);
    const Diagnostic& d = c.diags.errors()[0];
    EXPECT_EQ(d.line, 2);
    EXPECT_EQ(d.notes, (std::vector<std::string>{"in 'inner', called at test.shape:3:31",
                                                 "in 'outer', called at test.shape:4:11"}));
}

TEST(Eval, OneMistakeInALoopIsReportedOnce) {
    Compiled c;
    compile(c, R"(
const l = [for i in 0..100: sqrt(-1 - i)];
)");
    EXPECT_EQ(c.diags.error_count(), 100u); // different values: different messages
    Compiled d;
    compile(d, "const l = [for i in 0..100: 1 + true];");
    EXPECT_EQ(d.diags.error_count(), 1u);
}

TEST(Eval, LimitsStopRunawayPrograms) {
    Options o;
    o.max_steps = 100000;
    Compiled c;
    compile(c, "const big = [for i in 0..1e9: i];", o);
    EXPECT_EQ(c.codes(), std::vector<std::string>{"E0502"});
    Compiled d;
    compile(d, "const fs = |f: fn, x: float| f(f, x); const y = fs(fs, 1);");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0501"});
}

// Every program in tests/in (the snapshot inputs, written against the real
// standard library) compiles without errors.
TEST(Eval, SnapshotInputsCompile) {
    namespace fs = std::filesystem;
    int count = 0;
    for (const auto& entry : fs::directory_iterator(SHAPES_TESTS_IN_DIR)) {
        if (entry.path().extension() != ".shape") continue;
        ++count;
        ir::Scene scene;
        Diagnostics diags;
        bool ok = compile_file(entry.path().string(), Options{}, scene, diags);
        EXPECT_TRUE(ok) << diags.render();
        EXPECT_FALSE(scene.objects.empty()) << entry.path();
    }
    EXPECT_GT(count, 0);
}

TEST(Eval, SelectiveImportOfTheStdlibGivesTheSameGraph) {
    Compiled a, b;
    compile(a, "import std;\nobject s = sphere(2);");
    compile(b, "import std.primitives (sphere);\nobject s = sphere(2);");
    ASSERT_TRUE(a.ok) << a.diags.render();
    ASSERT_TRUE(b.ok) << b.diags.render();
    ASSERT_EQ(a.scene.graph.size(), b.scene.graph.size());
    ASSERT_EQ(a.scene.patches.size(), b.scene.patches.size());
    for (size_t i = 0; i < a.scene.patches.size(); ++i)
        EXPECT_EQ(a.scene.patches[i].position, b.scene.patches[i].position);
}

} // namespace
