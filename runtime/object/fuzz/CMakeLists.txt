# fuzz_shobj: libFuzzer over the .shobj reader (and, for what it accepts, the
# writer and the info report), with ASan and UBSan. Needs clang:
#   CXX=clang++ cmake -S . -B build-fuzz-object -G Ninja -DSHAPES_FUZZ=ON -DSHAPES_FRONT_ONLY=ON
#   ninja -C build-fuzz-object fuzz_shobj
#   mkdir -p /tmp/shobj-corpus   # new inputs go there, the seeds stay as committed
#   build-fuzz-object/runtime/object/fuzz/fuzz_shobj -runs=1000000 -max_len=4096 \
#       -malloc_limit_mb=8 /tmp/shobj-corpus runtime/object/fuzz/corpus
# The seeds: sample_2_0 and empty_2_0 are the tests' sample object and an
# empty one as the format 2.0 writer writes them, trimmed_2_2 the sample with
# trimmed domains (format 2.2; `update-shobj-seeds` writes them again;
# tests/object checks they are the writer's output); sample,
# empty, unknown_optional (format 1.0) and sample_1_1 (1.1) are older files,
# which tests/object checks are refused as such: keep them as they are.
# runtime/object/CMakeLists.txt adds this folder when SHAPES_FUZZ is on.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHAPES_FUZZ needs clang: configure with CXX=clang++")
endif()

# The object library is compiled again here, instrumented for coverage.
set(SHAPES_OBJECT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_executable(fuzz_shobj fuzz_shobj.cpp
  ${SHAPES_OBJECT_DIR}/format.cpp
  ${SHAPES_OBJECT_DIR}/validate.cpp
  ${SHAPES_OBJECT_DIR}/reader.cpp
  ${SHAPES_OBJECT_DIR}/writer.cpp
  ${SHAPES_OBJECT_DIR}/footprint.cpp)
target_link_libraries(fuzz_shobj PRIVATE shapes_runtime)
set(SHAPES_FUZZ_OBJECT_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
target_compile_options(fuzz_shobj PRIVATE ${SHAPES_FUZZ_OBJECT_FLAGS})
target_link_options(fuzz_shobj PRIVATE ${SHAPES_FUZZ_OBJECT_FLAGS})
