# shapes_bake: the offline bake (shapes/bake.hpp). Built with sound interval
# flags: every translation unit here computes enclosures.
file(GLOB SHAPES_BAKE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shapes_bake STATIC ${SHAPES_BAKE_SOURCES})
target_link_libraries(shapes_bake PUBLIC shapes_runtime)
# CGAL (header-only; its exact predicates use GMP and MPFR) is used by
# trim.cpp alone, which includes its headers: nothing else compiles them.
find_package(CGAL REQUIRED)
target_link_libraries(shapes_bake PRIVATE CGAL::CGAL)
target_compile_options(shapes_bake PRIVATE ${SHAPES_INTERVAL_FLAGS})

# shapes_bake_main: the bake program's main (program/main.cpp), which does
# not depend on the model, built once here. `shapesc bake` compiles the
# model's units (program/unit.cpp, once per unit) and links them
# with it, shapes_bake and shapes_object.
add_library(shapes_bake_main STATIC program/main.cpp)
target_link_libraries(shapes_bake_main PUBLIC shapes_bake shapes_object)
target_compile_options(shapes_bake_main PRIVATE ${SHAPES_INTERVAL_FLAGS})
target_compile_definitions(shapes_bake_main PRIVATE
  SHAPES_BAKE_REBUILD_HINT="cmake --build ${PROJECT_BINARY_DIR} --target shapesc")
