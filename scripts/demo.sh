#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install what is missing, build, run `stepmap demo`.
# Arguments are passed to `stepmap demo` (default output folder: ./stepmap-demo).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
exec "${STEPMAP_BUILD_DIR:-build}/apps/stepmap" demo "$@"
