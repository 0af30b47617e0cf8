// What the two C++ backends (double point code and interval code) share: the
// per-patch kernels (position, first and second derivatives, normal) written
// over a scalar type, and the CSG pair functions F(u0,u1,u2,u3) =
// f_a(u0,u1) - f_b(u2,u3), its 3x4 Jacobian and its second derivatives.
#pragma once

#include "backends.hpp"
#include "c_like.hpp"

#include <functional>
#include <sstream>
#include <string>

namespace shapes::back {

struct CppFlavour {
    const Dialect* dialect;
    std::string param;  // parameter type of a scalar input: "double", "const Interval&"
    std::string prefix; // statements opening every public kernel (e.g. a rounding guard)
    // The expression for template parameter j read from `const double* k`.
    std::function<std::string(int)> param_ref;
    // The first derivatives in one kernel with the position, <name>_ed1(u, v,
    // P, Pu, Pv), instead of <name>_d1: they share most of their work (the
    // interval code's centred forms above all), and the pair Jacobian always
    // wants both.
    bool fused_d1 = false;
    // Written before the position and first-derivative kernels (and their
    // template wrappers), the ones the run-time Newton iteration calls: the
    // point code asks for [[gnu::always_inline]] there, so that they inline
    // into the batch's lane loop, which vectorises only then
    // (shapes/newton.hpp).
    std::string newton_attr = {};
};

// Kernels of one patch: <name>_eval, <name>_d1, <name>_normal (point code
// only) and, when the plan asks for them, <name>_d2. Returns statement count.
// Returns the kernel statements emitted; adds those of the position and first
// derivative kernels to *newton_lines when given.
int emit_cpp_patch(std::ostringstream& os, const EmitContext& cx, const ir::PatchPlan& pp,
                   const CppFlavour& fl, bool with_normal, int* newton_lines = nullptr);

// The point code's pair table and pair_F, pair_FJ, pair_D2 (by pair index)
// when the scene has CSG pairs. Needs the `patches` table to be emitted
// before it.
void emit_cpp_pairs(std::ostringstream& os, const EmitContext& cx, const CppFlavour& fl);

} // namespace shapes::back
