# `shapesc bake` and `shapesc info` as a user runs them: the tests start the
# shapesc of this build, which compiles and runs a bake program per model
# (a few seconds each), so they are labelled `bake`.
add_executable(cli_bake_test cli_bake_test.cpp)
target_link_libraries(cli_bake_test PRIVATE shapes_object GTest::gtest_main)
target_compile_definitions(cli_bake_test PRIVATE SHAPESC_PATH="$<TARGET_FILE:shapesc>"
  SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_bake_test shapesc)
gtest_discover_tests(cli_bake_test PROPERTIES LABELS bake TIMEOUT 300)

# Certification holds in practice on the samples: the whole bake, then 10^5
# parameter values sampled over all convergence regions, each run by Newton
# from its stored start point as at run time and then proven (a unique root
# within 1e-12 of the result, |F| <= 1e-12 of the model's size). Exit 0 only
# when every pair is certified and every sample passes. Minutes under the
# sanitizers, so they run in the main build only (label tool).
foreach(sample speaker wheel0 wheel1 wheel2 tire flange gear)
  add_test(NAME bake.sample.${sample}
    COMMAND shapesc bake ${PROJECT_SOURCE_DIR}/samples/${sample}.shape
            -o ${CMAKE_CURRENT_BINARY_DIR}/${sample}.shobj
            --json ${CMAKE_CURRENT_BINARY_DIR}/${sample}.bake.json --verify 100000 --quiet)
  set_tests_properties(bake.sample.${sample} PROPERTIES LABELS "bake;tool" TIMEOUT 900)
endforeach()

# wheel2's geometry in small: one kidney slot through a conical web, whose
# arcs keep the web's profile parameter nearly constant (split planes through
# that range used to end in "face crossings unresolved": 8 of its pairs at
# 8538192). Certified, with 10^5 samples, in about 13 s.
add_test(NAME bake.scene.kidney_slot
  COMMAND shapesc bake ${CMAKE_CURRENT_SOURCE_DIR}/kidney_slot.shape
          -o ${CMAKE_CURRENT_BINARY_DIR}/kidney_slot.shobj
          --json ${CMAKE_CURRENT_BINARY_DIR}/kidney_slot.bake.json --verify 100000 --quiet)
set_tests_properties(bake.scene.kidney_slot PROPERTIES LABELS "bake;tool" TIMEOUT 900)

# wheel2's groove in small: a thin torus standing on a revolved hub face all
# the way round (its pair ended in "box budget exhausted" at 56d0b56, with
# 2e5 boxes per attempt as then and with 1e6 as now).
# Certified, with 10^5 samples, in about 15 s.
add_test(NAME bake.scene.groove
  COMMAND shapesc bake ${CMAKE_CURRENT_SOURCE_DIR}/groove.shape
          -o ${CMAKE_CURRENT_BINARY_DIR}/groove.shobj
          --json ${CMAKE_CURRENT_BINARY_DIR}/groove.bake.json --verify 100000 --quiet)
set_tests_properties(bake.scene.groove PROPERTIES LABELS "bake;tool" TIMEOUT 900)
