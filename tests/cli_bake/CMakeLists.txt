# `shapesc bake` and `shapesc info` as a user runs them: the tests start the
# shapesc of this build, which compiles and runs a bake program per model
# (a few seconds each), so they are labelled `bake`.
add_executable(cli_bake_test cli_bake_test.cpp)
target_link_libraries(cli_bake_test PRIVATE shapes_object GTest::gtest_main)
target_compile_definitions(cli_bake_test PRIVATE SHAPESC_PATH="$<TARGET_FILE:shapesc>"
  SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_bake_test shapesc)
gtest_discover_tests(cli_bake_test PROPERTIES LABELS bake TIMEOUT 300)
