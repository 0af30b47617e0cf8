// GLSL 4.50 core backend: the vertex shader that evaluates an object's
// patches at the domain points of instanced sampling triangles, and a simple
// lit fragment shader. Interface (locations are fixed, the player relies on
// them): in 0 bary (per vertex), 1..3 p0 p1 p2 (per instance), 4 patch_id
// (per instance, only with more than one patch), 5..7 q0 q1 q2 and 8 trim
// (per instance, only in a scene with CSG); uniform block 0 Transform;
// out 0 world position, 1 world normal, 2.. attributes in plan order.
#include "backends.hpp"
#include "shader_common.hpp"

#include <algorithm>

namespace shapes::back {

namespace {

const Dialect& glsl_dialect() {
    static const Dialect d{"float",
                           "float", // GLSL const needs a constant expression; temporaries are plain
                           float_literal,
                           math_names("", "atan") /* GLSL's two-argument atan(y, x) */,
                           false,
                           {"active", "asm", "attribute", "buffer", "centroid", "coherent",
                            "common", "const", "filter", "flat", "in", "inout", "input",
                            "invariant", "layout", "noperspective", "out", "output", "partition",
                            "patch", "precise", "readonly", "restrict", "sample", "shared",
                            "smooth", "subroutine", "uniform", "varying", "volatile", "writeonly",
                            "main", "texture", "sampler",
                            // names of the generated interface itself
                            "bary", "p0", "p1", "p2", "patch_id", "model", "view_projection",
                            "normal_matrix", "world_position", "world_normal", "world", "d", "P",
                            "N", "q0", "q1", "q2", "trim", "corners"}};
    return d;
}

void emit_vertex(std::ostringstream& os, const EmitContext& cx, int& lines) {
    const std::vector<int> widths = attribute_widths(cx);
    // A patch index is needed only when patches have different kernels.
    const bool many = std::count_if(cx.plan.patches.begin(), cx.plan.patches.end(),
                                    [](const ir::PatchPlan& p) { return p.kernel == p.patch; }) > 1;
    os << "#version 450 core\n" << generated_banner(cx, "//", "Vertex shader");
    os << "\n// Per vertex of the instance mesh: barycentric coordinates on the base triangle.\n"
          "layout(location = 0) in vec3 bary;\n"
          "// Per instance: the domain sampling triangle"
       << (many ? " and the patch it lies in" : "")
       << ".\n"
          "layout(location = 1) in vec2 p0;\n"
          "layout(location = 2) in vec2 p1;\n"
          "layout(location = 3) in vec2 p2;\n";
    if (many) os << "layout(location = 4) in int patch_id;\n";
    const bool csg = !cx.plan.pairs.empty();
    if (csg)
        os << "// Per instance, in a scene with CSG: the 3D points of corners on an intersection\n"
              "// curve, computed once on the CPU and shared by both surfaces (watertight\n"
              "// seams), and trim.x the mask of those corners (bit i: corner i), trim.y 1\n"
              "// where the normal is reversed (a kept part of a subtracted solid).\n"
              "layout(location = 5) in vec3 q0;\n"
              "layout(location = 6) in vec3 q1;\n"
              "layout(location = 7) in vec3 q2;\n"
              "layout(location = 8) in vec2 trim;\n";
    os << "\nlayout(std140, binding = 0) uniform Transform {\n"
          "    mat4 model;\n"
          "    mat4 view_projection;\n"
          "    mat4 normal_matrix;\n"
          "};\n\n"
          "layout(location = 0) out vec3 world_position;\n"
          "layout(location = 1) out vec3 world_normal;\n";
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i)
        os << "layout(location = " << i + 2 << ") out " << glsl_type(widths[i]) << " "
           << safe_name(glsl_dialect(), cx.plan.attributes[i]) << ";\n";
    os << "invariant gl_Position;\n";
    ShaderSyntax syn{&glsl_dialect(), "vec2", "vec3", "out", "vec3(0.0)"};
    lines += emit_patch_functions(os, cx, syn, widths);
    emit_seam_helper(os, cx);
    os << "\nvoid main() {\n"
          "    // precise: every triangle computes a shared edge's domain point with the\n"
          "    // same operations, so neighbours agree bit for bit.\n"
          "    precise vec2 d = bary.x * p0 + bary.y * p1 + bary.z * p2;\n"
          "    vec3 P;\n"
          "    vec3 N;\n";
    std::string args;
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i) {
        os << "    " << glsl_type(widths[i]) << " a_" << cx.plan.attributes[i] << ";\n";
        args += ", a_" + cx.plan.attributes[i];
    }
    if (cx.plan.patches.empty())
        os << "    P = vec3(0.0);\n    N = vec3(0.0, 0.0, 1.0);\n";
    else
        emit_patch_dispatch(os, cx, "patch_id", args, "vec2");
    if (csg)
        os << "    int corners = int(trim.x);\n"
              "    if ((corners & 1) != 0 && bary.x == 1.0) P = q0;\n"
              "    if ((corners & 2) != 0 && bary.y == 1.0) P = q1;\n"
              "    if ((corners & 4) != 0 && bary.z == 1.0) P = q2;\n"
              "    if (trim.y != 0.0) N = -N;\n";
    os << "    vec4 world = model * vec4(P, 1.0);\n"
          "    gl_Position = view_projection * world;\n"
          "    world_position = world.xyz;\n"
          "    world_normal = normalize(mat3(normal_matrix) * N);\n";
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i)
        os << "    " << safe_name(glsl_dialect(), cx.plan.attributes[i]) << " = a_"
           << cx.plan.attributes[i] << ";\n";
    os << "}\n";
}

void emit_fragment(std::ostringstream& os, const EmitContext& cx) {
    os << "#version 450 core\n" << generated_banner(cx, "//", "Fragment shader");
    os << "// Phong with a hemisphere ambient term, so curvature reads at a glance.\n"
          "layout(location = 0) in vec3 world_position;\n"
          "layout(location = 1) in vec3 world_normal;\n"
          "layout(std140, binding = 1) uniform Lighting {\n"
          "    vec4 light_direction; // towards the light, world space\n"
          "    vec4 eye_position;\n"
          "    vec4 base_color;\n"
          "};\n"
          "layout(location = 0) out vec4 frag_color;\n\n"
          "void main() {\n"
          "    vec3 n = normalize(world_normal);\n"
          "    // At a singular point of the parameterization (a pole) the surface normal is\n"
          "    // 0 / 0: the triangle's own normal then, from the position's derivatives.\n"
          "    if (any(isnan(n))) n = normalize(cross(dFdx(world_position), "
          "dFdy(world_position)));\n"
          "    vec3 l = normalize(light_direction.xyz);\n"
          "    vec3 e = normalize(eye_position.xyz - world_position);\n"
          "    if (dot(n, e) < 0.0) n = -n; // back faces of open cuts read as the inside\n"
          "    vec3 h = normalize(l + e);\n"
          "    float diffuse = max(dot(n, l), 0.0);\n"
          "    float specular = pow(max(dot(n, h), 0.0), 48.0);\n"
          "    vec3 sky = mix(vec3(0.18, 0.16, 0.14), vec3(0.35, 0.40, 0.48), 0.5 + 0.5 * n.z);\n"
          "    vec3 color = base_color.rgb * (sky + 0.85 * diffuse) + vec3(0.35) * specular;\n"
          "    frag_color = vec4(color, 1.0);\n"
          "}\n";
}

} // namespace

Emitted emit_glsl(const EmitContext& cx, Stage stage) {
    std::ostringstream os;
    Emitted e;
    if (stage == Stage::Vertex)
        emit_vertex(os, cx, e.kernel_lines);
    else
        emit_fragment(os, cx);
    e.text = os.str();
    return e;
}

} // namespace shapes::back
