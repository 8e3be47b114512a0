#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install what is missing, build, run every test.
# Tests that need Vulkan use the validation layer and fail on any validation error. Without a
# Vulkan device they skip visibly, unless STEPMAP_REQUIRE_VULKAN=1 (CI), which makes that a failure.
#   STEPMAP_SANITIZE=1   build into build-asan with AddressSanitizer + UndefinedBehaviorSanitizer,
#                        and run every test but those labelled `long` (tests/CMakeLists.txt)
#   STEPMAP_SANITIZE_LONG=1   with STEPMAP_SANITIZE=1, run the long ones too (12 more minutes on
#                        two cores)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

build_args=()
ctest_args=()
[ "${CI:-}" = "true" ] && build_args+=(-DSTEPMAP_WERROR=ON)
if [ "${STEPMAP_SANITIZE:-0}" = "1" ]; then
  export STEPMAP_BUILD_DIR=${STEPMAP_BUILD_DIR:-build-asan}
  build_args+=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTEPMAP_SANITIZE=address,undefined -DSTEPMAP_BUILD_BENCH=OFF
              -DSTEPMAP_BUILD_PYTHON=OFF)
  # Leak checking stays off: the Vulkan driver and layer are dlopen'ed and unloaded before exit, so
  # their allocations show up as leaks from "<unknown module>" that cannot be attributed or fixed.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  if [ "${STEPMAP_SANITIZE_LONG:-0}" != "1" ]; then
    ctest_args+=(-LE long)
    echo "scripts/test.sh: sanitizer pass leaves out the tests labelled long" \
      "(STEPMAP_SANITIZE_LONG=1 runs them)"
  fi
fi
scripts/build.sh "${build_args[@]}"

jobs=$(nproc)
# llvmpipe starts LP_NUM_THREADS threads per device: one per test process keeps ctest -j$(nproc)
# within the cores instead of oversubscribing them.
export LP_NUM_THREADS=${LP_NUM_THREADS:-1}
cd "${STEPMAP_BUILD_DIR:-build}"
ctest --output-on-failure -j "$jobs" --timeout 900 "${ctest_args[@]}"
