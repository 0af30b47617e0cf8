# Front-end tests: lexer, parser, evaluator, imports, diagnostics, and one test
# per tests/errors/*.shape (found at run time, so a new file is a new test).
file(GLOB SHAPES_FRONT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(front_tests ${SHAPES_FRONT_TEST_SOURCES})
target_link_libraries(front_tests PRIVATE shapes_front GTest::gtest_main)
target_compile_definitions(front_tests PRIVATE
  SHAPES_ERRORS_DIR="${PROJECT_SOURCE_DIR}/tests/errors"
  SHAPES_TESTS_IN_DIR="${PROJECT_SOURCE_DIR}/tests/in")
gtest_discover_tests(front_tests DISCOVERY_TIMEOUT 60)
