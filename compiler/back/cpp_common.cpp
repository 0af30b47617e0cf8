// Shared C++ kernel emission. See cpp_common.hpp.
#include "cpp_common.hpp"

#include <cctype>
#include <map>
#include <set>

namespace shapes::back {

std::string cpp_identifier(const std::string& s) {
    // C++ keywords and alternative tokens; generated names never use them.
    static const std::set<std::string> keywords{"alignas",       "alignof",     "and",
                                                "and_eq",        "asm",         "auto",
                                                "bitand",        "bitor",       "bool",
                                                "break",         "case",        "catch",
                                                "char",          "char8_t",     "char16_t",
                                                "char32_t",      "class",       "compl",
                                                "concept",       "const",       "consteval",
                                                "constexpr",     "constinit",   "const_cast",
                                                "continue",      "co_await",    "co_return",
                                                "co_yield",      "decltype",    "default",
                                                "delete",        "do",          "double",
                                                "dynamic_cast",  "else",        "enum",
                                                "explicit",      "export",      "extern",
                                                "false",         "float",       "for",
                                                "friend",        "goto",        "if",
                                                "inline",        "int",         "long",
                                                "mutable",       "namespace",   "new",
                                                "noexcept",      "not",         "not_eq",
                                                "nullptr",       "operator",    "or",
                                                "or_eq",         "private",     "protected",
                                                "public",        "register",    "reinterpret_cast",
                                                "requires",      "return",      "short",
                                                "signed",        "sizeof",      "static",
                                                "static_assert", "static_cast", "struct",
                                                "switch",        "template",    "this",
                                                "thread_local",  "throw",       "true",
                                                "try",           "typedef",     "typeid",
                                                "typename",      "union",       "unsigned",
                                                "using",         "virtual",     "void",
                                                "volatile",      "wchar_t",     "while",
                                                "xor",           "xor_eq",      "std",
                                                "shapes"};
    std::string out;
    for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    // Names reserved to the implementation: leading digit, _X..., or a double underscore.
    if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0])) || out[0] == '_' ||
        out.find("__") != std::string::npos)
        out = "m_" + out;
    while (out.find("__") != std::string::npos) out.replace(out.find("__"), 2, "_");
    if (keywords.count(out)) out += "_";
    return out;
}

namespace {

void add3(std::vector<KernelOutput>& outs, const std::string& name, const ir::Vec3& v) {
    for (int k = 0; k < 3; ++k) outs.push_back({name + "[" + std::to_string(k) + "]", v[k]});
}

// One kernel function. With `params`, the template's varying constants are
// read from `k`.
int kernel(std::ostringstream& os, const EmitContext& cx, const CppFlavour& fl,
           const std::string& attr, const std::string& signature,
           const std::vector<KernelOutput>& outs, const std::map<ir::NodeId, std::string>& params) {
    os << attr << "static inline void " << signature << " {\n" << fl.prefix;
    KernelEmitter em(cx.scene.graph, *fl.dialect);
    em.set_params(params);
    int lines = em.emit(os, {"u", "v"}, outs, 4);
    os << "}\n";
    return lines;
}

struct KernelSig {
    std::string name;   // suffix: "_eval"
    std::string params; // output parameters after (u, v)
    std::string args;   // their names, for forwarding
};

std::vector<KernelSig> signatures(const ir::PatchPlan& pp, const std::string& T, bool with_normal,
                                  bool fused_d1) {
    std::vector<KernelSig> sigs{{"_eval", T + " P[3]", "P"}};
    if (fused_d1)
        sigs.push_back({"_ed1", T + " P[3], " + T + " Pu[3], " + T + " Pv[3]", "P, Pu, Pv"});
    else
        sigs.push_back({"_d1", T + " Pu[3], " + T + " Pv[3]", "Pu, Pv"});
    if (with_normal) sigs.push_back({"_normal", T + " N[3]", "N"});
    if (pp.second)
        sigs.push_back({"_d2", T + " Puu[3], " + T + " Puv[3], " + T + " Pvv[3]", "Puu, Puv, Pvv"});
    return sigs;
}

std::vector<KernelOutput> outputs_of(const ir::PatchPlan& pp, const std::string& which) {
    std::vector<KernelOutput> outs;
    if (which == "_eval" || which == "_ed1") add3(outs, "P", pp.position);
    if (which == "_d1" || which == "_ed1") {
        add3(outs, "Pu", pp.du);
        add3(outs, "Pv", pp.dv);
    }
    if (which == "_normal") add3(outs, "N", pp.normal);
    if (which == "_d2") {
        add3(outs, "Puu", pp.duu);
        add3(outs, "Puv", pp.duv);
        add3(outs, "Pvv", pp.dvv);
    }
    return outs;
}

} // namespace

int emit_cpp_patch(std::ostringstream& os, const EmitContext& cx, const ir::PatchPlan& pp,
                   const CppFlavour& fl, bool with_normal, int* newton_lines) {
    const ir::Patch& patch = cx.scene.patches[pp.patch];
    const std::string& T = fl.dialect->scalar;
    // A kernel may not read both parameters (a cap is flat in one of them).
    const std::string uv =
        "[[maybe_unused]] " + fl.param + " u, [[maybe_unused]] " + fl.param + " v";
    int lines = 0;
    os << "\n// patch " << patch.name << ": " << patch.u.name << " in ["
       << double_literal(patch.u.lo) << ", " << double_literal(patch.u.hi) << "]"
       << (patch.u.periodic ? " periodic" : "") << ", " << patch.v.name << " in ["
       << double_literal(patch.v.lo) << ", " << double_literal(patch.v.hi) << "]"
       << (patch.v.periodic ? " periodic" : "") << "\n";
    const std::vector<KernelSig> sigs = signatures(pp, T, with_normal, fl.fused_d1);
    auto newton = [](const KernelSig& sig) { return sig.name != "_normal" && sig.name != "_d2"; };
    auto attr = [&](const KernelSig& sig) { return newton(sig) ? fl.newton_attr : std::string(); };
    auto count = [&](const KernelSig& sig, int n) {
        lines += n;
        if (newton_lines && newton(sig)) *newton_lines += n;
    };
    if (pp.tmpl < 0) {
        for (const KernelSig& sig : sigs)
            count(sig, kernel(os, cx, fl, attr(sig),
                              patch.name + sig.name + "(" + uv + ", " + sig.params + ")",
                              outputs_of(pp, sig.name), {}));
        return lines;
    }
    const ir::KernelTemplate& t = cx.plan.templates[pp.tmpl];
    const std::string shape = "shape" + std::to_string(pp.tmpl);
    if (pp.slot == 0) {
        os << "// shape" << pp.tmpl << ": the kernels of " << t.members.size()
           << " patches that differ only in the constants k[0.." << t.params.size() << ")\n";
        std::map<ir::NodeId, std::string> params;
        for (size_t j = 0; j < t.params.size(); ++j)
            params[t.params[j]] = fl.param_ref(static_cast<int>(j));
        for (const KernelSig& sig : sigs)
            count(sig, kernel(os, cx, fl, attr(sig),
                              shape + sig.name + "(" + uv + ", " + sig.params +
                                  ", [[maybe_unused]] const double* k)",
                              outputs_of(pp, sig.name), params));
    }
    os << "static constexpr double " << patch.name << "_k[] = {";
    for (size_t j = 0; j < t.params.size(); ++j)
        os << (j ? ", " : "") << double_literal(t.values[pp.slot][j]);
    os << "};\n";
    for (const KernelSig& sig : sigs)
        os << attr(sig) << "static inline void " << patch.name << sig.name << "(" << uv << ", "
           << sig.params << ") { " << shape << sig.name << "(u, v, " << sig.args << ", "
           << patch.name << "_k); }\n";
    return lines;
}

void emit_cpp_pairs(std::ostringstream& os, const EmitContext& cx, const CppFlavour& fl) {
    if (cx.plan.pairs.empty()) return;
    const std::string& T = fl.dialect->scalar;
    os << "\n// CSG pairs: patch a of the left operand against patch b of the right one.\n"
          "struct PairInfo {\n"
          "    int object, csg, a, b;\n"
          "};\n"
          "static constexpr PairInfo pairs[] = {\n";
    for (const ir::CsgPair& pr : cx.plan.pairs)
        os << "    {" << pr.object << ", " << pr.csg << ", " << pr.a << ", " << pr.b << "}, // "
           << cx.scene.patches[pr.a].name << " x " << cx.scene.patches[pr.b].name << "\n";
    os << "};\nstatic constexpr int pair_count = " << cx.plan.pairs.size() << ";\n";
    // One function of each kind serves every pair through the tables: the
    // per-pair code is the patches' kernels, which pairs share.
    os << "\n// F(u) = f_a(u0, u1) - f_b(u2, u3) for pair k.\n";
    os << "static inline void pair_F(int k, const " << T << " u[4], " << T << " F[3]) {\n"
       << fl.prefix << "    " << T << " A[3], B[3];\n"
       << "    patches[pairs[k].a].eval(u[0], u[1], A);\n"
       << "    patches[pairs[k].b].eval(u[2], u[3], B);\n"
       << "    for (int i = 0; i < 3; ++i) F[i] = A[i] - B[i];\n}\n";
    os << "// F and its Jacobian: J[i] = (dF_i/du0, dF_i/du1, dF_i/du2, dF_i/du3).\n";
    os << "static inline void pair_FJ(int k, const " << T << " u[4], " << T << " F[3], " << T
       << " J[3][4]) {\n"
       << fl.prefix << "    " << T << " A[3], B[3], Au[3], Av[3], Bu[3], Bv[3];\n"
       << "    const auto& a = patches[pairs[k].a];\n"
       << "    const auto& b = patches[pairs[k].b];\n"
       << "    a.eval(u[0], u[1], A);\n"
       << "    a.d1(u[0], u[1], Au, Av);\n"
       << "    b.eval(u[2], u[3], B);\n"
       << "    b.d1(u[2], u[3], Bu, Bv);\n";
    os << "    for (int i = 0; i < 3; ++i) {\n"
       << "        F[i] = A[i] - B[i];\n"
       << "        J[i][0] = Au[i];\n"
       << "        J[i][1] = Av[i];\n"
       << "        J[i][2] = -Bu[i];\n"
       << "        J[i][3] = -Bv[i];\n"
       << "    }\n}\n";
    os << "// H[i][j][l] = d2F_i / du_j du_l; the blocks mixing the two surfaces are zero.\n";
    os << "static inline void pair_D2(int k, const " << T << " u[4], " << T << " H[3][4][4]) {\n"
       << fl.prefix << "    " << T << " Auu[3], Auv[3], Avv[3], Buu[3], Buv[3], Bvv[3];\n"
       << "    patches[pairs[k].a].d2(u[0], u[1], Auu, Auv, Avv);\n"
       << "    patches[pairs[k].b].d2(u[2], u[3], Buu, Buv, Bvv);\n"
       << "    for (int i = 0; i < 3; ++i) {\n"
       << "        for (int j = 0; j < 4; ++j)\n"
       << "            for (int l = 0; l < 4; ++l) H[i][j][l] = " << T << "(0.0);\n"
       << "        H[i][0][0] = Auu[i];\n"
       << "        H[i][0][1] = H[i][1][0] = Auv[i];\n"
       << "        H[i][1][1] = Avv[i];\n"
       << "        H[i][2][2] = -Buu[i];\n"
       << "        H[i][2][3] = H[i][3][2] = -Buv[i];\n"
       << "        H[i][3][3] = -Bvv[i];\n"
       << "    }\n}\n";
}

} // namespace shapes::back
