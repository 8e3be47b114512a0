#!/usr/bin/env bash
# stepmap as a package, used the way a user uses it (docs/API.md): installs the build into a
# scratch prefix, builds examples/online_mapping against that prefix only, maps a simulated
# recording through it and compares its maps cell for cell with `stepmap map depth` and
# `stepmap map camera` on the same recording (the installed program). Then the installed
# `stepmap conformance` with validation on, reading the recorded cases from the prefix, and
# `stepmap bench report` on two runs of the installed stepmap_bench, drawing with the prefix's
# chart script, and a short `stepmap demo` drawing its charts with the prefix's. Then the Python
# package's tests, against the prefix only, when the build has the Python module. Exits non-zero
# on any difference.
#   STEPMAP_BUILD_DIR   the build to install (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${STEPMAP_BUILD_DIR:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build_dir" --prefix "$prefix" >"$work/install.log"
echo "check_install: installed into a scratch prefix ($(find "$prefix" -type f | wc -l) files)"

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S examples/online_mapping -B "$work/example" "${generator[@]}" "${launcher[@]}" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  >"$work/example.log"
grep -q "stepmap_DIR:PATH=$prefix/" "$work/example/CMakeCache.txt" ||
  { echo "check_install: the example did not find stepmap in the prefix" >&2; exit 1; }
cmake --build "$work/example" >>"$work/example.log" || { cat "$work/example.log" >&2; exit 1; }
echo "check_install: examples/online_mapping built against the prefix"

stepmap=$prefix/bin/stepmap
"$stepmap" --quiet sim --scene lab --frames 12 --seed 8 --out "$work/rec" >/dev/null
cat >"$work/classes.yaml" <<'YAML'
classes:
  - {name: red, y: [40, 140], u: [80, 125], v: [175, 255]}
  - {name: blue, y: [20, 120], u: [150, 255], v: [60, 130]}
YAML
"$work/example/online_mapping" "$work/rec" "$work/classes.yaml" "$work/online"
"$stepmap" --quiet map depth --recording "$work/rec" --sensor depth --ply - --out "$work/depth" >/dev/null
"$stepmap" --quiet map camera --recording "$work/rec" --classes "$work/classes.yaml" \
  --out "$work/camera" >/dev/null
same() {
  cmp "$1" "$2" || { echo "check_install: $1 and $2 differ" >&2; exit 1; }
}
ls "$work"/online
for f in "$work"/depth/height.yaml "$work"/depth/height.tiff "$work"/camera/occupancy.yaml \
  "$work"/camera/occupancy.pgm; do
  same "$f" "$work/online/$(basename "$f")"
done
echo "check_install: the example's maps equal map depth's and map camera's, cell for cell"

# The installed conformance command: every kernel passes under the validation layer, with the
# recorded cases found in the prefix (not in the source tree the program was built from).
"$stepmap" --quiet conformance --validate --cases 2 --json "$work/conformance.json" >/dev/null ||
  { echo "check_install: stepmap conformance failed" >&2; exit 1; }
/usr/bin/python3 - "$work/conformance.json" "$prefix/share/stepmap/conformance" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
assert report["pass"] and report["validation"]["on"] and report["validation"]["clean"], report
assert report["recorded_cases_folder"] == sys.argv[2], report["recorded_cases_folder"]
assert sum(k["recorded_cases"] for k in report["kernels"]) > 0
PY
echo "check_install: stepmap conformance passes with validation, recorded cases from the prefix"

# The installed benchmark program and report: two short runs, a table and a chart per family.
if [ -x "$prefix/bin/stepmap_bench" ]; then
  for run in a b; do
    "$prefix/bin/stepmap_bench" --benchmark_filter='device/copy/1M|warp/(vulkan|opencv)/200' \
      --benchmark_min_time=0.05 --benchmark_out="$work/bench_$run.json" \
      --benchmark_out_format=json >"$work/bench_$run.log" 2>&1 ||
      { cat "$work/bench_$run.log" >&2; echo "check_install: stepmap_bench failed" >&2; exit 1; }
  done
  "$stepmap" --quiet bench report "$work/bench_a.json" "$work/bench_b.json" --label before \
    --label after --out "$work/report" >/dev/null
  for f in report.md warp.png device.png; do
    [ -s "$work/report/$f" ] || { echo "check_install: bench report wrote no $f" >&2; exit 1; }
  done
  echo "check_install: stepmap bench report drew $(ls "$work"/report/*.png | wc -l) charts"
else
  echo "check_install: SKIPPED the benchmark report: this build has no stepmap_bench"
fi

# The installed demo's charts along the run, drawn with the prefix's run_chart.py (a short run,
# which stops at its step limit: exit 1).
[ -s "$prefix/share/stepmap/run_chart.py" ] || { echo "check_install: no run_chart.py" >&2; exit 1; }
"$stepmap" --quiet demo --steps 2 --expansions 20000 --no-video --out "$work/demo" >/dev/null ||
  [ $? -eq 1 ] || { echo "check_install: stepmap demo failed" >&2; exit 1; }
for f in charts_stages.png charts_plans.png charts_clearance.png; do
  [ -s "$work/demo/$f" ] || { echo "check_install: stepmap demo drew no $f" >&2; exit 1; }
done
echo "check_install: stepmap demo drew its charts"

if [ -d "$prefix/lib/python3/dist-packages/stepmap" ]; then
  PYTHONPATH=$prefix/lib/python3/dist-packages STEPMAP_PREFIX=$prefix STEPMAP_RECORDING=$work/rec \
    /usr/bin/python3 -m pytest -q -p no:cacheprovider python/tests
fi

# The Debian package of the same install: unpacked into a scratch root, its program runs.
(cd "$build_dir" && cpack -G DEB -B "$work/deb" >"$work/cpack.log") ||
  { cat "$work/cpack.log" >&2; exit 1; }
deb=$(ls "$work"/deb/stepmap_*.deb)
dpkg-deb --field "$deb" Depends | grep -q libvulkan ||
  { echo "check_install: $deb declares no Vulkan dependency" >&2; exit 1; }
dpkg -x "$deb" "$work/root"
"$work/root/usr/bin/stepmap" --version
echo "check_install: $(basename "$deb") unpacks and runs"
