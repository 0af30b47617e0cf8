# Behaviour tests: the C++ that shapesc generates is compiled and run.
# primitives.shape is compiled at build time by the shapesc just built.
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB_RECURSE SHAPES_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.shape)
set(MODEL ${CMAKE_CURRENT_SOURCE_DIR}/primitives.shape)
add_custom_command(
  OUTPUT ${GEN}/primitives.hpp ${GEN}/primitives.interval.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}
  COMMAND shapesc compile ${MODEL} --target cpp --module prims -o ${GEN}/primitives.hpp
  COMMAND shapesc compile ${MODEL} --target cpp-interval --module prims -o ${GEN}/primitives.interval.hpp
  DEPENDS shapesc ${MODEL} ${SHAPES_STDLIB_FILES}
  COMMENT "shapesc: generating C++ for the behaviour tests")
add_custom_target(behaviour_generated DEPENDS ${GEN}/primitives.hpp ${GEN}/primitives.interval.hpp)

find_path(MPFR_INCLUDE mpfr.h REQUIRED)
find_library(MPFR_LIB mpfr REQUIRED)
find_library(GMP_LIB gmp REQUIRED)

add_executable(behaviour_test point_test.cpp closed_form_test.cpp interval_test.cpp)
add_dependencies(behaviour_test behaviour_generated)
target_include_directories(behaviour_test PRIVATE ${GEN} ${PROJECT_SOURCE_DIR}/tests ${MPFR_INCLUDE})
target_link_libraries(behaviour_test PRIVATE shapes_driver shapes_runtime ${MPFR_LIB} ${GMP_LIB} GTest::gtest_main)
target_compile_definitions(behaviour_test PRIVATE SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The interval translation unit needs sound floating point.
set_source_files_properties(interval_test.cpp PROPERTIES COMPILE_OPTIONS "${SHAPES_INTERVAL_FLAGS}")
gtest_discover_tests(behaviour_test DISCOVERY_TIMEOUT 60)
