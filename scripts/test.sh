#!/usr/bin/env bash
# Installs, builds and runs every test: the main build's CTest suite, the same
# suites under AddressSanitizer + UndefinedBehaviorSanitizer, and libFuzzer
# smoke runs on the front end and on the .shobj reader.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs="${SHAPES_JOBS:-2}"

echo "== build and test (RelWithDebInfo)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
ninja -C build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== build and test under ASan + UBSan"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSHAPES_SANITIZE=ON -DSHAPES_BENCH=OFF > /dev/null
ninja -C build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE tool

if [ -f compiler/front/fuzz/CMakeLists.txt ]; then
  echo "== libFuzzer smoke run on the front end"
  CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAPES_FUZZ=ON \
    -DSHAPES_FRONT_ONLY=ON > /dev/null
  ninja -C build-fuzz -j"$jobs" fuzz_front
  mkdir -p build-fuzz/corpus
  ./build-fuzz/compiler/front/fuzz/fuzz_front -runs=20000 -max_len=512 -timeout=5 \
    build-fuzz/corpus compiler/front/fuzz/corpus
  echo "== libFuzzer smoke run on the .shobj reader"
  ninja -C build-fuzz -j"$jobs" fuzz_shobj
  mkdir -p build-fuzz/shobj-corpus
  ./build-fuzz/runtime/object/fuzz/fuzz_shobj -runs=200000 -max_len=4096 -malloc_limit_mb=64 \
    -timeout=5 build-fuzz/shobj-corpus runtime/object/fuzz/corpus
fi
