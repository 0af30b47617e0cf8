// Plain Newton iteration on the curve equation of one CSG pair (paper section
// 4.1, eq. 10): with the parameterizing variable u_var held at c, the three
// dependent variables are updated by u_dep -= h, where
// D_{-u_var}F(u) h = F(u) is the 3x3 system of the Jacobian without u_var's
// column. Standard library only; no allocation.
//
// The generated code comes in as a PairKernel, a template parameter rather
// than a function pointer: the kernels shapesc emits are small inline
// functions, and only a template lets the compiler inline them into the
// iteration (one sincos per angle shared by F and J, and a vectorisable lane
// loop) instead of paying an indirect call per patch kernel.
// shapes/curve_eval.hpp adapts a generated module to this interface.
//
// Invariants and choices:
//  - The 3x3 solve is Cramer's rule with the adjugate (cramer3): branch-free,
//    so the lanes' step loop vectorises. The final accuracy of Newton is set
//    by how accurately F is evaluated, not by the solve: an error of
//    kappa * eps in h only slows the last step, for any condition number
//    kappa far below 1/eps. A singular or non-finite system gives inf or
//    NaN, which fails the residual test and is reported, never returned as a
//    point.
//  - Convergence is |F(u)|_2 <= tol (absolute, the caller scales it to the
//    model), tested on the F of the same evaluation that builds the step, so
//    a converged point's reported residual is the residual at the returned u.
//    At the iteration bound the last iterate is evaluated once more (the
//    final check) and reported NotConverged unless it passes.
//  - The scalar iteration (newton) and the lanes of newton_stream run the
//    same operations in the same order, so a batch returns the scalar
//    results bit for bit, in each of its instruction-set versions
//    (curve_eval.hpp). That holds as long as both are compiled with the same
//    floating-point flags and math: no -ffast-math, and FP contraction the
//    same on both, so -ffp-contract=off where the build's own target has
//    FMA (the batch versions switch it off themselves; the generated point
//    code's sin and cos are its own, the same everywhere). The difference is
//    not an ulp: a different rounding of F can move the stop by a step, so
//    the two results differ by up to the tolerance (measured, x86-64-v4 with
//    contraction: 3% of the sphere points, up to 111 ulp apart, |F| <= tol
//    for both).
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>

// No FP contraction in this code under Clang, whatever the build says
// (newton.hpp: the scalar and batch paths must round alike); GCC has no
// such pragma: see the batch versions' gnu::optimize in curve_eval.hpp.
#if defined(__clang__)
#pragma float_control(push)
#pragma clang fp contract(off)
#endif
namespace shapes::curve {

// The generated pair code for CSG pair `pair` (the `pairs[]` table index):
//   fj(pair, u, F, J): F(u) = f_a(u0, u1) - f_b(u2, u3) and its Jacobian,
//                      J[i][j] = dF_i/du_j (the generated pair_FJ);
//   point(pair, u, P): f_a(u0, u1), the 3D curve point (model units).
// A kernel may also offer fj_point(pair, u, F, J, P), fj and point in one
// call: f_a is computed for F anyway, so the iteration then gets the point of
// its last evaluation for free instead of evaluating f_a once more (one of
// the ten or so patch evaluations a point takes). Both must give the same
// bits as point().
template <class K>
concept PairKernel = requires(const K& kernel, uint32_t pair, const double* u, double* F,
                              double (*J)[4], double* P) {
    kernel.fj(pair, u, F, J);
    kernel.point(pair, u, P);
};

template <class K>
concept PairPointKernel = PairKernel<K> && requires(const K& kernel, uint32_t pair, const double* u,
                                                    double* F, double (*J)[4], double* P) {
    kernel.fj_point(pair, u, F, J, P);
};

enum class Status : uint8_t {
    Converged,    // |F| <= tol within the iteration bound
    NotConverged, // the bound was reached (or the iteration left the finite numbers)
    OutOfRange,   // c is not in the parameterization region (or NaN): nothing was run
};

// The instruction sets the batch (shapes/curve_eval.hpp) is compiled for,
// each at least the build's own. Auto takes the best the processor has.
// Avx2 and Avx512 exist on x86-64 with GCC or Clang; elsewhere, and where
// the processor lacks them, a request falls back to the best there is below
// it.
enum class BatchIsa : uint8_t {
    Auto,
    Baseline, // the build's own flags
    Avx2,     // + AVX2 (no FMA: contraction would change the results' bits)
    Avx512,   // + AVX-512 F, DQ, VL, BW
};

struct NewtonOptions {
    // Stop when |F|_2 <= tol * CurveSet::scale: relative to the model's size
    // (but never below what F's rounding allows: absolute_tolerance in
    // curve_eval.hpp). 1e-14 and not 1e-12: |F| <= tol only bounds the error
    // in u by tol * |D_{-u_var}F^-1|, 3 to 20 on the test curves, and points
    // must be right to 1e-12; the tighter test costs 0.1-0.2 steps per point
    // (quadratic convergence: the step that reaches 1e-12 mostly reaches 1e-14).
    double tol = 1e-14;
    // Newton steps at most. Certified regions converge quadratically in 3-5;
    // reaching this bound on one is a bake bug and is reported as NotConverged.
    uint32_t max_iterations = 12;
    // evaluate_batch only: the vector instructions its lanes run on
    // (curve_eval.hpp); the scalar iteration ignores it.
    BatchIsa isa = BatchIsa::Auto;
};

// One evaluated curve point.
struct CurvePoint {
    std::array<double, 4> u{}; // (u0, u1, u2, u3); u[var] is the parameter value
    std::array<double, 3> p{}; // f_a(u0, u1), model units
    double residual = 0;       // |F(u)|_2 at the returned u, model units
    uint32_t iterations = 0;   // Newton steps taken
    Status status = Status::NotConverged;
};

// The dependent variables of parameterizing variable Var, ascending (as
// ParamRegion::dependent() and ConvergenceRegion::start).
template <int Var> inline constexpr int dep0 = Var == 0 ? 1 : 0;
template <int Var> inline constexpr int dep1 = Var <= 1 ? 2 : 1;
template <int Var> inline constexpr int dep2 = Var <= 2 ? 3 : 2;

// Solves A h = f for A = [a00 a01 a02; a10 a11 a12; a20 a21 a22] by Cramer's
// rule: h = adj(A) f / det(A). Singular A gives inf or NaN in h.
[[gnu::always_inline]] inline void cramer3(double a00, double a01, double a02, double a10,
                                           double a11, double a12, double a20, double a21,
                                           double a22, double f0, double f1, double f2, double& h0,
                                           double& h1, double& h2) {
    // Cofactors of the first row, then the determinant along it.
    const double c00 = a11 * a22 - a12 * a21;
    const double c01 = a12 * a20 - a10 * a22;
    const double c02 = a10 * a21 - a11 * a20;
    const double inv_det = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02);
    // h_i = (sum_j C_ji f_j) / det, C the cofactor matrix.
    h0 = (c00 * f0 + (a02 * a21 - a01 * a22) * f1 + (a01 * a12 - a02 * a11) * f2) * inv_det;
    h1 = (c01 * f0 + (a00 * a22 - a02 * a20) * f1 + (a02 * a10 - a00 * a12) * f2) * inv_det;
    h2 = (c02 * f0 + (a01 * a20 - a00 * a21) * f1 + (a00 * a11 - a01 * a10) * f2) * inv_det;
}

// |F|^2 in the order both paths use.
[[gnu::always_inline]] inline double norm2(double f0, double f1, double f2) {
    return f0 * f0 + f1 * f1 + f2 * f2;
}

namespace detail {

// One evaluation; P is written only by a PairPointKernel.
template <PairKernel K>
[[gnu::always_inline]] inline void evaluate(const K& kernel, uint32_t pair, const double* u,
                                            double* F, double (*J)[4], double* P) {
    if constexpr (PairPointKernel<K>)
        kernel.fj_point(pair, u, F, J, P);
    else
        kernel.fj(pair, u, F, J);
}

template <int Var, PairKernel K>
CurvePoint newton_var(const K& kernel, uint32_t pair, double c, const std::array<double, 3>& start,
                      double tol, uint32_t max_iterations) {
    constexpr int d0 = dep0<Var>, d1 = dep1<Var>, d2 = dep2<Var>;
    CurvePoint r;
    double u[4];
    u[Var] = c;
    u[d0] = start[0];
    u[d1] = start[1];
    u[d2] = start[2];
    const double tol2 = tol * tol;
    double F[3], J[3][4], P[3], rr = 0;
    bool done = false;
    uint32_t it = 0;
    for (;; ++it) {
        evaluate(kernel, pair, u, F, J, P);
        rr = norm2(F[0], F[1], F[2]);
        done = rr <= tol2; // NaN: false
        if (done || it == max_iterations) break;
        double h0, h1, h2;
        cramer3(J[0][d0], J[0][d1], J[0][d2], J[1][d0], J[1][d1], J[1][d2], J[2][d0], J[2][d1],
                J[2][d2], F[0], F[1], F[2], h0, h1, h2);
        u[d0] = u[d0] - h0;
        u[d1] = u[d1] - h1;
        u[d2] = u[d2] - h2;
    }
    if constexpr (!PairPointKernel<K>) kernel.point(pair, u, P);
    for (int i = 0; i < 4; ++i) r.u[i] = u[i];
    for (int i = 0; i < 3; ++i) r.p[i] = P[i];
    r.residual = std::sqrt(rr);
    r.iterations = it;
    r.status = done ? Status::Converged : Status::NotConverged;
    return r;
}

} // namespace detail

// Newton from (u_var = c, u_dep = start) on pair `pair`, to |F|_2 <= tol
// (absolute) within max_iterations steps. Never returns OutOfRange.
template <PairKernel K>
CurvePoint newton(const K& kernel, uint32_t pair, uint8_t var, double c,
                  const std::array<double, 3>& start, double tol, uint32_t max_iterations) {
    switch (var) {
    case 0:
        return detail::newton_var<0>(kernel, pair, c, start, tol, max_iterations);
    case 1:
        return detail::newton_var<1>(kernel, pair, c, start, tol, max_iterations);
    case 2:
        return detail::newton_var<2>(kernel, pair, c, start, tol, max_iterations);
    default:
        return detail::newton_var<3>(kernel, pair, c, start, tol, max_iterations);
    }
}

// Many problems of one pair and one parameterizing variable Var, B at a time
// in lanes (structure of arrays: u[j][i] is variable j of lane i). Each round
// evaluates every lane in one loop (it vectorises only if the kernel inlines
// and its math has vector versions: bench/curve/README.md), then tests and
// steps every lane in one branch-free loop; a lane that has converged or
// used up its steps hands its result to `store` and takes the next problem
// from `load`. Lanes are refilled rather than run in lockstep until a whole
// block is done: that would evaluate every lane as often as the block's
// slowest one (measured on the test curves, blocks of 16: 9-11% more
// evaluations). A lane runs exactly the scalar iteration of newton(), so its
// result is the scalar one bit for bit.
//
//   load(j, u) -> bool: problem j's start, u[Var] = c and the dependents; false
//                       if it has none (load reports it; the lane takes j + 1);
//   store(j, u, p, residual2, iterations, converged): problem j's result.
//
// Every per-lane array has 8-byte elements, and lane states are 0 / -1
// masks combined with bit operations rather than `done ? a : b`: with 1-byte
// flags GCC 12 sees control flow in the step loop and leaves it scalar; this
// form vectorises on x86-64-v2 and up (plain SSE2 lacks the 64-bit mask
// operations GCC wants there and stays scalar, with the same results).
template <int B> struct NewtonLanes {
    double u[4][B];
    double p[3][B];
    double residual2[B];
    int64_t iterations[B];
    int64_t done[B]; // -1: |F| <= tol at the last evaluation
    int64_t stop[B]; // -1: done, or out of steps, or idle
    size_t job[B];   // the problem in the lane (if it holds one)
};

namespace detail {

// old where mask is all ones, new where it is zero.
[[gnu::always_inline]] inline double select(int64_t mask, double old_v, double new_v) {
    return std::bit_cast<double>((std::bit_cast<int64_t>(old_v) & mask) |
                                 (std::bit_cast<int64_t>(new_v) & ~mask));
}

} // namespace detail

// always_inline: evaluate_batch compiles it once per instruction set, into
// functions with their own target (curve_eval.hpp), and a call to one
// shared out-of-line copy would run the build's baseline code.
template <int Var, int B, PairKernel K, class Load, class Store>
[[gnu::always_inline]] inline void newton_stream(const K& kernel, uint32_t pair, size_t n,
                                                 double tol, uint32_t max_iterations, Load&& load,
                                                 Store&& store) {
    constexpr int d0 = dep0<Var>, d1 = dep1<Var>, d2 = dep2<Var>;
    static_assert(B >= 1 && B <= 64, "lanes are tracked in a 64-bit mask");
    const double tol2 = tol * tol;
    const int64_t max_it = int64_t(max_iterations);
    NewtonLanes<B> L;
    // F and the dependent columns of J, lane-major so the step loop reads
    // them with unit stride.
    double F[3][B], A[3][3][B];
    size_t next = 0;
    // Loads the next problem that has a start into lane i; false if none is
    // left. An idle lane keeps its last u (finite) and never steps.
    auto fill = [&](int i) {
        while (next < n) {
            const size_t j = next++;
            double u[4] = {0, 0, 0, 0};
            if (!load(j, u)) continue;
            for (int v = 0; v < 4; ++v) L.u[v][i] = u[v];
            L.iterations[i] = 0;
            L.job[i] = j;
            return true;
        }
        L.iterations[i] = max_it;
        return false;
    };
    uint64_t busy = 0; // lanes holding a problem, as bits
    for (int i = 0; i < B; ++i) {
        for (int v = 0; v < 4; ++v) L.u[v][i] = 0;
        if (fill(i)) busy |= uint64_t(1) << i;
    }
    while (busy) {
        for (int i = 0; i < B; ++i) {
            const double ui[4] = {L.u[0][i], L.u[1][i], L.u[2][i], L.u[3][i]};
            double f[3], j[3][4], p[3];
            detail::evaluate(kernel, pair, ui, f, j, p);
            // Unrolled before vectorisation, so f, j and p become registers.
#pragma GCC unroll 3
            for (int r = 0; r < 3; ++r) {
                F[r][i] = f[r];
                A[r][0][i] = j[r][d0];
                A[r][1][i] = j[r][d1];
                A[r][2][i] = j[r][d2];
                if constexpr (PairPointKernel<K>) L.p[r][i] = p[r];
            }
        }
        int64_t any_stop = 0;
        for (int i = 0; i < B; ++i) {
            const double rr = norm2(F[0][i], F[1][i], F[2][i]);
            const int64_t done = -int64_t(rr <= tol2); // NaN: 0
            const int64_t stop = done | -int64_t(L.iterations[i] >= max_it);
            double h0, h1, h2;
            cramer3(A[0][0][i], A[0][1][i], A[0][2][i], A[1][0][i], A[1][1][i], A[1][2][i],
                    A[2][0][i], A[2][1][i], A[2][2][i], F[0][i], F[1][i], F[2][i], h0, h1, h2);
            L.u[d0][i] = detail::select(stop, L.u[d0][i], L.u[d0][i] - h0);
            L.u[d1][i] = detail::select(stop, L.u[d1][i], L.u[d1][i] - h1);
            L.u[d2][i] = detail::select(stop, L.u[d2][i], L.u[d2][i] - h2);
            L.iterations[i] += stop + 1; // +0 once stopped
            L.residual2[i] = rr;
            L.done[i] = done;
            L.stop[i] = stop;
            any_stop |= stop;
        }
        if (!any_stop) continue;
        // The lanes to hand over and refill, as bits: a branch per stopped
        // lane rather than an unpredictable one per lane.
        uint64_t stopped = 0;
        for (int i = 0; i < B; ++i) stopped |= uint64_t(L.stop[i] & 1) << i;
        stopped &= busy;
        while (stopped) {
            const int i = std::countr_zero(stopped);
            stopped &= stopped - 1;
            const double ui[4] = {L.u[0][i], L.u[1][i], L.u[2][i], L.u[3][i]};
            double p[3];
            if constexpr (PairPointKernel<K>) {
                for (int r = 0; r < 3; ++r) p[r] = L.p[r][i];
            } else {
                kernel.point(pair, ui, p);
            }
            store(L.job[i], ui, p, L.residual2[i], uint32_t(L.iterations[i]), L.done[i] != 0);
            if (!fill(i)) busy &= ~(uint64_t(1) << i);
        }
    }
}

} // namespace shapes::curve
#if defined(__clang__)
#pragma float_control(pop)
#endif
