# The player benchmark: the instanced draw against the same triangles from a
# prebuilt static vertex buffer, in one OSMesa context (bench/player/README.md).
add_executable(player_bench player_bench.cpp)
target_link_libraries(player_bench PRIVATE shapes_driver shapes_player shapes_tess shapes_object)
target_compile_definitions(player_bench PRIVATE SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
