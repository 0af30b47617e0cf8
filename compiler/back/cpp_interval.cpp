// C++ interval backend: the same kernels as the point code over
// shapes::Interval boxes, for the offline bake. Only what the bake needs is
// emitted: the patches that take part in a CSG operation (position, first and
// second derivatives) and their table. A scene without CSG gets a header that
// says so and defines nothing.
//
// Soundness rests on runtime/include/shapes/interval.hpp (outward rounding)
// and on building the including translation unit with -frounding-math
// -ffp-contract=off and never -ffast-math. Every kernel opens a RoundingGuard,
// so callers need not.
#include "backends.hpp"
#include "cpp_common.hpp"

namespace shapes::back {

namespace {

std::string interval_literal(double v) {
    return "Interval(" + double_literal(v) + ")";
}

} // namespace

Emitted emit_cpp_interval(const EmitContext& cx) {
    static const Dialect dialect{
        "Interval", "const Interval", interval_literal, math_names("shapes::", "atan2"), true,
        {},         "shapes::Poly"};
    std::ostringstream os;
    Emitted e;
    e.patch_lines.assign(cx.plan.patches.size(), 0);
    os << generated_banner(cx, "//", "C++ interval code");
    os << "#pragma once\n";
    if (cx.plan.pairs.empty()) {
        os << "// The scene has no CSG operation, so the bake has nothing to certify:\n"
              "// no interval code is emitted.\n";
        e.text = os.str();
        return e;
    }
    os << "// Build the including translation unit with -frounding-math -ffp-contract=off.\n\n"
          "#include <shapes/interval.hpp>\n"
          "#include <shapes/poly.hpp>\n\n";
    os << "namespace shapes_gen::" << cx.module
       << "::iv {\n\nusing shapes::Interval;\nusing shapes::range;\n";
    CppFlavour fl{&dialect, "const Interval&", "    shapes::RoundingGuard rounding;\n",
                  [](int j) { return "Interval(k[" + std::to_string(j) + "])"; }};
    fl.fused_d1 = true;
    for (const ir::PatchPlan& pp : cx.plan.patches)
        if (pp.kernel == pp.patch && pp.second)
            e.kernel_lines += e.patch_lines[size_t(pp.patch)] =
                emit_cpp_patch(os, cx, pp, fl, false);
    os << "\n// Indexed like the point code's patches; null for patches outside every CSG\n"
          "// operation, which have no interval kernels.\n"
          "struct PatchInfo {\n"
          "    const char* name;\n"
          "    void (*eval)(const Interval&, const Interval&, Interval*);\n"
          "    void (*ed1)(const Interval&, const Interval&, Interval*, Interval*, Interval*);\n"
          "    void (*d2)(const Interval&, const Interval&, Interval*, Interval*, Interval*);\n"
          "};\n"
          "static constexpr PatchInfo patches[] = {\n";
    for (const ir::PatchPlan& pp : cx.plan.patches) {
        const std::string& n = cx.scene.patches[pp.patch].name;
        const std::string& k = cx.scene.patches[pp.kernel].name; // the shared kernels
        if (pp.in_pair)
            os << "    {\"" << n << "\", " << k << "_eval, " << k << "_ed1, " << k << "_d2},\n";
        else
            os << "    {\"" << n << "\", nullptr, nullptr, nullptr},\n";
    }
    os << "};\nstatic constexpr int patch_count = " << cx.plan.patches.size() << ";\n";
    // No pair table or pair functions: the bake builds them from the patch
    // kernels (bake::Kernels, runtime/bake/kernels.cpp) and the point code's
    // pairs[] table.
    os << "\n} // namespace shapes_gen::" << cx.module << "::iv\n";
    e.text = os.str();
    return e;
}

} // namespace shapes::back
