#!/usr/bin/env bash
# Installs the Debian 12 packages stepmap builds and tests with. Idempotent: it asks apt only for
# what is missing, so a machine that has everything pays one dpkg query and nothing else.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ccache python3
  # Vulkan: loader + headers, the CPU driver (lavapipe), validation layers, offline GLSL compiler
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools vulkan-tools
  # Geometry, images, ray casting
  libeigen3-dev libopencv-dev libembree-dev
  # Command line, config files, logging
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev
  # Tests and benchmarks; `stepmap bench report`'s charts (matplotlib) and before/after U test
  # (Google Benchmark's compare.py, which imports SciPy)
  libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib libbenchmark-tools python3-scipy
  # The Python module and its tests (for Debian's own python3); dpkg-dev for `cpack -G DEB`
  pybind11-dev python3-dev python3-numpy python3-pytest dpkg-dev
  # The browser test of the demo's report.html (tests/report_browser_test.sh)
  chromium
  # The fuzz targets (scripts/fuzz.sh): clang 14 and its runtime libraries (libclang_rt.fuzzer,
  # .asan, .ubsan)
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
