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
set(SHAPES_BAKE_EXTRA "")
string(TOUPPER "${CMAKE_BUILD_TYPE}" SHAPES_BAKE_BUILD_TYPE)
if(CMAKE_CXX_FLAGS_${SHAPES_BAKE_BUILD_TYPE} MATCHES "-DNDEBUG")
  list(APPEND SHAPES_BAKE_EXTRA -DNDEBUG)
endif()
if(SHAPES_SANITIZE)
  list(APPEND SHAPES_BAKE_EXTRA -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
endif()
# The optimisation level of the bake program. Measured on samples/wheel0 and
# samples/tire (lang-spec/bake.md has the table): -O1 compiles in 1.6-2x the
# time of -O0, and its kernels run about 3x faster; -O2 adds compile time for
# kernels no faster than -O1's.
set(SHAPES_BAKE_OPT_LEVEL -O1)
# Every model unit's flags (the interval flags: its enclosures are sound only
# with them), and the precompiled header built with exactly these flags.
set(SHAPES_BAKE_UNIT_FLAGS -std=c++20 ${SHAPES_BAKE_OPT_LEVEL} ${SHAPES_INTERVAL_FLAGS}
  ${SHAPES_BAKE_EXTRA} -I${SHAPES_BAKE_RUNTIME_INCLUDE})

# The headers every unit includes (the standard library's and the runtime's,
# a second of parsing per unit here), precompiled once with the units' own
# flags: unit_pch.hpp, copied into the build tree beside its .gch, which GCC
# takes in place of the header when the flags match (and otherwise ignores,
# with -Winvalid-pch's warning in compile.log).
set(SHAPES_BAKE_PCH ${CMAKE_CURRENT_BINARY_DIR}/bake_pch/unit_pch.hpp)
configure_file(${SHAPES_BAKE_PROGRAM_DIR}/unit_pch.hpp ${SHAPES_BAKE_PCH} COPYONLY)
file(GLOB SHAPES_RUNTIME_HEADERS CONFIGURE_DEPENDS ${SHAPES_BAKE_RUNTIME_INCLUDE}/shapes/*.hpp)
add_custom_command(OUTPUT ${SHAPES_BAKE_PCH}.gch
  COMMAND ${CMAKE_CXX_COMPILER} ${SHAPES_BAKE_UNIT_FLAGS} -x c++-header ${SHAPES_BAKE_PCH}
    -o ${SHAPES_BAKE_PCH}.gch
  DEPENDS ${SHAPES_BAKE_PCH} ${SHAPES_RUNTIME_HEADERS}
  COMMENT "Precompiling the bake program's headers"
  VERBATIM)
add_custom_target(shapes_bake_pch DEPENDS ${SHAPES_BAKE_PCH}.gch)

# As C++ initializers for bake_config.hpp.
set(SHAPES_BAKE_EXTRA_FLAGS "")
foreach(f IN LISTS SHAPES_BAKE_EXTRA)
  string(APPEND SHAPES_BAKE_EXTRA_FLAGS "\"${f}\", ")
endforeach()
set(SHAPES_BAKE_UNIT_FLAGS_C "")
foreach(f IN LISTS SHAPES_BAKE_UNIT_FLAGS)
  string(APPEND SHAPES_BAKE_UNIT_FLAGS_C "\"${f}\", ")
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/bake_config.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp.gen @ONLY)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp
  INPUT ${CMAKE_CURRENT_BINARY_DIR}/bake_config.hpp.gen)

target_include_directories(shapes_driver PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(shapes_driver PUBLIC shapes_object)
# `ninja shapesc` builds what the bake program links.
if(TARGET shapesc)
  add_dependencies(shapesc shapes_bake_main shapes_bake shapes_object shapes_bake_pch)
endif()
add_dependencies(shapes_driver shapes_bake_main shapes_bake shapes_bake_pch)
