// The checks the bake tests run on one baked scene (bake_test.cpp says which
// scene gets which). Every check reports through gtest (ADD_FAILURE with what
// went wrong and where) and also returns its counts, so that a test can
// print them and compare scenes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "analytic.hpp"
#include "mpfr_model.hpp"
#include "scene_code.hpp"
#include "shapes/bake.hpp"

namespace shapes::test {

// Points must be right to this, relative to the model's size.
inline constexpr double kRel = 1e-12;
// Gaps, overlaps and the meeting of linked pieces: relative to the model's
// size (and, for the curve parameter t, in radians; every scene's curves
// have radii between 0.1 and 1 of the unscaled model's size, so 1e-9 rad is
// at most 1e-9 of the size).
inline constexpr double kGapRel = 1e-9;

// One scene: its generated code, its reference and its bake.
struct SceneRun {
    const SceneCode* code = nullptr;
    const Analytic* an = nullptr;
    bake::Module module;
    std::unique_ptr<MpfrModel> model; // the scene compiled in-process
    bake::Options options;
    bake::Result result;
    double bake_s = 0; // wall-clock seconds of bake()
    double size = 0;   // largest side of the patches' sampled bounding box
};

// Loads the scene and its reference (fatal gtest failures when either is
// missing), checks that the in-process compile and the generated code agree
// on patches and pairs, and bakes it with `options` (the defaults when
// omitted), timing the bake.
std::unique_ptr<SceneRun> bake_scene(const std::string& name, const bake::Options& options = {});

struct CurveReport {
    // The baked data.
    size_t curves = 0, regions = 0, conv = 0, diagnostics = 0;
    size_t cycles = 0, open_chains = 0;
    // Check 1 and 2: samples (region ends included) and what became of them.
    size_t samples = 0, random_samples = 0;
    size_t not_converged = 0;       // double Newton from the stored start did not converge
    size_t off_curve = 0;           // converged, but not to a point of the analytic curve
    size_t outside_domain = 0;      // converged, but outside its pair's patch domains
    size_t exact_not_converged = 0; // MPFR Newton from the stored start did not converge
    size_t different_root = 0;      // double and MPFR Newton from the same start disagree
    size_t jumps = 0;               // a convergence region's points are not one monotone arc
    size_t evaluate_mismatch = 0;   // curve::evaluate disagrees with Newton from the region
    double max_residual_rel = 0, max_off_rel = 0, max_exact_dist_rel = 0;
    double mean_iterations = 0;
    uint32_t max_iterations = 0;
    // Check 3.
    size_t gaps = 0, overlaps = 0, allowed_gaps = 0;
    double max_gap = 0, max_overlap = 0; // radians of t
    bool structure_ok = true;
};

// Checks 1-3 on the baked curves of run (object 0), with the scene's
// expectations (Analytic::expect) deciding which Diagnostics and gaps are
// allowed.
CurveReport check_curves(const SceneRun& run);

// Prints one line of the report (and the bake's stats) to stdout.
void print_report(const SceneRun& run, const CurveReport& rep);

} // namespace shapes::test
