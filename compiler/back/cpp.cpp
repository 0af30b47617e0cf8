// C++ point backend: one self-contained header (standard library only) that a
// host application includes to evaluate the model in double precision:
// per-patch position, first derivatives and normal; second derivatives and
// the CSG pair functions F, its Jacobian and second derivatives only when the
// scene has CSG operations; and descriptor tables (patches, solids, CSG trees,
// objects, pairs) so that generic code (the bake, the run-time Newton
// evaluator) can walk the model.
//
// Every kernel is `static inline`: a translation unit built with other
// floating-point flags (the bake's -frounding-math) gets its own copy instead
// of the linker silently merging the two.
#include "backends.hpp"
#include "cpp_common.hpp"

namespace shapes::back {

namespace {

const char* csg_op_name(ir::CsgOp op) {
    switch (op) {
    case ir::CsgOp::Leaf:
        return "Leaf";
    case ir::CsgOp::Union:
        return "Union";
    case ir::CsgOp::Intersection:
        return "Intersection";
    case ir::CsgOp::Difference:
        return "Difference";
    }
    return "Leaf";
}

void emit_tables(std::ostringstream& os, const EmitContext& cx) {
    const bool csg = !cx.plan.pairs.empty();
    os << "\nstruct PatchInfo {\n"
          "    const char* name;\n"
          "    double u_lo, u_hi, v_lo, v_hi;\n"
          "    bool u_periodic, v_periodic, flip;\n"
          "    void (*eval)(double, double, double*);\n"
          "    void (*d1)(double, double, double*, double*);\n"
          "    void (*normal)(double, double, double*);\n";
    if (csg)
        os << "    void (*d2)(double, double, double*, double*, double*); // null outside CSG\n";
    os << "};\n";
    os << "static constexpr PatchInfo patches[] = {\n";
    for (const ir::PatchPlan& pp : cx.plan.patches) {
        const ir::Patch& p = cx.scene.patches[pp.patch];
        const std::string& k = cx.scene.patches[pp.kernel].name; // the shared kernels
        os << "    {\"" << p.name << "\", " << double_literal(p.u.lo) << ", "
           << double_literal(p.u.hi) << ", " << double_literal(p.v.lo) << ", "
           << double_literal(p.v.hi) << ", " << (p.u.periodic ? "true" : "false") << ", "
           << (p.v.periodic ? "true" : "false") << ", " << (p.flip ? "true" : "false") << ", " << k
           << "_eval, " << k << "_d1, " << k << "_normal";
        if (csg) os << ", " << (pp.in_pair ? k + "_d2" : std::string("nullptr"));
        os << "},\n";
    }
    os << "};\n";
    os << "static constexpr int patch_count = " << cx.plan.patches.size() << ";\n";

    os << "\n// Solids: ranges into solid_patches.\n";
    os << "static constexpr int solid_patches[] = {";
    std::vector<std::pair<int, int>> ranges;
    int at = 0;
    for (const ir::Solid& s : cx.scene.solids) {
        ranges.push_back({at, static_cast<int>(s.patches.size())});
        for (int p : s.patches) os << (at++ ? ", " : "") << p;
    }
    if (at == 0) os << "-1";
    os << "};\n";
    os << "struct SolidInfo {\n    int first, count;\n};\n";
    os << "static constexpr SolidInfo solids[] = {";
    for (size_t i = 0; i < ranges.size(); ++i)
        os << (i ? ", " : "") << "{" << ranges[i].first << ", " << ranges[i].second << "}";
    if (ranges.empty()) os << "{0, 0}";
    os << "};\n";
    os << "\nenum class CsgOp { Leaf, Union, Intersection, Difference };\n"
          "struct CsgNode {\n    CsgOp op;\n    int solid, left, right;\n};\n";
    os << "static constexpr CsgNode csg_nodes[] = {\n";
    for (const ir::CsgNode& c : cx.scene.csg)
        os << "    {CsgOp::" << csg_op_name(c.op) << ", " << c.solid << ", " << c.left << ", "
           << c.right << "},\n";
    if (cx.scene.csg.empty()) os << "    {CsgOp::Leaf, -1, -1, -1},\n";
    os << "};\n";
    os << "struct ObjectInfo {\n    const char* name;\n    int root;\n};\n";
    os << "static constexpr ObjectInfo objects[] = {\n";
    for (const ir::Object& o : cx.scene.objects)
        os << "    {\"" << o.name << "\", " << o.root << "},\n";
    if (cx.scene.objects.empty()) os << "    {\"\", -1},\n";
    os << "};\n";
    os << "static constexpr int object_count = " << cx.scene.objects.size() << ";\n";
}

} // namespace

Emitted emit_cpp(const EmitContext& cx) {
    static const Dialect dialect{
        "double", "const double", double_literal, math_names("std::", "atan2"), false, {}};
    std::ostringstream os;
    Emitted e;
    os << generated_banner(cx, "//", "C++ point code");
    os << "// Self-contained: needs only the C++ standard library.\n"
          "#pragma once\n\n#include <cmath>\n\n";
    os << "namespace shapes_gen::" << cx.module << " {\n";
    CppFlavour fl{&dialect, "double", "", [](int j) { return "k[" + std::to_string(j) + "]"; }};
    for (const ir::PatchPlan& pp : cx.plan.patches)
        if (pp.kernel == pp.patch)
            e.kernel_lines += emit_cpp_patch(os, cx, pp, fl, true, &e.newton_lines);
    emit_tables(os, cx);
    emit_cpp_pairs(os, cx, fl);
    os << "\n} // namespace shapes_gen::" << cx.module << "\n";
    e.text = os.str();
    return e;
}

} // namespace shapes::back
