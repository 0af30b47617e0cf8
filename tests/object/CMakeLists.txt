# .shobj tests: round trips, byte layout, footprint (roundtrip_test) and
# refusal of truncated, corrupted, foreign and hostile files (corruption_test).
add_executable(object_test roundtrip_test.cpp corruption_test.cpp allocation_probe.cpp)
target_link_libraries(object_test PRIVATE shapes_object GTest::gtest_main)
gtest_discover_tests(object_test)
# A file written by the format 1.0 writer, read by the compatibility test.
target_compile_definitions(object_test PRIVATE
  SHAPES_SHOBJ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/runtime/object/fuzz/corpus")
