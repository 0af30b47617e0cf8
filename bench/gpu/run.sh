#!/usr/bin/env bash
# Headless GPU benchmark of the instancing player (bench/gpu/README.md):
# builds egl_bench if needed, looks for a GPU through EGL, and draws the
# samples on it, printing triangles/s and ms per frame. Without a GPU (no
# EGL device, or only software renderers such as llvmpipe) it says so and
# exits 0.
#
#   bench/gpu/run.sh [--build DIR] [--software] [egl_bench options] [MODEL.shape ...]
#
# --build DIR: the CMake build folder (default build-bench; configured
# RelWithDebInfo with Ninja if it does not exist). --software: draw on a
# software renderer too (to test the script; not GPU figures).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build="$root/build-bench"
args=()
software=0
while [ $# -gt 0 ]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --software) software=1; args+=("$1"); shift ;;
    *) args+=("$1"); shift ;;
    esac
done

nodes=$(ls /dev/nvidia[0-9]* /dev/dri/renderD* 2>/dev/null || true)
if [ -z "$nodes" ]; then
    echo "run.sh: no GPU device node (/dev/nvidia*, /dev/dri/renderD*)"
fi

exe="$build/bench/gpu/egl_bench"
if [ ! -x "$exe" ]; then
    if ! pkg-config --exists egl 2>/dev/null; then
        echo "run.sh: libEGL's development files are missing (Debian: apt-get install libegl-dev)"
        if [ -z "$nodes" ] && [ $software = 0 ]; then
            echo "run.sh: no GPU here: nothing measured"
            exit 0
        fi
        exit 1
    fi
    [ -f "$build/build.ninja" ] ||
        cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
    ninja -C "$build" egl_bench
fi

probe_args=(--probe)
[ $software = 0 ] || probe_args+=(--software)
set +e
"$exe" "${probe_args[@]}"
probe=$?
set -e
if [ $probe = 3 ] && [ $software = 0 ]; then
    echo "run.sh: no GPU here (only software renderers or no EGL device): nothing measured"
    exit 0
elif [ $probe != 0 ] && [ $probe != 3 ]; then
    echo "run.sh: egl_bench --probe failed (exit $probe)"
    exit $probe
fi

has_model=0
for a in "${args[@]+"${args[@]}"}"; do
    case "$a" in *.shape) has_model=1 ;; esac
done
if [ $has_model = 0 ]; then
    for s in sphere bottle speaker wheel0 wheel1 wheel2 tire flange gear; do
        args+=("$root/samples/$s.shape")
    done
fi
exec "$exe" "${args[@]}"
