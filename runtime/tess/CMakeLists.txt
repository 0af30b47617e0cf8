# shapes_tess: static domain triangles, sampling triangles, instance meshes
# (shapes/tess.hpp). No OpenGL: the player draws what this computes.
add_library(shapes_tess STATIC tess.cpp)
target_link_libraries(shapes_tess PUBLIC shapes_runtime)
# The edge rule's midpoints must round alike from both triangles of an edge:
# no FMA contraction (0.5 a + 0.5 b would survive it, the rest need not).
target_compile_options(shapes_tess PRIVATE -ffp-contract=off)
