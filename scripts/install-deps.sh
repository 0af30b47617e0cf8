#!/usr/bin/env bash
# Installs every Debian package the project builds, tests and benchmarks with.
# Idempotent; run as root (or through sudo) on Debian 12.
set -euo pipefail
packages=(
  build-essential cmake ninja-build git clang clang-format libclang-rt-14-dev
  glslang-dev glslang-tools spirv-tools libglm-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libmpfi-dev libmpfr-dev libgmp-dev
  libceres-dev libeigen3-dev libpng-dev libosmesa6-dev libcgal-dev
  libglfw3-dev xvfb xauth libgl1-mesa-dri libglx-mesa0
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
