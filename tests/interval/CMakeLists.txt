# Interval arithmetic tests. interval_mpfi_test checks every operation (and the
# centred forms of shapes/taylor.hpp) against
# MPFI/MPFR; interval_contract_test checks the guard, the self-test and the
# documented edge semantics; interval_unflagged_test shows that the self-test
# catches a build without -frounding-math. Assertions stay on in all of them
# (-UNDEBUG), so every operation also checks that a guard is alive.
find_path(MPFI_INCLUDE_DIR mpfi.h)
find_library(MPFI_LIBRARY mpfi)
find_library(MPFR_LIBRARY mpfr)
find_library(GMP_LIBRARY gmp)

add_executable(interval_contract_test contract_test.cpp)
target_link_libraries(interval_contract_test PRIVATE shapes_runtime GTest::gtest_main)
target_compile_options(interval_contract_test PRIVATE ${SHAPES_INTERVAL_FLAGS} -UNDEBUG)
gtest_discover_tests(interval_contract_test)

add_executable(interval_unflagged_test unflagged_test.cpp)
target_link_libraries(interval_unflagged_test PRIVATE shapes_runtime GTest::gtest_main)
gtest_discover_tests(interval_unflagged_test)

if(MPFI_INCLUDE_DIR AND MPFI_LIBRARY AND MPFR_LIBRARY AND GMP_LIBRARY)
  add_executable(interval_mpfi_test arithmetic_test.cpp elementary_test.cpp trig_test.cpp
    taylor_test.cpp)
  target_include_directories(interval_mpfi_test PRIVATE ${MPFI_INCLUDE_DIR})
  target_link_libraries(interval_mpfi_test PRIVATE shapes_runtime GTest::gtest_main
    ${MPFI_LIBRARY} ${MPFR_LIBRARY} ${GMP_LIBRARY})
  target_compile_options(interval_mpfi_test PRIVATE ${SHAPES_INTERVAL_FLAGS} -UNDEBUG)
  gtest_discover_tests(interval_mpfi_test DISCOVERY_TIMEOUT 30)
else()
  message(WARNING "MPFI, MPFR or GMP not found: interval_mpfi_test is not built (apt-get install libmpfi-dev)")
endif()
