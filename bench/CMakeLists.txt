find_package(benchmark REQUIRED)
add_executable(compile_bench compile_bench.cpp)
target_link_libraries(compile_bench PRIVATE shapes_driver benchmark::benchmark)
target_compile_definitions(compile_bench PRIVATE SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
