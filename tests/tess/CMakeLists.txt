# Sampling triangles and instance meshes (runtime/tess): counts against the
# stated formula, and shared edges bit-identical from both sides.
add_executable(tess_test tess_test.cpp)
target_link_libraries(tess_test PRIVATE shapes_tess GTest::gtest_main)
gtest_discover_tests(tess_test)
