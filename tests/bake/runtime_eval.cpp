// The run-time side of every scene: the generated point code plugged into
// the curve evaluator as a host application would (ordinary flags, no
// interval code in this translation unit).
#include "scene_code.hpp"
#include "scenes_point.hpp"

namespace shapes::test {

#define SHAPES_BAKE_SCENE(s)                                                                       \
    void eval_functions_##s(SceneCode& code) {                                                     \
        namespace g = shapes_gen::bt_##s;                                                          \
        using Kernel = curve::GeneratedKernel<g::pairs, g::patches, g::pair_FJ>;                   \
        code.newton = [](uint32_t pair, uint8_t var, double c, const std::array<double, 3>& start, \
                         double tol, uint32_t max_iterations) {                                    \
            return curve::newton(Kernel{}, pair, var, c, start, tol, max_iterations);              \
        };                                                                                         \
        code.evaluate = [](const curve::CurveSet& cs, uint32_t curve, uint32_t region, double c) { \
            return curve::evaluate(cs, curve, region, c, Kernel{});                                \
        };                                                                                         \
    }
#include "scene_list.def"
#undef SHAPES_BAKE_SCENE

} // namespace shapes::test
