#!/usr/bin/env bash
# The layering check passes on the tree, and fails on a copy of it with a planted include and a
# planted link that break scripts/layers.txt, and with a shader that has no wrapper or oracle.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
python3 "$root/scripts/check_layers.py" "$root"
copy=$(mktemp -d)
trap 'rm -rf "$copy"' EXIT
for d in scripts base core runtime shaders kernels reference sim planner localize calib mapping loop apps; do
  [ -d "$root/$d" ] && cp -r "$root/$d" "$copy/"
done
echo '#include "sim/scene.h"' >> "$copy/planner/footstep.h"
if out=$(python3 "$copy/scripts/check_layers.py" "$copy" 2>&1); then
  echo "layering_test: a planner/ include of sim/ passed the check" >&2
  exit 1
fi
grep -q 'planner/footstep.h:.*may not include sim/scene.h' <<<"$out" || { echo "$out" >&2; exit 1; }
sed -i '$d' "$copy/planner/footstep.h"
echo 'target_link_libraries(stepmap_reference PUBLIC stepmap_kernels)' >> "$copy/reference/CMakeLists.txt"
if out=$(python3 "$copy/scripts/check_layers.py" "$copy" 2>&1); then
  echo "layering_test: reference/ linking kernels/ passed the check" >&2
  exit 1
fi
grep -q 'reference/ may not link stepmap_kernels' <<<"$out" || { echo "$out" >&2; exit 1; }
sed -i '$d' "$copy/reference/CMakeLists.txt"
echo '#version 450' > "$copy/shaders/new_kernel.comp"
if out=$(python3 "$copy/scripts/check_layers.py" "$copy" 2>&1); then
  echo "layering_test: a shader without its wrapper and oracle passed the check" >&2
  exit 1
fi
grep -q 'no kernels/new_kernel.h' <<<"$out" || { echo "$out" >&2; exit 1; }
echo "layering_test: the check passes the tree and fails the three planted violations"
