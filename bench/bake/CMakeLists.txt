# bake_bench (bench/bake/README.md): runs `shapesc bake --json` of this build
# on every sample, tabulates the reports beside the paper's Table 1 and the
# issue's aims, and draws the region histograms (paper Figs. 10 and 11) as a
# PNG through libpng (Debian: libpng-dev). Not a test: nothing here is
# registered with ctest, and building it runs nothing. Not in `all` either
# (the knob drivers compile two samples' generated code): `ninja bake_bench`
# builds it with shapesc and the drivers.
find_package(PNG REQUIRED)

add_executable(bake_bench EXCLUDE_FROM_ALL bake_bench.cpp plot.cpp)
target_link_libraries(bake_bench PRIVATE PNG::PNG shapes_object)
add_dependencies(bake_bench shapesc)

# The proof-depth knob (bake::Options::max_proof_depth): one bench-only
# driver per sample (knob.cpp) is compiled against that sample's generated
# code and bakes once per depth in one process.
set(SHAPES_BAKE_BENCH_KNOB_SAMPLES "speaker;wheel0;wheel1" CACHE STRING
    "Samples (stems in samples/) that bake_bench measures the max_proof_depth knob on")
set(KNOB_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB_RECURSE SHAPES_STDLIB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/*.shape)
set(KNOB_PATHS)
foreach(sample IN LISTS SHAPES_BAKE_BENCH_KNOB_SAMPLES)
  set(src ${PROJECT_SOURCE_DIR}/samples/${sample}.shape)
  add_custom_command(
    OUTPUT ${KNOB_GEN}/${sample}.hpp ${KNOB_GEN}/${sample}_iv.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${KNOB_GEN}
    COMMAND shapesc compile ${src} --target cpp --module ${sample} -o ${KNOB_GEN}/${sample}.hpp
    COMMAND shapesc compile ${src} --target cpp-interval --module ${sample}
            -o ${KNOB_GEN}/${sample}_iv.hpp
    DEPENDS shapesc ${src} ${SHAPES_STDLIB_FILES}
    COMMENT "shapesc: generating C++ point and interval code for bake_knob_${sample}")
  add_executable(bake_knob_${sample} EXCLUDE_FROM_ALL knob.cpp ${KNOB_GEN}/${sample}.hpp ${KNOB_GEN}/${sample}_iv.hpp)
  target_compile_definitions(bake_knob_${sample} PRIVATE
    SHAPES_KNOB_POINT_HEADER="${KNOB_GEN}/${sample}.hpp"
    SHAPES_KNOB_INTERVAL_HEADER="${KNOB_GEN}/${sample}_iv.hpp"
    SHAPES_KNOB_NS=shapes_gen::${sample}
    SHAPES_KNOB_SAMPLE="${sample}")
  # As shapesc bake builds the bake program: -O1, interval flags; no debug
  # information for the tens of thousands of generated lines.
  target_compile_options(bake_knob_${sample} PRIVATE ${SHAPES_INTERVAL_FLAGS} -O1 -g0)
  target_link_libraries(bake_knob_${sample} PRIVATE shapes_bake shapes_object Threads::Threads)
  add_dependencies(bake_bench bake_knob_${sample})
  list(APPEND KNOB_PATHS "${sample}=$<TARGET_FILE:bake_knob_${sample}>")
endforeach()
list(JOIN KNOB_PATHS "," KNOB_PATHS_JOINED)

target_compile_definitions(bake_bench PRIVATE
  SHAPES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAPES_BAKE_BENCH_SHAPESC="$<TARGET_FILE:shapesc>"
  SHAPES_BAKE_BENCH_KNOBS="${KNOB_PATHS_JOINED}"
  SHAPES_BAKE_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
