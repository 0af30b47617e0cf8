add_executable(ir_test graph_test.cpp derivative_test.cpp emitter_test.cpp backend_test.cpp)
target_link_libraries(ir_test PRIVATE shapes_back shapes_spirv GTest::gtest_main)
gtest_discover_tests(ir_test)
