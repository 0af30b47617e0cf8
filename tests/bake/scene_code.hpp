// The generated code of every bake test scene, behind one interface: the
// bake::Module (filled by SHAPES_BAKE_DEFINE_MODULE in modules.cpp, the
// interval translation unit) and the run-time point code as the curve
// evaluator uses it (curve_eval.hpp's GeneratedKernel, in runtime_eval.cpp,
// built with the ordinary flags like any host application).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "shapes/bake.hpp"
#include "shapes/curve_eval.hpp"

namespace shapes::test {

struct SceneCode {
    const char* name = nullptr; // the scene file's stem: tests/bake/<name>.shape
    bake::Module (*module)() = nullptr;
    // Plain Newton (newton.hpp) of `pair` from `start` at u_var = c.
    curve::CurvePoint (*newton)(uint32_t pair, uint8_t var, double c,
                                const std::array<double, 3>& start, double tol,
                                uint32_t max_iterations) = nullptr;
    // The run-time evaluator (curve_eval.hpp): region look-up, then Newton.
    curve::CurvePoint (*evaluate)(const curve::CurveSet& cs, uint32_t curve, uint32_t region,
                                  double c) = nullptr;
};

// The scene of that stem, or nullptr.
const SceneCode* find_scene_code(std::string_view name);

} // namespace shapes::test
