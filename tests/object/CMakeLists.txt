# .shobj tests: round trips, byte layout, footprint (roundtrip_test),
# refusal of truncated, corrupted, foreign and hostile files (corruption_test)
# and the trimmed domains' sections, both ways (trim_test).
add_executable(object_test roundtrip_test.cpp corruption_test.cpp trim_test.cpp
  allocation_probe.cpp)
target_link_libraries(object_test PRIVATE shapes_object GTest::gtest_main)
gtest_discover_tests(object_test)
# The fuzz seeds: format 1.x files (refused as older) and the format 2 ones,
# which `update-shobj-seeds` writes again from the tests' samples.
target_compile_definitions(object_test PRIVATE
  SHAPES_SHOBJ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/runtime/object/fuzz/corpus")
add_custom_target(update-shobj-seeds
  COMMAND ${CMAKE_COMMAND} -E env SHAPES_UPDATE_SEEDS=1 $<TARGET_FILE:object_test>
          --gtest_filter=ShobjCompatibility.Format2SeedsAreTheWritersOutput --gtest_brief=1
  DEPENDS object_test
  COMMENT "Rewriting runtime/object/fuzz/corpus/*_2_0.shobj and trimmed_2_2.shobj"
  USES_TERMINAL)
