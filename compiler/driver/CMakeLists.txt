# The driver's bake command (bake_command.cpp) compiles runtime/bake/program/
# unit.cpp (once per unit) against a model's generated headers and links
# the units with shapes_bake_main, shapes_bake and shapes_object. It finds them through bake_config.hpp, generated here with
# the paths of this build tree, so `shapesc bake` works from the build folder
# without an install step. compiler/CMakeLists.txt includes this file after
# it has defined shapes_driver and shapesc.
set(SHAPES_BAKE_CXX ${CMAKE_CXX_COMPILER})
set(SHAPES_BAKE_RUNTIME_INCLUDE ${PROJECT_SOURCE_DIR}/runtime/include)
set(SHAPES_BAKE_PROGRAM_DIR ${PROJECT_SOURCE_DIR}/runtime/bake/program)
# The program is compiled as the libraries were: with NDEBUG when the build
# type's flags define it (so that the runtime headers' inline functions are
# the same in the program and in the libraries, and the interval code's
# rounding-mode assertions cost the bake nothing in a release build), without
# it in a Debug build (where they catch a missing RoundingGuard). A sanitized
# build's libraries need the sanitizers' run time in the program.
set(SHAPES_BAKE_EXTRA_FLAGS "")
string(TOUPPER "${CMAKE_BUILD_TYPE}" SHAPES_BAKE_BUILD_TYPE)
if(CMAKE_CXX_FLAGS_${SHAPES_BAKE_BUILD_TYPE} MATCHES "-DNDEBUG")
  set(SHAPES_BAKE_EXTRA_FLAGS "\"-DNDEBUG\"")
endif()
if(SHAPES_SANITIZE)
  if(SHAPES_BAKE_EXTRA_FLAGS)
    string(APPEND SHAPES_BAKE_EXTRA_FLAGS ", ")
  endif()
  string(APPEND SHAPES_BAKE_EXTRA_FLAGS
    "\"-fsanitize=address,undefined\", \"-fno-omit-frame-pointer\", \"-fno-sanitize-recover=undefined\"")
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/bake_config.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp.gen @ONLY)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp
  INPUT ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp.gen)

target_include_directories(shapes_driver PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(shapes_driver PUBLIC shapes_object)
# `ninja shapesc` builds what the bake program links.
if(TARGET shapesc)
  add_dependencies(shapesc shapes_bake_main shapes_bake shapes_object)
endif()
add_dependencies(shapes_driver shapes_bake_main shapes_bake)
