// What the GLSL and HLSL backends share: the per-patch surface kernel (domain
// point in; position, normal and attributes out) and the interface layout.
// Both vertex shaders take the per-vertex barycentric coordinate `bary` of the
// instance mesh and the per-instance domain sampling triangle (p0, p1, p2)
// (paper section 5.2), and a per-instance patch index only when the object
// has more than one patch.
#pragma once

#include "backends.hpp"
#include "c_like.hpp"

#include <sstream>
#include <string>
#include <vector>

namespace shapes::back {

struct ShaderSyntax {
    const Dialect* dialect;
    std::string vec2, vec3; // type names
    std::string out_kw;     // "out"
    std::string zero3;      // a zero vec3 expression
};

// Emits `void patch_<name>(<vec2> d, out <vec3> P, out <vec3> N, out ... a_k)`
// for every patch. Returns the kernel statement count.
int emit_patch_functions(std::ostringstream& os, const EmitContext& cx, const ShaderSyntax& syn,
                         const std::vector<int>& widths);

// The body of main's dispatch on the patch index: one call per distinct
// kernel and seam (the periodic parameters' domains, which patches sharing a
// kernel need not share), with the periodic parameters of d through
// shapes_seam, chosen by a binary search on the index over runs of
// consecutive patches with the same call (not a switch: see the .cpp).
// `index` is the expression holding the patch index; `args` the arguments
// after d, P, N; `vec2` the language's two-vector type.
void emit_patch_dispatch(std::ostringstream& os, const EmitContext& cx, const std::string& index,
                         const std::string& args, const std::string& vec2);
// shapes_seam(x, lo, hi), where a patch has a periodic parameter (the
// dispatch calls it).
void emit_seam_helper(std::ostringstream& os, const EmitContext& cx);

// The GLSL type name for a width 1..3 ("float", "vec2", "vec3"), or HLSL's.
std::string glsl_type(int width);
std::string hlsl_type(int width);

} // namespace shapes::back
