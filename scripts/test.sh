#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install what is missing, build, run every test.
# Tests that need Vulkan use the validation layer and fail on any validation error. Without a
# Vulkan device they skip visibly, unless STEPMAP_REQUIRE_VULKAN=1 (CI), which makes that a failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
build_args=()
[ "${CI:-}" = "true" ] && build_args+=(-DSTEPMAP_WERROR=ON)
scripts/build.sh "${build_args[@]}"

jobs=$(nproc)
# llvmpipe starts LP_NUM_THREADS threads per device: one per test process keeps ctest -j$(nproc)
# within the cores instead of oversubscribing them.
export LP_NUM_THREADS=${LP_NUM_THREADS:-1}
cd "${STEPMAP_BUILD_DIR:-build}"
ctest --output-on-failure -j "$jobs" --timeout 900
