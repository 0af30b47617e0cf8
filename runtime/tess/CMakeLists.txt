# shapes_tess: static domain triangles, sampling triangles, instance meshes
# (shapes/tess.hpp). No OpenGL: the player draws what this computes.
add_library(shapes_tess STATIC tess.cpp)
target_link_libraries(shapes_tess PUBLIC shapes_runtime)
