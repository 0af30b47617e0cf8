# `shapesc render` as a user runs it: headless through OSMesa (llvmpipe), the
# images compared with reviewed golden images under a stated tolerance
# (render_test.cpp). `update-render-goldens` rewrites the golden images
# (review them before committing); `update-goldens` runs it too. Labelled
# tool: Mesa's JIT is slow and reports leaks under the sanitizers.
add_executable(render_test render_test.cpp)
target_link_libraries(render_test PRIVATE shapes_player GTest::gtest_main)
target_compile_definitions(render_test PRIVATE SHAPESC_PATH="$<TARGET_FILE:shapesc>"
  SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAPES_RENDER_OUT="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(render_test shapesc)
gtest_discover_tests(render_test PROPERTIES LABELS tool TIMEOUT 120)
add_custom_target(update-render-goldens
  COMMAND ${CMAKE_COMMAND} -E env SHAPES_UPDATE_GOLDENS=1 $<TARGET_FILE:render_test>
    --gtest_filter=RenderGolden.* --gtest_brief=1
  DEPENDS render_test
  COMMENT "Rewriting tests/render/golden"
  USES_TERMINAL)
add_dependencies(update-goldens update-render-goldens)
