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

#include <set>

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

// sin and cos of the point code. glibc's are scalar calls the compiler cannot
// vectorise, and they were three quarters of a Newton step's time
// (bench/curve/README.md); these are inline, branch-free and share one
// argument reduction, so the batch's lane loop vectorises in any build and
// sin(x) and cos(x) of one angle cost one reduction. Both paths of the run
// time (one point, a batch) run these same operations, so they agree bit for
// bit. Reduction: k = x 2/pi rounded to an integer by adding 1.5 * 2^52,
// r = x - k pi/2 with pi/2 in four parts; then near-minimax polynomials of
// sin and cos on |r| <= pi/4 and the quadrant k mod 4 (details in the
// emitted code). Measured against MPFR (tests/behaviour): at most 2.15 ulp
// over |x| <= 2^30, the test allows 2.5; glibc's are 0.5, libmvec's 4.
// Beyond |x| = 2^30 (1.07e9 radians) the reduction is not exact and the
// result is NaN, never a wrong value. Like glibc's, it assumes the default
// rounding mode (the bake's interval code never calls it).
const char* const kSinCos = R"(
// sin and cos, branch-free and inline so that loops over points vectorise;
// within 2.5 ulp of the exact value for |x| <= 2^30, NaN beyond.
namespace detail {
[[gnu::always_inline]] static inline std::uint64_t bits(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}
[[gnu::always_inline]] static inline double from_bits(std::uint64_t b) {
    double x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}
// a where m is all ones, b where it is zero.
[[gnu::always_inline]] static inline double select(std::uint64_t m, double a, double b) {
    return from_bits((bits(a) & m) | (bits(b) & ~m));
}
[[gnu::always_inline]] static inline void sincos(double x, double& sin_x, double& cos_x) {
    // k = x 2/pi rounded to an integer; its low bits are those of t's significand.
    const double t = x * 0x1.45f306dc9c883p-1 + 0x1.8p52;
    const double k = t - 0x1.8p52;
    const std::uint64_t q = bits(t);
    // r = x - k pi/2 with pi/2 = 0x1.921fb4p+0 + 0x1.4442d0p-24 + 0x1.846988p-48 +
    // 0x1.8cc51701b839ap-72: the first three parts have 23 bits, so k times each is
    // exact for |k| < 2^30, and the subtractions are exact where r is small next
    // to the part taken off (near multiples of pi/2, where accuracy is hardest).
    // Elsewhere each rounds by up to half an ulp of r; keeping those errors
    // (TwoSum) would give 0.87 ulp instead of 2.15 but cost 9-13% of the batch's
    // speed (bench/curve/README.md).
    const double r = (((x - k * 0x1.921fb4p+0) - k * 0x1.4442d0p-24) - k * 0x1.846988p-48) -
                     k * 0x1.8cc51701b839ap-72;
    const double z = r * r;
    // sin r = r + r z ps(z) and cos r = 1 - z/2 + z^2 pc(z): near-minimax
    // polynomials (Chebyshev fits on z <= 1.02 (pi/4)^2, errors 2e-17 and 1e-18).
    const double ps = -0x1.5555555555555p-3 + z * (0x1.1111111110b23p-7 + z * (-0x1.a01a019e623afp-13 +
        z * (0x1.71de376b9c575p-19 + z * (-0x1.ae5fdeb852566p-26 + z * 0x1.5dfb4dfaf15abp-33))));
    const double pc = 0x1.5555555555555p-5 + z * (-0x1.6c16c16c1691fp-10 + z * (0x1.a01a019f3df42p-16 +
        z * (-0x1.27e4fa025e03dp-22 + z * (0x1.1eeb52bea9072p-29 + z * -0x1.906dd38cb66a1p-37))));
    // sin r keeps the sign of r (and of r = -0); cos r = 1 - z/2 + z^2 pc, with
    // the rounding error of 1 - z/2 added back.
    const double sr = std::copysign(r + r * z * ps, r);
    const double hz = 0.5 * z, w = 1.0 - hz;
    const double cr = w + (((1.0 - w) - hz) + z * z * pc);
    // Quadrant q: sin x = sin r, cos r, -sin r, -cos r and cos x = cos r, -sin r, -cos r, sin r.
    const std::uint64_t odd = 0 - (q & 1);
    const double sx = from_bits(bits(select(odd, cr, sr)) ^ ((q & 2) << 62));
    const double cx = from_bits(bits(select(odd, sr, cr)) ^ (((q + 1) & 2) << 62));
    const std::uint64_t exact = 0 - std::uint64_t(std::fabs(x) <= 0x1p30); // NaN, infinities: 0
    sin_x = select(exact, sx, std::numeric_limits<double>::quiet_NaN());
    cos_x = select(exact, cx, std::numeric_limits<double>::quiet_NaN());
}
[[gnu::always_inline]] static inline double sin(double x) {
    double s, c;
    sincos(x, s, c);
    return s;
}
[[gnu::always_inline]] static inline double cos(double x) {
    double s, c;
    sincos(x, s, c);
    return c;
}
} // namespace detail
)";

} // namespace

Emitted emit_cpp(const EmitContext& cx) {
    // sin and cos are the module's own (kSinCos), emitted only when a kernel uses them.
    std::set<ir::Op> used;
    const auto std_names = math_names("std::", "atan2");
    const Dialect dialect{"double",
                          "const double",
                          double_literal,
                          [&](ir::Op op) {
                              used.insert(op);
                              if (op == ir::Op::Sin) return std::string("detail::sin");
                              if (op == ir::Op::Cos) return std::string("detail::cos");
                              return std_names(op);
                          },
                          false,
                          {}};
    std::ostringstream body;
    Emitted e;
    e.patch_lines.assign(cx.plan.patches.size(), 0);
    CppFlavour fl{&dialect, "double", "", [](int j) { return "k[" + std::to_string(j) + "]"; }};
    fl.newton_attr = "[[gnu::always_inline]] ";
    for (const ir::PatchPlan& pp : cx.plan.patches)
        if (pp.kernel == pp.patch)
            e.kernel_lines += e.patch_lines[size_t(pp.patch)] =
                emit_cpp_patch(body, cx, pp, fl, true, &e.newton_lines);
    emit_tables(body, cx);
    emit_cpp_pairs(body, cx, fl);
    const bool trig = used.count(ir::Op::Sin) || used.count(ir::Op::Cos);
    std::ostringstream os;
    os << generated_banner(cx, "//", "C++ point code");
    os << "// Self-contained: needs only the C++ standard library.\n"
          "#pragma once\n\n";
    os << "#include <cmath>\n";
    if (trig) os << "#include <cstdint>\n#include <cstring>\n#include <limits>\n";
    // Under Clang no FP contraction in the kernels, whatever the build says:
    // the run time's batch versions must round as its scalar path does
    // (shapes/curve_eval.hpp). GCC has no such pragma.
    os << "\n#if defined(__clang__)\n#pragma float_control(push)\n"
          "#pragma clang fp contract(off)\n#endif\n";
    os << "namespace shapes_gen::" << cx.module << " {\n";
    if (trig) os << kSinCos;
    os << body.str();
    os << "\n} // namespace shapes_gen::" << cx.module << "\n";
    os << "#if defined(__clang__)\n#pragma float_control(pop)\n#endif\n";
    e.text = os.str();
    return e;
}

} // namespace shapes::back
