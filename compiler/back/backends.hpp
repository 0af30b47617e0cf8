// The textual backends. Each takes the lowered scene and its needs plan
// (decided before emission, see ir/plan.hpp) and returns one file's text.
#pragma once

#include "ir/plan.hpp"
#include "ir/scene.hpp"

#include <string>
#include <vector>

namespace shapes::back {

enum class Stage { Vertex, Fragment };

struct EmitContext {
    const ir::Scene& scene;
    const ir::Plan& plan;
    std::string source_name; // for the header comment
    std::string module;      // a C identifier naming the model (C++ namespace)
    std::string version;     // compiler version, for the header comment
};

struct Emitted {
    std::string text;
    int kernel_lines = 0; // statements in generated kernels (the paper's size measure)
    // C++ point code: the statements of the kernels the run time calls (a
    // curve point and the Newton iteration: position and first derivatives),
    // what the paper's "C#" column counts. kernel_lines also counts the
    // normal and the second derivatives, which the run time does not call.
    int newton_lines = 0;
    // C++ targets: per patch, the kernel lines emitted under it (0 for a
    // patch that calls another's kernels or a template's).
    std::vector<int> patch_lines;
};

Emitted emit_glsl(const EmitContext& cx, Stage stage);
Emitted emit_hlsl(const EmitContext& cx, Stage stage);
Emitted emit_cpp(const EmitContext& cx);
Emitted emit_cpp_interval(const EmitContext& cx);

// The "generated, do not edit" header every output starts with.
std::string generated_banner(const EmitContext& cx, const char* comment, const char* what);

// A C++ identifier from a file stem ("wheel-0" -> "wheel_0").
std::string cpp_identifier(const std::string& s);

// Width of each attribute named in plan.attributes (the widest use).
std::vector<int> attribute_widths(const EmitContext& cx);

} // namespace shapes::back
