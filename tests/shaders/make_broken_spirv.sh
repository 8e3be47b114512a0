#!/usr/bin/env bash
# Builds the test-only SPIR-V of a deliberately broken kernel for the conformance suite's own
# test: shaders/merge_heights.comp compiled as the build compiles it, then one instruction
# changed in its disassembly (the count update `count += n` becomes `count -= n`). Nothing of it
# is in the production shaders. Fails unless exactly one instruction was changed.
#   make_broken_spirv.sh GLSLANG SHADER_DIR OUT.spv
set -euo pipefail
glslang=$1 shader_dir=$2 out=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$glslang" -V --target-env vulkan1.1 -I"$shader_dir" -o "$work/good.spv" \
  "$shader_dir/merge_heights.comp" >/dev/null
spirv-dis "$work/good.spv" -o "$work/good.spvasm"
changed=$(grep -c 'OpIAdd %uint' "$work/good.spvasm" || true)
if [ "$changed" != 1 ]; then
  echo "make_broken_spirv: expected one 'OpIAdd %uint' in merge_heights, found $changed" >&2
  exit 1
fi
sed 's/OpIAdd %uint/OpISub %uint/' "$work/good.spvasm" > "$work/broken.spvasm"
spirv-as --target-env vulkan1.1 "$work/broken.spvasm" -o "$work/broken.spv"
spirv-val --target-env vulkan1.1 "$work/broken.spv"
mv "$work/broken.spv" "$out"
