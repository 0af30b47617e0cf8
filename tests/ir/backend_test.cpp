// Backends on hand-built scenes (independent of the front end): shaders
// compile with glslang, and what a scene does not need is left out.
#include "back/backends.hpp"
#include "back/spirv/spirv.hpp"
#include "ir/plan.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace shapes;
using ir::Op;

namespace {

// A sphere of radius r as one patch (u longitude, v latitude).
int add_sphere(ir::Scene& s, double r, double cx, const std::string& name) {
    ir::Graph& g = s.graph;
    ir::NodeId u = g.var(0), v = g.var(1);
    ir::NodeId cv = g.unary(Op::Cos, v);
    ir::Patch p;
    p.name = name;
    p.u = {"u", 0.0, 2 * M_PI, true};
    p.v = {"v", -1.5, 1.5, false};
    p.position = {g.add(g.constant(cx), g.mul(g.constant(r), g.mul(g.unary(Op::Cos, u), cv))),
                  g.mul(g.constant(r), g.mul(g.unary(Op::Sin, u), cv)),
                  g.mul(g.constant(r), g.unary(Op::Sin, v))};
    p.attributes.push_back({"uv", 2, {g.div(u, g.constant(2 * M_PI)), v, ir::kNoNode}});
    s.patches.push_back(p);
    s.solids.push_back({{static_cast<int>(s.patches.size()) - 1}, {}});
    s.csg.push_back({ir::CsgOp::Leaf, static_cast<int>(s.solids.size()) - 1, -1, -1, {}});
    return static_cast<int>(s.csg.size()) - 1;
}

struct Built {
    ir::Scene scene;
    ir::Plan plan;
};

void one_sphere(Built& b) {
    int c = add_sphere(b.scene, 1.0, 0.0, "ball_0");
    b.scene.objects.push_back({"ball", c, {}});
    b.plan = ir::make_plan(b.scene);
}

void two_spheres(Built& b) {
    int a = add_sphere(b.scene, 1.0, 0.0, "pair_0");
    int c = add_sphere(b.scene, 0.5, 0.8, "pair_1");
    b.scene.csg.push_back({ir::CsgOp::Difference, -1, a, c, {}});
    b.scene.objects.push_back({"pair", static_cast<int>(b.scene.csg.size()) - 1, {}});
    b.plan = ir::make_plan(b.scene);
}

back::EmitContext context(const Built& b) {
    return {b.scene, b.plan, "hand.shape", "hand", "test"};
}

} // namespace

TEST(Backends, ShadersCompileWithGlslang) {
    for (auto build : {one_sphere, two_spheres}) {
        Built b;
        build(b);
        back::EmitContext cx = context(b);
        for (back::Stage st : {back::Stage::Vertex, back::Stage::Fragment}) {
            auto stage = st == back::Stage::Vertex ? spirv::Stage::Vertex : spirv::Stage::Fragment;
            std::string glsl = back::emit_glsl(cx, st).text;
            spirv::Module m = spirv::compile(glsl, spirv::Language::Glsl, stage);
            EXPECT_TRUE(m.ok) << m.log << glsl;
            std::string hlsl = back::emit_hlsl(cx, st).text;
            spirv::Module h = spirv::compile(hlsl, spirv::Language::Hlsl, stage);
            EXPECT_TRUE(h.ok) << h.log << hlsl;
            if (m.ok) {
                EXPECT_EQ(spirv::validate(m.words), "");
            }
            if (h.ok) {
                EXPECT_EQ(spirv::validate(h.words), "");
            }
        }
    }
}

TEST(Backends, SceneWithoutCsgGetsNoJacobianNorIntervalCode) {
    Built b;
    one_sphere(b);
    back::EmitContext cx = context(b);
    std::string cpp = back::emit_cpp(cx).text;
    EXPECT_NE(cpp.find("ball_0_d1"), std::string::npos);
    EXPECT_EQ(cpp.find("_d2"), std::string::npos);
    EXPECT_EQ(cpp.find("pair"), std::string::npos);
    std::string iv = back::emit_cpp_interval(cx).text;
    EXPECT_EQ(iv.find("Interval"), std::string::npos);
    EXPECT_EQ(iv.find("inline"), std::string::npos);
    // One patch: no patch index in the shader interface.
    EXPECT_EQ(back::emit_glsl(cx, back::Stage::Vertex).text.find("patch_id"), std::string::npos);
}

TEST(Backends, CsgSceneGetsPairsSecondDerivativesAndIntervals) {
    Built b;
    two_spheres(b);
    ASSERT_EQ(b.plan.pairs.size(), 1u);
    back::EmitContext cx = context(b);
    std::string cpp = back::emit_cpp(cx).text;
    EXPECT_NE(cpp.find("pair_0_d2"), std::string::npos);
    EXPECT_NE(cpp.find("pair_FJ("), std::string::npos);
    std::string iv = back::emit_cpp_interval(cx).text;
    // The interval code has each patch's second derivatives and no pair
    // functions (the bake composes them from the patch kernels).
    EXPECT_NE(iv.find("pair_0_d2("), std::string::npos);
    EXPECT_EQ(iv.find("pair_D2("), std::string::npos);
    EXPECT_NE(iv.find("shapes::RoundingGuard"), std::string::npos);
    EXPECT_NE(back::emit_glsl(cx, back::Stage::Vertex).text.find("patch_id"), std::string::npos);
}

TEST(Backends, UnusedAttributesAreLeftOut) {
    Built b;
    one_sphere(b);
    b.scene.patches[0].attributes.clear();
    b.plan = ir::make_plan(b.scene);
    back::EmitContext cx = context(b);
    EXPECT_EQ(back::emit_glsl(cx, back::Stage::Vertex).text.find("uv"), std::string::npos);
    EXPECT_EQ(back::emit_hlsl(cx, back::Stage::Vertex).text.find("uv"), std::string::npos);
}

TEST(Backends, ModuleNamesAreValidCppIdentifiers) {
    EXPECT_EQ(back::cpp_identifier("wheel-0"), "wheel_0");
    EXPECT_EQ(back::cpp_identifier("union"), "union_");
    EXPECT_EQ(back::cpp_identifier("2tire"), "m_2tire");
    EXPECT_EQ(back::cpp_identifier("_Hub"), "m_Hub");
    EXPECT_EQ(back::cpp_identifier("a__b"), "m_a_b");
}

TEST(Backends, NewtonLinesCountThePositionAndFirstDerivativeKernelsOnly) {
    // The code size bake reports counts the C++ kernels the run time calls:
    // position and first derivatives, not the normal or the second
    // derivatives (lang-spec/bake.md, Bytes). A kernel's statements are its
    // lines between the signature and the closing brace.
    Built b;
    two_spheres(b);
    const back::Emitted e = back::emit_cpp(context(b));
    auto statements = [&](const std::string& suffix) {
        int n = 0;
        for (const char* patch : {"pair_0", "pair_1"}) {
            const std::string head = std::string("void ") + patch + suffix + "(";
            size_t at = e.text.find(head);
            EXPECT_NE(at, std::string::npos) << head;
            if (at == std::string::npos) continue;
            const size_t end = e.text.find("\n}", at);
            for (size_t p = e.text.find('\n', at); p < end; p = e.text.find('\n', p + 1)) ++n;
        }
        return n;
    };
    const int eval = statements("_eval"), d1 = statements("_d1"), normal = statements("_normal"),
              d2 = statements("_d2");
    ASSERT_GT(normal, 0);
    ASSERT_GT(d2, 0);
    EXPECT_EQ(e.kernel_lines, eval + d1 + normal + d2);
    EXPECT_EQ(e.newton_lines, eval + d1);
}
