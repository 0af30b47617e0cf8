// The bake::Module of every scene (this translation unit is built with
// SHAPES_INTERVAL_FLAGS, as bake_module.hpp requires), and the registry.
#include <vector>

#include "scene_code.hpp"
#include "scenes_interval.hpp"
#include "scenes_point.hpp"
#include "shapes/bake_module.hpp"

namespace shapes::test {

namespace modules {
#define SHAPES_BAKE_SCENE(s) SHAPES_BAKE_DEFINE_MODULE(module_##s, shapes_gen::bt_##s)
#include "scene_list.def"
#undef SHAPES_BAKE_SCENE
} // namespace modules

// runtime_eval.cpp
#define SHAPES_BAKE_SCENE(s) void eval_functions_##s(SceneCode& code);
#include "scene_list.def"
#undef SHAPES_BAKE_SCENE

const SceneCode* find_scene_code(std::string_view name) {
    static const std::vector<SceneCode> all = [] {
        std::vector<SceneCode> v;
#define SHAPES_BAKE_SCENE(s)                                                                       \
    {                                                                                              \
        SceneCode code;                                                                            \
        code.name = #s;                                                                            \
        code.module = [] { return modules::module_##s(0); };                                       \
        eval_functions_##s(code);                                                                  \
        v.push_back(code);                                                                         \
    }
#include "scene_list.def"
#undef SHAPES_BAKE_SCENE
        return v;
    }();
    for (const SceneCode& c : all)
        if (name == c.name) return &c;
    return nullptr;
}

} // namespace shapes::test
