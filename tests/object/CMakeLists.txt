# .shobj tests: round trips, byte layout, footprint (roundtrip_test) and
# refusal of truncated, corrupted, foreign and hostile files (corruption_test).
add_executable(object_test roundtrip_test.cpp corruption_test.cpp allocation_probe.cpp)
target_link_libraries(object_test PRIVATE shapes_object GTest::gtest_main)
gtest_discover_tests(object_test)
