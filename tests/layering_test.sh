#!/usr/bin/env bash
# The layering check passes on the tree, and fails on a copy of it with a planted include and a
# planted link that break scripts/layers.txt, with an include written without its stepmap/ root,
# with a public header that includes a private one, and with a shader that has no wrapper or
# oracle.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
python3 "$root/scripts/check_layers.py" "$root"
copy=$(mktemp -d)
trap 'rm -rf "$copy"' EXIT
for d in scripts base core runtime shaders kernels reference sim planner localize calib mapping loop apps; do
  [ -d "$root/$d" ] && cp -r "$root/$d" "$copy/"
done

# expect_caught WHAT PATTERN: the check on the copy fails, saying PATTERN.
expect_caught() {
  local out
  if out=$(python3 "$copy/scripts/check_layers.py" "$copy" 2>&1); then
    echo "layering_test: $1 passed the check" >&2
    exit 1
  fi
  grep -q "$2" <<<"$out" || { echo "$out" >&2; exit 1; }
}

echo '#include "stepmap/sim/scene.h"' >> "$copy/planner/footstep.h"
expect_caught "a planner/ include of sim/" 'planner/footstep.h:.*may not include stepmap/sim/scene.h'
sed -i '$d' "$copy/planner/footstep.h"

echo '#include "core/pose.h"' >> "$copy/planner/footstep.h"
expect_caught "an include without the stepmap/ root" 'planner/footstep.h:.*write core/pose.h as'
sed -i '$d' "$copy/planner/footstep.h"

echo '#include "stepmap/runtime/frame.h"' >> "$copy/mapping/map_builder.h"
expect_caught "a public header including a private one" 'map_builder.h:.*not in scripts/public_headers'
sed -i '$d' "$copy/mapping/map_builder.h"

echo 'target_link_libraries(stepmap_reference PUBLIC stepmap_kernels)' >> "$copy/reference/CMakeLists.txt"
expect_caught "reference/ linking kernels/" 'reference/ may not link stepmap_kernels'
sed -i '$d' "$copy/reference/CMakeLists.txt"

echo '#version 450' > "$copy/shaders/new_kernel.comp"
expect_caught "a shader without its wrapper and oracle" 'no kernels/new_kernel.h'
echo "layering_test: the check passes the tree and fails the five planted violations"
