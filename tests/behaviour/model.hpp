// The behaviour tests' model: tests/behaviour/primitives.shape, compiled once
// in-process (for the expression graph, the high-precision reference) and,
// at build time, by shapesc into generated/primitives*.hpp (the code under
// test). Patches appear in the same order in both.
#pragma once

#include "front/frontend.hpp"
#include "ir/plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace shapes::test {

struct Model {
    ir::Scene scene;
    ir::Plan plan;
    bool ok = false;
    std::string errors;
};

inline const Model& model() {
    static Model m = [] {
        Model r;
        front::Options opt;
        opt.stdlib_dir = std::string(SHAPES_SOURCE_DIR) + "/stdlib";
        front::Diagnostics diags;
        r.ok = front::compile_file(std::string(SHAPES_SOURCE_DIR) +
                                       "/tests/behaviour/primitives.shape",
                                   opt, r.scene, diags);
        r.errors = diags.render();
        if (r.ok) r.plan = ir::make_plan(r.scene);
        return r;
    }();
    return m;
}

// The object a patch belongs to: its name up to the last '_'.
inline std::string object_of(const std::string& patch) {
    return patch.substr(0, patch.rfind('_'));
}

// A uniformly random parameter point inside [lo, hi], kept a little away from
// the ends where documented parameterisation singularities (poles) sit.
inline double inside(std::mt19937_64& rng, double lo, double hi, double margin = 1e-3) {
    std::uniform_real_distribution<double> d(lo + margin * (hi - lo), hi - margin * (hi - lo));
    return d(rng);
}

} // namespace shapes::test
