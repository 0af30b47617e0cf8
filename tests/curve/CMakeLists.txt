# The run-time curve evaluator and cache, on hand-built CurveSets over the
# code shapesc generates for the scenes here (built by the shapesc just built).
set(CURVE_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB_RECURSE SHAPES_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.shape)
set(CURVE_SCENES two_spheres:two_spheres cross_cylinders:cross)
set(CURVE_HEADERS)
foreach(scene ${CURVE_SCENES})
  string(REPLACE ":" ";" parts ${scene})
  list(GET parts 0 file)
  list(GET parts 1 module)
  add_custom_command(
    OUTPUT ${CURVE_GEN}/${file}.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CURVE_GEN}
    COMMAND shapesc compile ${CMAKE_CURRENT_SOURCE_DIR}/${file}.shape --target cpp --module ${module}
            -o ${CURVE_GEN}/${file}.hpp
    DEPENDS shapesc ${CMAKE_CURRENT_SOURCE_DIR}/${file}.shape ${SHAPES_STDLIB_FILES}
    COMMENT "shapesc: generating C++ for the curve tests (${file})")
  list(APPEND CURVE_HEADERS ${CURVE_GEN}/${file}.hpp)
endforeach()
add_custom_target(curve_test_generated DEPENDS ${CURVE_HEADERS})

add_executable(curve_test curve_test.cpp cache_test.cpp)
add_dependencies(curve_test curve_test_generated)
target_include_directories(curve_test PRIVATE ${CURVE_GEN} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(curve_test PRIVATE shapes_runtime GTest::gtest_main)
gtest_discover_tests(curve_test DISCOVERY_TIMEOUT 60)

# The batch's bit-identity under Clang's floating-point rules (it contracts
# a * b + c into FMA by default, where the AVX-512 version has FMA; the
# generated code and the Newton headers switch that off by pragma): the same
# tests built with clang++ where there is one, over the headers generated
# above. A tool test: it compiles as it runs (about 30 s).
find_program(SHAPES_CLANGXX clang++)
if(SHAPES_CLANGXX)
  find_library(SHAPES_GTEST_LIB gtest)
  find_library(SHAPES_GTEST_MAIN_LIB gtest_main)
  if(SHAPES_GTEST_LIB AND SHAPES_GTEST_MAIN_LIB)
    set(clang_exe ${CMAKE_CURRENT_BINARY_DIR}/curve_test_clang)
    add_test(NAME curve_test.clang
      COMMAND sh -c "'${SHAPES_CLANGXX}' -std=c++20 -O2 -DNDEBUG -Wall -Wextra -Werror -I'${CURVE_GEN}' -I'${CMAKE_CURRENT_SOURCE_DIR}' -I'${PROJECT_SOURCE_DIR}/runtime/include' '${CMAKE_CURRENT_SOURCE_DIR}/curve_test.cpp' '${CMAKE_CURRENT_SOURCE_DIR}/cache_test.cpp' '${SHAPES_GTEST_MAIN_LIB}' '${SHAPES_GTEST_LIB}' -pthread -o '${clang_exe}' && '${clang_exe}'")
    set_tests_properties(curve_test.clang PROPERTIES LABELS tool)
  endif()
endif()
