#!/usr/bin/env bash
# The recorded conformance cases the repository ships (conformance/cases/) are those the
# simulator records today: a fresh `stepmap sim` recording, made into cases by
# stepmap_make_recorded_cases, gives the same files (recorded_cases_compare.py: byte for byte, or
# within the simulator's floating-point differences between CPUs). So the cases' provenance is
# checked, and a change to the simulator or a reader that would silently change them is seen.
#   recorded_cases_test.sh STEPMAP MAKE_RECORDED_CASES CASES_DIR
set -euo pipefail
stepmap=$1 make=$2 cases=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/recorded_cases.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$stepmap" sim --scene lab --frames 2 --seed 8 --out "$work/rec" --quiet
"$make" "$work/rec" "$work/cases" >/dev/null
status=0
for f in "$cases"/*.case; do
  name=$(basename "$f")
  if [ ! -f "$work/cases/$name" ] ||
    ! python3 "$(dirname "$0")/recorded_cases_compare.py" "$f" "$work/cases/$name"; then
    echo "recorded_cases: $name differs from what the simulator records now" >&2
    status=1
  fi
done
made=$(ls "$work/cases" | wc -l)
shipped=$(ls "$cases"/*.case | wc -l)
if [ "$made" != "$shipped" ]; then
  echo "recorded_cases: $made cases made, $shipped shipped" >&2
  status=1
fi
[ $status = 0 ] && echo "recorded_cases: the $shipped shipped cases are those the simulator records"
exit $status
