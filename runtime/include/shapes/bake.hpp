// The bake (paper section 4): certified intersection curves for every CSG
// pair of an object, as a curve::CurveSet the run time evaluates with plain
// Newton (shapes/curve_eval.hpp).
//
// The bake runs over a Module: the generated code of one Shapes module, type
// erased into tables and function pointers (runtime/bake/program/ fills
// one from the headers `shapesc compile --target cpp` and `--target
// cpp-interval` write). The interval kernels are sound enclosures (outward
// rounding); the point kernels are only used to find candidate points, which
// are then verified with intervals, never trusted on their own.
//
// Stages, per pair (a patch of the left operand against a patch of the right
// one, nested CSG included):
//  1. cull: pairs whose 3D interval bounds do not overlap are dropped;
//  2. subdivide the 4D box: discard where 0 is not in F (paper condition 5),
//     accept where condition 6 holds, stop at the depth and box budgets;
//  3. face crossings of accepted boxes (Krawczyk with epsilon inflation),
//     false boxes dropped, boxes linked into curve components by shared
//     crossings, across periodic seams and across patch edges;
//  4. consecutive boxes of one parameterizing variable fused into
//     parameterization regions;
//  5. convergence regions proven with the interval Kantorovich test over
//     Newton images (paper section 4.2, appendix B).
// A stage that exceeds its budget ends the pair with a Diagnostic, never with
// a missing or unverified curve passed off as certified.
//
// Scale: all tolerances are relative to the object's size; F is divided by
// CurveSet::scale (the largest side of the object's bounding box) before any
// test, so the limits mean the same for a 1e-6 and a 1e6 sized model.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "shapes/curve.hpp"
#include "shapes/interval.hpp"
#include "shapes/trim.hpp"

namespace shapes::bake {

// ---------------------------------------------------------------- the module

struct PatchDesc {
    std::string name;
    std::array<double, 2> lo{}, hi{}; // domain of (u, v)
    std::array<bool, 2> periodic{};   // u, v periodic (lo glued to hi)
    int solid = -1;                   // index into the module's solids
    bool flip = false;                // the outward normal is -(dP/du x dP/dv)
};

// A node of an object's CSG tree (the generated csg_nodes[] table).
enum class CsgOp { leaf, union_, intersection, difference };
struct CsgDesc {
    CsgOp op = CsgOp::leaf;
    int solid = -1;            // leaf: its solid
    int left = -1, right = -1; // operations: indices into Module::csg
};

struct PairDesc {
    int object = 0, csg = 0, a = 0, b = 0; // as in the generated pairs[] table
};

// The generated code of one patch. Interval kernels set their own rounding
// mode; point kernels must be called in round-to-nearest. Null where the
// patch takes part in no CSG pair (the interval header has no kernels for it).
struct PatchKernels {
    void (*eval_iv)(const Interval& u, const Interval& v, Interval P[3]) = nullptr;
    void (*ed1_iv)(const Interval& u, const Interval& v, Interval P[3], Interval Pu[3],
                   Interval Pv[3]) = nullptr;
    void (*d2_iv)(const Interval& u, const Interval& v, Interval Puu[3], Interval Puv[3],
                  Interval Pvv[3]) = nullptr;
    void (*eval)(double u, double v, double P[3]) = nullptr;
    void (*d1)(double u, double v, double Pu[3], double Pv[3]) = nullptr;
};

// The module's kernels: one PatchKernels per patch, and the pair functions
// built from them (F(u) = f_a(u0, u1) - f_b(u2, u3) for pair k, as the
// generated headers' pair_F, pair_FJ and pair_D2 compute it). The bake
// program fills the patch table from several translation units compiled in
// parallel (each holds only some patches' code); nothing here needs to know
// which.
struct Kernels {
    std::vector<PatchKernels> patch;    // by patch index
    std::vector<std::array<int, 2>> ab; // by pair index: its patches a and b

    void patch_eval_iv(int patch, const Interval& u, const Interval& v, Interval P[3]) const;
    void patch_ed1_iv(int patch, const Interval& u, const Interval& v, Interval P[3],
                      Interval Pu[3], Interval Pv[3]) const;
    void pair_F_iv(int k, const Interval u[4], Interval F[3]) const;
    void pair_FJ_iv(int k, const Interval u[4], Interval F[3], Interval J[3][4]) const;
    // H[i][j][l] = d2F_i / du_j du_l; the blocks mixing the two surfaces are zero.
    void pair_D2_iv(int k, const Interval u[4], Interval H[3][4][4]) const;
    void pair_FJ(int k, const double u[4], double F[3], double J[3][4]) const;
    void patch_eval(int patch, double u, double v, double P[3]) const;
    // The first patch of a pair whose kernels are missing (a translation unit
    // of the bake program that was not linked in), or -1.
    int missing() const;
};

struct Module {
    std::string name;       // the generated namespace's last component
    uint64_t code_hash = 0; // shobj::code_hash of the generated point header's text
    std::vector<PatchDesc> patches;
    std::vector<PairDesc> pairs;
    std::vector<std::string> objects; // object names, by index
    std::vector<int> roots;           // each object's CSG root (index into csg), by object
    std::vector<CsgDesc> csg;
    Kernels kernels;
};

// ---------------------------------------------------------------- options

struct Options {
    // Stage 2: a box is split at most max_depth times (each split halves one
    // side), and a pair visits at most max_boxes boxes per attempt (about 3
    // us each here: 1e6 boxes are a few seconds, within pair_time_limit_s).
    // wheel2's groove, a torus whose thin tube (r 0.018) stands on the hub
    // face all the way round, needs 6e5.
    int max_depth = 100;
    uint64_t max_boxes = 1000000;
    // Stage 3: Krawczyk iterations per face, and face subdivisions.
    int face_iterations = 24;
    int max_face_depth = 24;
    // Stage 5: Newton images per convergence attempt (the paper's m), the
    // depth of parameter interval halvings, and convergence regions per pair.
    int max_images = 12;
    int max_conv_depth = 30;
    // The same start point may be proven over a parameter interval cut into
    // up to 2^max_proof_depth pieces (paper section 4.2, convergence()):
    // deeper proofs store fewer, longer convergence regions and may cost
    // bake time (bench/bake measures both: at b5e00ff depth 12 and 16 give
    // the same regions on speaker, wheel0 and wheel1; below 12 the regions
    // multiply, wheel1's 3.3x at depth 8).
    int max_proof_depth = 16;
    // After the first proven length of a convergence region, bisection
    // steps between it and the shortest failed one that lengthen the region
    // (each a whole proof attempt). Measured at 48c2fcf+ (bench/bake/README.md):
    // 0 to 4 steps store the same regions on every sample; on
    // tests/cli_bake/two_objects.shape's "bitten" 0 steps store 17 and 1 to 4
    // store 12; the speaker's t_conv is 0.029, 0.032, 0.039, 0.049, 0.062 s.
    int conv_refinements = 2;
    // Start points rounded to binary32 before they are proven, on regions
    // at least 2^-16 of their variable's domain long, so that the .shobj
    // stores them in 12 bytes instead of 12 + 28 (lang-spec/bake.md).
    // Measured (bench/bake/README.md): 0.2-0.25 more Newton iterations per
    // curve point on average, the same regions on every sample.
    bool narrow_starts = true;
    // Start slopes: where a fixed start point cannot cover a convergence
    // region in one proof, the region's start is tried as start + g (c - m),
    // g the curve's tangent at the region's middle m (curve::start_at), in
    // one proof, before the fixed start's piecewise proofs. A region that
    // keeps its slope takes 16 more bytes in the .shobj.
    bool start_slopes = true;
    uint64_t max_conv_regions = 20000;
    // Wall-clock limit per pair, seconds (0: none).
    double pair_time_limit_s = 20.0;
    // Only this object (-1: every object that has CSG pairs).
    int object = -1;
    // Only this CSG pair (-1: all), for looking into one diagnostic.
    int pair = -1;
    // Progress: called now and then with (pairs done, pairs total).
    std::function<void(size_t, size_t)> progress;
};

// ---------------------------------------------------------------- results

// A pair (or a part of one) that could not be certified.
struct Diagnostic {
    int pair = -1;
    std::string patch_a, patch_b;
    std::array<Interval, 4> box{};
    std::string condition; // what failed: "tangency", "singular parameterization", ...
    std::string advice;    // what the user can change
    std::string to_string() const;
};

struct Stats {
    size_t pairs = 0, pairs_culled = 0, pairs_with_curves = 0;
    uint64_t boxes_visited = 0, boxes_accepted = 0, false_boxes = 0;
    int max_depth_reached = 0;
    double t_cull_s = 0, t_param_s = 0, t_conv_s = 0;
    // Newton iterations from the stored start points, measured on sample
    // parameter values of every convergence region after the bake.
    double newton_iterations_mean = 0;
    uint64_t newton_samples = 0, newton_failures = 0;
    // Certification by sampling (verify(), `shapesc bake --verify N`); zero
    // when it was not run.
    uint64_t verify_samples = 0, verify_converged = 0, verify_certified = 0;
    double verify_max_residual = 0; // |F|_2 / model size, worst converged sample
};

// Certification checked by sampling (`shapesc bake --verify N`): N
// parameter values drawn over all convergence regions (a region chosen
// uniformly, then a value uniformly in it, its end points included now and
// then), each evaluated as the run time does (curve::evaluate: Newton from
// the stored start point). A sample passes when Newton converges, |F|_2 is
// at most `residual_tol` times the model's size, and the point is certified:
// Krawczyk's operator proves a unique root of F(c, .) = 0 in a box of
// half-width `agree_tol` (relative, per variable) about the returned point,
// so the run-time result agrees with the exact curve point to that accuracy.
struct VerifyReport {
    uint64_t samples = 0, converged = 0, certified = 0;
    double max_residual = 0; // largest |F|_2 / size among converged samples
    double mean_iterations = 0;
    std::vector<std::string> failures; // the first few, described
    bool passed() const { return samples > 0 && certified == samples; }
};
VerifyReport verify(const Module& module, const curve::CurveSet& curves, uint64_t samples,
                    uint64_t seed = 1, double residual_tol = 1e-12, double agree_tol = 1e-12);

struct ObjectResult {
    int object = 0;
    std::string name;
    curve::CurveSet curves;
    Stats stats;
    std::vector<Diagnostic> unresolved;
};

struct Result {
    std::vector<ObjectResult> objects;
};

Result bake(const Module& module, const Options& options = {});

// One step of the convergence proof (paper appendix B), exposed for tests:
// over the parameter interval I of variable `var` and the box D of the three
// dependent variables (ascending), for F of pair `pair` multiplied by
// `fscale` (a power of two), in the equilibrated dependent variables
// y = x / scale (scale: powers of two that bring the columns of
// A = D_{-u_var}F to magnitude about 1; S = diag(scale)), and preconditioned
// by C, the midpoint inverse of A S over [I] x D. Claims, for every c in I
// and x0 in D:
//   |C F(c, x0)|_inf <= Fn; |(C A(c, x) S)^-1|_inf <= beta for x in D;
//   the Newton image x0 - A(c, x0)^-1 F(c, x0) lies in `image` (in x);
//   |C (A(c, x) - A(c, x')) S|_inf <= M |S^-1 (x - x')|_inf for x, x' in P0;
//   K = Fn beta^2 M < 1/2 proves convergence (Kantorovich);
//   |F_i(c, x1)| <= F_next[i] at that image x1 (Taylor: 1/2 |d2F_i| |x1 - x0|^2);
//   image and F_next hold for the run time's double Newton step too (kSlackF,
//   kSlackSolve).
struct KantorovichStep {
    bool regular = false; // D_{-u_var}F regular over [I] x D (else nothing else is set)
    std::array<std::array<double, 3>, 3> C{};
    std::array<double, 3> scale{1, 1, 1};
    double Fn = 0, beta = 0, M = 0, K = 0;
    std::array<double, 3> F_next{};
    // What each end of `image` allows beyond the exact Newton image, for the
    // run time's double step (a lower bound of it, in y: image_slack *
    // scale[j] in x_j; tests move the ends in).
    double image_slack = 0;
    std::array<Interval, 3> image{}, P0{};
};
KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const std::array<Interval, 3>& D, double fscale);
// The next step of a chain that began at a point D (the start point):
// D = prev.image, and each F_i over [I] x D is cut to |F_i| <= prev.F_next[i].
// The claims on Fn, image and F_next then hold for the chain's Newton
// iterates x_k(c) (from the start point, for each c in I), no longer for
// every x0 in D; beta and M still hold over D and P0. This is what makes
// wide parameter intervals provable: the interval value of F over a box of
// iterates is first order in the box's width (the curve moves across it),
// the Taylor bound second order.
KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const KantorovichStep& prev, double fscale);
// The first step from a start that moves with c: the chained form's claims
// for iterates x0(c) in D with |F_i(c, x0(c))| <= F_bound[i].
KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const std::array<Interval, 3>& D, double fscale,
                                 const std::array<double, 3>& F_bound);

// A sloped start's first step (curve::ConvergenceRegion::slope), exposed for
// tests: for the region [m_lo, m_hi] with start s and slope g, over I (in
// the region), claims for every c in I that the run time's start x0(c)
// (curve::start_at, in double) lies in D0 and |F_i(c, x0(c))| <= F_bound[i]
// (F scaled by fscale). ok false: nothing is claimed.
struct SlopedStart {
    bool ok = false;
    std::array<Interval, 3> D0{};
    std::array<double, 3> F_bound{};
};
SlopedStart sloped_start(const Kernels& kernels, int pair, int var, Interval I, double m_lo,
                         double m_hi, const std::array<double, 3>& s,
                         const std::array<double, 3>& g, double fscale);

// The run time's Newton step in double, as the bounds allow for it: F
// evaluated with an absolute error up to kSlackF (in units where the model's
// size is about 1: some 10^3 times the generated code's error), the 3x3
// solve with a relative error up to kSlackSolve times the condition number,
// and the new iterate rounded to double.
inline constexpr double kSlackF = 0x1p-40;
inline constexpr double kSlackSolve = 0x1p-47;

// ---------------------------------------------------------------- trimming

// Classification and static domain triangles (lang-spec/bake.md, "Trimming";
// shapes/trim.hpp) of one baked object: every patch of the object dropped,
// whole or trimmed by the object's curves, the trimmed ones triangulated
// (CGAL's constrained Delaunay triangulation, exact predicates) around
// certified curve visibility triangles (paper section 5.1).
struct TrimOptions {
    // A region's span is halved at most this many times to make its
    // visibility quadrilateral valid (halvings are local: near a pole a
    // span 2^-24 of its region long may be needed, elsewhere a few suffice).
    int max_span_depth = 24;
    // Tangent slopes against the chord are widened by slope_margin of their
    // spread, then to at least min_slope (the apex triangles have some
    // height even where the curve is straight in the domain); that minimum
    // is lowered to min_slope / 64 for curves close side by side (flatter
    // cones before shorter spans) and to min_slope / 1024 where an apex
    // would leave the domain.
    double min_slope = 0.25, slope_margin = 0.0625;
    // A span's quadrilateral may have its slopes up to this (the curve turns
    // less than atan(max_slope) against its chord); larger ones are halved.
    double max_slope = 4.0;
};

struct TrimStats {
    size_t patches = 0, whole = 0, dropped = 0, trimmed = 0;
    size_t spans = 0, curve_triangles = 0, simple_triangles = 0;
    // Classifications made at a curve, and elsewhere (of which by a winding
    // number: the others were outside the solid's bounding box).
    size_t local_tests = 0, global_tests = 0, winding_numbers = 0;
    double seconds = 0;
};

struct TrimResult {
    trim::TrimSet trim;
    TrimStats stats;
    // Each names the patch, the domain point, the cause and what to change;
    // with any, `trim` is empty (nothing trimmed is passed off as right).
    std::vector<std::string> diagnostics;
};

// `curves` must be the bake's result for `object`, with no unresolved pair.
TrimResult trim_object(const Module& module, int object, const curve::CurveSet& curves,
                       const TrimOptions& options = {});

// The winding number of the closed surface of `solid` about the point x
// (model units): about 1 inside, 0 outside; exposed for tests. Adaptive
// Gauss-Legendre quadrature of the solid angle over the solid's patches,
// refined where x is near the surface.
double winding_number(const Module& module, int solid, const std::array<double, 3>& x);
// The solid's volume by the divergence theorem over its patches, with their
// normals as the patches orient them (negative: they point inward). The
// trimming refuses an object with a solid whose volume is not positive.
double solid_volume(const Module& module, int solid);

// The JSON report (`shapesc bake --json`): curves, param_regions_per_curve,
// conv_regions_per_param_region, t_param_s, t_conv_s, newton_iterations_mean,
// unresolved, and the byte counts given by the caller (bytes_json, an object).
std::string report_json(const ObjectResult& result, const std::string& bytes_json);

} // namespace shapes::bake
