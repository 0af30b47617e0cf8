# shapes_bake: the offline bake (shapes/bake.hpp). Built with sound interval
# flags: every translation unit here computes enclosures.
file(GLOB SHAPES_BAKE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SHAPES_BAKE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/program.cpp)
add_library(shapes_bake STATIC ${SHAPES_BAKE_SOURCES})
target_link_libraries(shapes_bake PUBLIC shapes_runtime)
target_compile_options(shapes_bake PRIVATE ${SHAPES_INTERVAL_FLAGS})
