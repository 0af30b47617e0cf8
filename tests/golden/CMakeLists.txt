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

# Every C++ golden compiles on its own, warning-free, as a host application
# would include it: point code with the standard library only (C++17), interval
# code with the runtime's interval header and the interval flags.
file(GLOB SHAPES_GOLDEN_CPP CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/out/cpp/*.hpp)
foreach(header ${SHAPES_GOLDEN_CPP})
  get_filename_component(name ${header} NAME_WE)
  add_test(NAME compile.cpp.${name}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Werror -fsyntax-only -include ${header} -x c++ /dev/null)
  set_tests_properties(compile.cpp.${name} PROPERTIES LABELS tool)
endforeach()
file(GLOB SHAPES_GOLDEN_IV CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/out/cpp-interval/*.hpp)
foreach(header ${SHAPES_GOLDEN_IV})
  get_filename_component(name ${header} NAME_WE)
  add_test(NAME compile.cpp-interval.${name}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -Wall -Wextra -Werror -fsyntax-only -frounding-math
            -ffp-contract=off -I${PROJECT_SOURCE_DIR}/runtime/include -include ${header} -x c++ /dev/null)
  set_tests_properties(compile.cpp-interval.${name} PROPERTIES LABELS tool)
endforeach()
