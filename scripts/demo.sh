#!/usr/bin/env bash
# The main job: install what is needed, build, and compile the default sample
# (samples/wheel0.shape) to every target, printing what was produced.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
ninja -C build -j2 shapesc
sample="${1:-samples/wheel0.shape}"
./build/compiler/shapesc build "$sample" -o out
