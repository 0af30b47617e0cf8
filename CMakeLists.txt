cmake_minimum_required(VERSION 3.25)
project(shapes VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SHAPES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHAPES_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(SHAPES_TESTS "Build the tests" ON)
option(SHAPES_BENCH "Build the benchmarks" ON)
option(SHAPES_FRONT_ONLY "Build only the front end and IR (the fuzzer build)" OFF)

add_compile_options(-Wall -Wextra -Werror=switch -Wno-unused-parameter)
if(SHAPES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Flags for every translation unit that does interval arithmetic: the compiler
# must not move floating-point operations across rounding-mode changes, nor
# contract a*b+c into an FMA whose single rounding the interval code did not
# plan for. Never -ffast-math.
set(SHAPES_INTERVAL_FLAGS -frounding-math -ffp-contract=off -fno-fast-math)

find_package(Threads REQUIRED)

add_subdirectory(runtime)
add_subdirectory(compiler)

if(SHAPES_TESTS AND NOT SHAPES_FRONT_ONLY)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SHAPES_BENCH AND NOT SHAPES_FRONT_ONLY)
  add_subdirectory(bench)
endif()
