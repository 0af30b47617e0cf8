# fuzz_front: libFuzzer over the whole front end (lex, parse, import the
# stdlib, resolve, evaluate, lower), with ASan and UBSan. Needs clang:
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSHAPES_FUZZ=ON -DSHAPES_FRONT_ONLY=ON
#   ninja -C build-fuzz fuzz_front
#   build-fuzz/compiler/front/fuzz/fuzz_front -runs=1000000 -max_len=512 -timeout=5 \
#       -dict=compiler/front/fuzz/shapes.dict \
#       compiler/front/fuzz/corpus
# compiler/CMakeLists.txt adds this folder when SHAPES_FUZZ is on.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHAPES_FUZZ needs clang: configure with CXX=clang++")
endif()

# The front end and the graph are compiled again here, instrumented for
# coverage; the libraries of the normal build stay uninstrumented.
file(GLOB SHAPES_FUZZ_FRONT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/../*.cpp)
add_executable(fuzz_front fuzz_front.cpp ${SHAPES_FUZZ_FRONT_SOURCES}
  ${CMAKE_CURRENT_SOURCE_DIR}/../../ir/graph.cpp)
target_include_directories(fuzz_front PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(SHAPES_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
target_compile_options(fuzz_front PRIVATE ${SHAPES_FUZZ_FLAGS})
target_link_options(fuzz_front PRIVATE ${SHAPES_FUZZ_FLAGS})
get_filename_component(SHAPES_FUZZ_STDLIB ${CMAKE_CURRENT_SOURCE_DIR}/../../../stdlib ABSOLUTE)
target_compile_definitions(fuzz_front PRIVATE SHAPES_STDLIB_DIR="${SHAPES_FUZZ_STDLIB}")
