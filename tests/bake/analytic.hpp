// The bake test scenes' exact intersection curves (each .shape file states
// its curve in its opening comment), in long double from the doubles the
// generated code holds, and what each scene expects of the bake.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace shapes::test {

using P3 = std::array<long double, 3>;

enum class Expect {
    Certified, // every curve certified, no Diagnostic
    Tangent,   // Diagnostics at the tangent points, and only there; the rest certified
    Pole,      // either certified, or Diagnostics naming the pole, and only there
};

struct Analytic {
    std::string name; // the scene file's stem
    Expect expect = Expect::Certified;
    long double k = 1; // the scene is the unscaled model scaled by k
    int components = 1;
    // In the unscaled model's units (callers divide by k first):
    //  off: the largest violation of the curve's implicit equations at p;
    //  component: which closed component p is on (0 .. components-1);
    //  param: a parameter t in [0, 2 pi) of the component, strictly monotone
    //         along it (so region arcs can be compared for gaps and overlaps).
    std::function<long double(const P3&)> off;
    std::function<int(const P3&)> component;
    std::function<long double(const P3&)> param;
    // Unscaled points where the bake must (Tangent) or may (Pole) stop with
    // a Diagnostic, leaving a gap in the curve around them.
    std::vector<P3> exceptional;
    // The patches (a, b) that component `comp` is on at parameter t, where a
    // gap is allowed: a gap is only explained by Diagnostics on those pairs.
    std::function<std::pair<int, int>(int comp, long double t)> patches_at;
    // The (patch a, patch b) indices a Diagnostic may name.
    std::vector<std::pair<int, int>> diagnostic_patches;
    // Words of which a Diagnostic's condition must contain one (Pole).
    std::vector<std::string> condition_words;
    // Random parameter values to draw over the convergence regions (check 2).
    int samples = 0;

    // The same in the scaled model's units.
    long double off_scaled(const P3& p) const { return k * off(unscale(p)); }
    int component_scaled(const P3& p) const { return component(unscale(p)); }
    long double param_scaled(const P3& p) const { return param(unscale(p)); }
    P3 unscale(const P3& p) const { return {p[0] / k, p[1] / k, p[2] / k}; }
};

// The scene of that stem (tests/bake/<name>.shape); aborts the test program
// on an unknown name.
const Analytic& analytic(const std::string& name);

// The sum of `samples` over the scenes that Expect::Certified (those certain
// to have curves to sample): at least 10^5 (check 2).
long certified_samples();

} // namespace shapes::test
