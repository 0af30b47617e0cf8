// Loading the entry points of gl.hpp by name.
#include "gl.hpp"

namespace shapes::player {

bool Gl::load(Loader loader, std::string& missing) {
#define SHAPES_GL_LOAD(type, name)                                                                 \
    name = reinterpret_cast<type>(loader("gl" #name));                                             \
    if (!name) {                                                                                   \
        missing = "gl" #name;                                                                      \
        return false;                                                                              \
    }
    SHAPES_GL_FUNCTIONS(SHAPES_GL_LOAD)
#undef SHAPES_GL_LOAD
    return true;
}

} // namespace shapes::player
