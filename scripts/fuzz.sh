#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz (docs/RELIABILITY.md, Fuzzing): builds them with clang into
# ./build-fuzz (or $STEPMAP_FUZZ_BUILD_DIR), ASan + UBSan, and runs them.
#   scripts/fuzz.sh [TARGET|all] [SECONDS]   fuzz TARGET (fuzz_c3d, ...; all: each in turn) for
#                                            SECONDS each (default 60), until the first finding
#   scripts/fuzz.sh --ci                     the deterministic run of .ci/run (below)
#   scripts/fuzz.sh --list                   the targets
# Each target starts from its checked-in seeds, tests/fuzz/corpus/TARGET and
# tests/fuzz/regressions/TARGET, which it only reads: they are copied into build-fuzz/corpus/TARGET,
# where what the fuzzer finds new is kept from one run to the next. A finding (crash, sanitizer
# report, time-out, allocation past the limits) is written to build-fuzz/findings/TARGET/; once
# fixed, copy it into tests/fuzz/regressions/TARGET/ so every later run replays it.
#
# --ci, per target: replay the corpus and the regressions (-runs=0), then RUNS mutations from a
# fixed seed (-runs=$STEPMAP_FUZZ_CI_RUNS, default 2000, -seed=1) starting from an empty scratch
# corpus, so a run depends on the tree alone. Any finding fails the run (exit 1), with the
# target's log printed; one line per target otherwise.
#
# Limits on every run: -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 (seconds per input).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

usage() {
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

targets=()
for source in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$source" .cpp)"); done

mode=run
target=all
seconds=60
case "${1:-}" in
  --ci) mode=ci ;;
  --list) printf '%s\n' "${targets[@]}"; exit 0 ;;
  -h|--help) usage ;;
  "") ;;
  -*) echo "fuzz.sh: unknown option '$1'" >&2; usage ;;
  *)
    target=$1
    seconds=${2:-60}
    if ! [[ $seconds =~ ^[1-9][0-9]*$ ]]; then
      echo "fuzz.sh: SECONDS must be a positive integer, not '$seconds'" >&2
      exit 2
    fi
    if [ "$target" != all ] && [ ! -f "tests/fuzz/$target.cpp" ]; then
      echo "fuzz.sh: no target '$target' (scripts/fuzz.sh --list)" >&2
      exit 2
    fi
    ;;
esac
[ "$mode" = ci ] || [ $# -le 2 ] || usage
[ "$target" = all ] || targets=("$target")

scripts/install-deps.sh
build_dir=${STEPMAP_FUZZ_BUILD_DIR:-build-fuzz}
case "$build_dir" in /*) ;; *) build_dir=$root/$build_dir ;; esac

# clang for libFuzzer; -O1 -g as libFuzzer's documentation builds, with assertions kept (no
# NDEBUG): a failed assertion is a finding. build.sh adds Ninja and ccache when present.
start=$(date +%s)
CC=clang CXX=clang++ STEPMAP_BUILD_DIR=$build_dir scripts/build.sh -DSTEPMAP_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g"
echo "fuzz.sh: $build_dir built in $(($(date +%s) - start)) s"

# The readers' scratch files (tests/fuzz/fuzz_support.h) go under the build tree, where a crash's
# leftovers do no harm.
export TMPDIR=$build_dir/tmp
mkdir -p "$TMPDIR"
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
limits=(-rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10)

# The seeds of a target: those of its corpus and regression folders that exist.
seed_dirs() {
  local d
  for d in "$root/tests/fuzz/corpus/$1" "$root/tests/fuzz/regressions/$1"; do
    [ -d "$d" ] && echo "$d"
  done
  return 0
}

if [ "$mode" = run ]; then
  for t in "${targets[@]}"; do
    work=$build_dir/corpus/$t
    findings=$build_dir/findings/$t/
    mkdir -p "$work" "$findings"
    mapfile -t seeds < <(seed_dirs "$t")
    for d in "${seeds[@]}"; do
      cp -n "$d"/* "$work"/ 2>/dev/null || true  # an empty folder has nothing to copy
    done
    echo "fuzz.sh: $t for $seconds s (corpus $work, findings $findings)"
    "$build_dir/tests/fuzz/$t" "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 \
      -artifact_prefix="$findings" "$work"
  done
  exit 0
fi

# --ci
runs=${STEPMAP_FUZZ_CI_RUNS:-2000}
logs=$build_dir/logs
mkdir -p "$logs"
failed=()
for t in "${targets[@]}"; do
  bin=$build_dir/tests/fuzz/$t
  scratch=$build_dir/ci-corpus/$t
  findings=$build_dir/findings/$t/
  log=$logs/$t.log
  rm -rf "$scratch"
  mkdir -p "$scratch" "$findings"
  mapfile -t seeds < <(seed_dirs "$t")
  count=0
  [ ${#seeds[@]} -eq 0 ] || count=$(find "${seeds[@]}" -type f ! -name .gitkeep | wc -l)
  t0=$(date +%s)
  # libFuzzer writes new inputs into its first folder only: the scratch one, never the seeds.
  if ! "$bin" "${limits[@]}" -runs=0 -artifact_prefix="$findings" "$scratch" "${seeds[@]}" \
      >"$log" 2>&1; then
    echo "fuzz.sh: $t: FINDING replaying its $count seed and regression input(s) (log: $log)"
    tail -n 80 "$log"
    failed+=("$t")
    continue
  fi
  if ! "$bin" "${limits[@]}" -runs="$runs" -seed=1 -artifact_prefix="$findings" "$scratch" \
      "${seeds[@]}" >>"$log" 2>&1; then
    echo "fuzz.sh: $t: FINDING in $runs mutations from seed 1 (log: $log; input in $findings)"
    tail -n 80 "$log"
    failed+=("$t")
    continue
  fi
  echo "fuzz.sh: $t: ok: $count input(s) replayed, $runs runs from seed 1, no finding" \
    "($(($(date +%s) - t0)) s)"
done
echo "fuzz.sh: --ci: ${#targets[@]} target(s), ${#failed[@]} with a finding," \
  "$(($(date +%s) - start)) s in all"
[ ${#failed[@]} -eq 0 ] || { echo "fuzz.sh: findings in: ${failed[*]}" >&2; exit 1; }
