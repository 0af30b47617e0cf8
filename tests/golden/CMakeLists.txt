# Golden snapshots: tests/in/*.shape -> tests/out/<target>/*. `update-goldens`
# rewrites them (review the diff before committing).
add_executable(golden_test golden_test.cpp)
target_link_libraries(golden_test PRIVATE shapes_driver GTest::gtest_main)
target_compile_definitions(golden_test PRIVATE SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(golden_test DISCOVERY_TIMEOUT 60)
add_custom_target(update-goldens
  COMMAND ${CMAKE_COMMAND} -E env SHAPES_UPDATE_GOLDENS=1 $<TARGET_FILE:golden_test> --gtest_brief=1
  DEPENDS golden_test
  COMMENT "Rewriting tests/out from tests/in"
  USES_TERMINAL)
