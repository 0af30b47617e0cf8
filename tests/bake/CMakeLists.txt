# The bake (shapes_bake) on scenes with known intersection curves: each
# scene here is compiled at build time by the shapesc just built, to point
# and interval C++ (module bt_<scene>), and in-process by the test itself for
# the MPFR reference (mpfr_model.hpp). bake_test.cpp says what is checked;
# trim_test.cpp checks the trimming on some of the same scenes and on
# steinmetz, torus_holes and blind_hole (known volumes, no entry in
# analytic.cpp).
set(BAKE_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB_RECURSE SHAPES_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.shape)
set(BAKE_SCENES
  spheres spheres_small spheres_large spheres_seam sphere_pole sphere_pole_near
  cylinders cylinders_small cylinders_large cylinders_tangent sphere_cylinder torus_box
  cone_cylinder cone_cylinder_aligned cylinder_cap cylinder_cap_seam cylinder_cap_small
  cylinder_cap_large groove steinmetz torus_holes blind_hole)

set(BAKE_HEADERS)
set(BAKE_POINT_INCLUDES "")
set(BAKE_INTERVAL_INCLUDES "")
set(BAKE_SCENE_LIST "")
foreach(scene ${BAKE_SCENES})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${scene}.shape)
  add_custom_command(
    OUTPUT ${BAKE_GEN}/${scene}.hpp ${BAKE_GEN}/${scene}.interval.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${BAKE_GEN}
    COMMAND shapesc compile ${src} --target cpp --module bt_${scene} -o ${BAKE_GEN}/${scene}.hpp
    COMMAND shapesc compile ${src} --target cpp-interval --module bt_${scene}
            -o ${BAKE_GEN}/${scene}.interval.hpp
    DEPENDS shapesc ${src} ${SHAPES_STDLIB_FILES}
    COMMENT "shapesc: generating C++ for the bake tests (${scene})")
  list(APPEND BAKE_HEADERS ${BAKE_GEN}/${scene}.hpp ${BAKE_GEN}/${scene}.interval.hpp)
  string(APPEND BAKE_POINT_INCLUDES "#include \"${scene}.hpp\"\n")
  string(APPEND BAKE_INTERVAL_INCLUDES "#include \"${scene}.interval.hpp\"\n")
  string(APPEND BAKE_SCENE_LIST "SHAPES_BAKE_SCENE(${scene})\n")
endforeach()
# The scene list for the X-macros of modules.cpp and runtime_eval.cpp
# (rewritten only when it changes).
file(CONFIGURE OUTPUT ${BAKE_GEN}/scenes_point.hpp
     CONTENT "#pragma once\n${BAKE_POINT_INCLUDES}" @ONLY)
file(CONFIGURE OUTPUT ${BAKE_GEN}/scenes_interval.hpp
     CONTENT "#pragma once\n${BAKE_INTERVAL_INCLUDES}" @ONLY)
file(CONFIGURE OUTPUT ${BAKE_GEN}/scene_list.def CONTENT "${BAKE_SCENE_LIST}" @ONLY)
add_custom_target(bake_test_generated DEPENDS ${BAKE_HEADERS})

find_path(BAKE_MPFR_INCLUDE mpfr.h REQUIRED)
find_library(BAKE_MPFR_LIB mpfr REQUIRED)
find_library(BAKE_GMP_LIB gmp REQUIRED)

add_executable(bake_test bake_test.cpp bake_check.cpp analytic.cpp mpfr_model.cpp modules.cpp
  runtime_eval.cpp kantorovich_test.cpp trim_test.cpp)
add_dependencies(bake_test bake_test_generated)
target_include_directories(bake_test PRIVATE ${BAKE_GEN} ${CMAKE_CURRENT_SOURCE_DIR}
  ${BAKE_MPFR_INCLUDE})
target_link_libraries(bake_test PRIVATE shapes_bake shapes_front shapes_tess shapes_runtime ${BAKE_MPFR_LIB}
  ${BAKE_GMP_LIB} GTest::gtest_main)
target_compile_definitions(bake_test PRIVATE SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAPES_BAKE_SCENE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# Only the translation unit that includes the interval headers needs sound
# floating point; the run-time point code is built as a host application's.
set_source_files_properties(modules.cpp PROPERTIES COMPILE_OPTIONS "${SHAPES_INTERVAL_FLAGS}")
gtest_discover_tests(bake_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
