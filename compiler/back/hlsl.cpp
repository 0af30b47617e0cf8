// HLSL (shader model 5 style) backend: the same vertex shader as the GLSL
// backend with HLSL semantics (POSITION for the barycentric coordinate,
// TEXCOORD0..2 for the sampling triangle, TEXCOORD3 for the patch index),
// checked by glslang's HLSL front end; and a matching pixel shader.
#include "backends.hpp"
#include "shader_common.hpp"

#include <algorithm>

namespace shapes::back {

namespace {

const Dialect& hlsl_dialect() {
    static const Dialect d{
        "float",
        "float",
        float_literal,
        math_names("", "atan2"),
        false,
        {"asm", "bool", "break", "buffer", "cbuffer", "centroid", "class", "column_major",
         "compile", "const", "continue", "discard", "do", "double", "else", "export", "extern",
         "false", "float", "for", "groupshared", "half", "if", "in", "inline", "inout", "int",
         "interface", "line", "lineadj", "linear", "matrix", "namespace", "nointerpolation",
         "noperspective", "out", "packoffset", "pass", "point", "precise", "register", "return",
         "row_major", "sample", "sampler", "shared", "snorm", "static", "string", "struct",
         "switch", "tbuffer", "technique", "texture", "triangle", "triangleadj", "true", "typedef",
         "uint", "uniform", "unorm", "unsigned", "vector", "void", "volatile", "while",
         // names of the generated interface itself
         "bary", "p0", "p1", "p2", "patch_id", "model", "view_projection", "normal_matrix",
         "position", "world_position", "world_normal", "world", "input", "output", "d", "P", "N",
         "q0", "q1", "q2", "trim", "corners"}};
    return d;
}

void emit_vertex(std::ostringstream& os, const EmitContext& cx, int& lines) {
    const std::vector<int> widths = attribute_widths(cx);
    // A patch index is needed only when patches have different kernels.
    const bool many = std::count_if(cx.plan.patches.begin(), cx.plan.patches.end(),
                                    [](const ir::PatchPlan& p) { return p.kernel == p.patch; }) > 1;
    os << generated_banner(cx, "//", "HLSL vertex shader");
    os << "\ncbuffer Transform : register(b0) {\n"
          "    float4x4 model;\n"
          "    float4x4 view_projection;\n"
          "    float4x4 normal_matrix;\n"
          "};\n\n"
          "struct VS_IN {\n"
          "    float3 bary : POSITION; // per vertex of the instance mesh\n"
          "    float2 p0 : TEXCOORD0;  // per instance: the domain sampling triangle\n"
          "    float2 p1 : TEXCOORD1;\n"
          "    float2 p2 : TEXCOORD2;\n";
    if (many) os << "    int patch_id : TEXCOORD3;\n";
    const bool csg = !cx.plan.pairs.empty();
    if (csg)
        os << "    // per instance, in a scene with CSG: curve corners' 3D points (shared by\n"
              "    // both surfaces), trim.x their mask (bit i: corner i), trim.y 1 to reverse\n"
              "    // the normal (a kept part of a subtracted solid)\n"
              "    float3 q0 : TEXCOORD4;\n"
              "    float3 q1 : TEXCOORD5;\n"
              "    float3 q2 : TEXCOORD6;\n"
              "    float2 trim : TEXCOORD7;\n";
    os << "};\n\n"
          "struct VS_OUT {\n"
          "    precise float4 position : SV_Position;\n"
          "    float3 world_position : TEXCOORD0;\n"
          "    float3 world_normal : TEXCOORD1;\n";
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i)
        os << "    " << hlsl_type(widths[i]) << " "
           << safe_name(hlsl_dialect(), cx.plan.attributes[i]) << " : TEXCOORD" << i + 2 << ";\n";
    os << "};\n";
    ShaderSyntax syn{&hlsl_dialect(), "float2", "float3", "out", "float3(0.0, 0.0, 0.0)"};
    lines += emit_patch_functions(os, cx, syn, widths);
    emit_seam_helper(os, cx);
    os << "\nVS_OUT main(VS_IN input) {\n"
          "    VS_OUT output;\n"
          "    precise float2 d = input.bary.x * input.p0 + input.bary.y * input.p1 + input.bary.z "
          "* "
          "input.p2;\n"
          "    float3 P;\n"
          "    float3 N;\n";
    std::string args;
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i) {
        os << "    " << hlsl_type(widths[i]) << " a_" << cx.plan.attributes[i] << ";\n";
        args += ", a_" + cx.plan.attributes[i];
    }
    if (cx.plan.patches.empty())
        os << "    P = float3(0.0, 0.0, 0.0);\n    N = float3(0.0, 0.0, 1.0);\n";
    else
        emit_patch_dispatch(os, cx, "input.patch_id", args, "float2");
    if (csg)
        os << "    int corners = int(input.trim.x);\n"
              "    if ((corners & 1) != 0 && input.bary.x == 1.0) P = input.q0;\n"
              "    if ((corners & 2) != 0 && input.bary.y == 1.0) P = input.q1;\n"
              "    if ((corners & 4) != 0 && input.bary.z == 1.0) P = input.q2;\n"
              "    if (input.trim.y != 0.0) N = -N;\n";
    os << "    float4 world = mul(model, float4(P, 1.0));\n"
          "    output.position = mul(view_projection, world);\n"
          "    output.world_position = world.xyz;\n"
          "    output.world_normal = normalize(mul((float3x3)normal_matrix, N));\n";
    for (size_t i = 0; i < cx.plan.attributes.size(); ++i)
        os << "    output." << safe_name(hlsl_dialect(), cx.plan.attributes[i]) << " = a_"
           << cx.plan.attributes[i] << ";\n";
    os << "    return output;\n}\n";
}

void emit_fragment(std::ostringstream& os, const EmitContext& cx) {
    os << generated_banner(cx, "//", "HLSL pixel shader");
    os << "// Phong with a hemisphere ambient term.\n"
          "cbuffer Lighting : register(b1) {\n"
          "    float4 light_direction;\n"
          "    float4 eye_position;\n"
          "    float4 base_color;\n"
          "};\n\n"
          "struct PS_IN {\n"
          "    float4 position : SV_Position;\n"
          "    float3 world_position : TEXCOORD0;\n"
          "    float3 world_normal : TEXCOORD1;\n"
          "};\n\n"
          "float4 main(PS_IN input) : SV_Target {\n"
          "    float3 n = normalize(input.world_normal);\n"
          "    // At a singular point of the parameterization (a pole) the surface normal is\n"
          "    // 0 / 0: the triangle's own normal then, from the position's derivatives.\n"
          "    if (any(isnan(n)))\n"
          "        n = normalize(cross(ddx(input.world_position), ddy(input.world_position)));\n"
          "    float3 l = normalize(light_direction.xyz);\n"
          "    float3 e = normalize(eye_position.xyz - input.world_position);\n"
          "    if (dot(n, e) < 0.0) n = -n;\n"
          "    float3 h = normalize(l + e);\n"
          "    float diffuse = max(dot(n, l), 0.0);\n"
          "    float specular = pow(max(dot(n, h), 0.0), 48.0);\n"
          "    float3 sky = lerp(float3(0.18, 0.16, 0.14), float3(0.35, 0.40, 0.48), 0.5 + 0.5 * "
          "n.z);\n"
          "    float3 color = base_color.rgb * (sky + 0.85 * diffuse) + float3(0.35, 0.35, 0.35) * "
          "specular;\n"
          "    return float4(color, 1.0);\n"
          "}\n";
}

} // namespace

Emitted emit_hlsl(const EmitContext& cx, Stage stage) {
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
