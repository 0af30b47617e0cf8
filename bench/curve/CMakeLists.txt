# Curve points per second: the run-time Newton evaluator against Ceres'
# TinySolver (header-only, over Eigen; Debian: libceres-dev). The scenes are
# the curve tests' (tests/curve), generated here by the shapesc just built.
find_package(benchmark REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_path(CERES_TINY_SOLVER_INCLUDE ceres/tiny_solver.h REQUIRED)

set(CURVE_BENCH_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(CURVE_SCENE_DIR ${PROJECT_SOURCE_DIR}/tests/curve)
file(GLOB_RECURSE SHAPES_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.shape)
set(CURVE_BENCH_HEADERS)
foreach(scene two_spheres:two_spheres cross_cylinders:cross)
  string(REPLACE ":" ";" parts ${scene})
  list(GET parts 0 file)
  list(GET parts 1 module)
  add_custom_command(
    OUTPUT ${CURVE_BENCH_GEN}/${file}.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CURVE_BENCH_GEN}
    COMMAND shapesc compile ${CURVE_SCENE_DIR}/${file}.shape --target cpp --module ${module}
            -o ${CURVE_BENCH_GEN}/${file}.hpp
    DEPENDS shapesc ${CURVE_SCENE_DIR}/${file}.shape ${SHAPES_STDLIB_FILES}
    COMMENT "shapesc: generating C++ for the curve benchmark (${file})")
  list(APPEND CURVE_BENCH_HEADERS ${CURVE_BENCH_GEN}/${file}.hpp)
endforeach()
add_custom_target(curve_bench_generated DEPENDS ${CURVE_BENCH_HEADERS})

# Experiments (bench/curve/README.md): extra compile options, e.g.
# -DSHAPES_CURVE_BENCH_FLAGS="-march=x86-64-v4".
set(SHAPES_CURVE_BENCH_FLAGS "" CACHE STRING "Extra compile options for curve_bench")

add_executable(curve_bench curve_bench.cpp)
add_dependencies(curve_bench curve_bench_generated)
target_include_directories(curve_bench PRIVATE ${CURVE_BENCH_GEN} ${CURVE_SCENE_DIR})
target_include_directories(curve_bench SYSTEM PRIVATE ${CERES_TINY_SOLVER_INCLUDE})
target_compile_options(curve_bench PRIVATE ${SHAPES_CURVE_BENCH_FLAGS})
target_link_libraries(curve_bench PRIVATE shapes_runtime Eigen3::Eigen benchmark::benchmark)
