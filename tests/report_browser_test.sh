#!/usr/bin/env bash
# report.html in a real browser (Debian's chromium, headless): a short demo run's page opens from
# its folder with no server, logs no script or load error, its video loads with the duration of
# the frames the run wrote (4 a second), and a screenshot of it is not blank. Without chromium it
# skips visibly (exit 77), and fails where CI asks for everything.
#   tests/report_browser_test.sh STEPMAP_BINARY
set -euo pipefail
stepmap=$1
chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  if [ "${CI:-}" = "true" ]; then echo "report_browser_test: no chromium in CI" >&2; exit 1; fi
  echo "report_browser_test: SKIPPED: no chromium (apt-get install chromium)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
set +e
"$stepmap" --quiet demo --seed 1 --steps 6 --expansions 20000 --out "$work/demo" >"$work/demo.log" 2>&1
code=$?
set -e
if [ "$code" -gt 1 ]; then cat "$work/demo.log" >&2; exit 1; fi
page="file://$work/demo/report.html"
browse() {
  timeout 120 "$chromium" --headless=new --no-sandbox --disable-gpu --no-first-run \
    --user-data-dir="$work/profile" --autoplay-policy=no-user-gesture-required \
    --virtual-time-budget=15000 "$@" "$page"
}
browse --enable-logging=stderr --v=0 --dump-dom >"$work/dom.html" 2>"$work/console.log"
attr() { grep -o "data-$1=\"[^\"]*\"" "$work/dom.html" | head -1 | cut -d'"' -f2; }
fail() { echo "report_browser_test: $*" >&2; exit 1; }
[ "$(attr page-errors)" = "0" ] || fail "the page logged errors: $(attr page-errors)"
[ -z "$(attr video-error)" ] || fail "the video did not load: MediaError $(attr video-error)"
grep -q "Uncaught" "$work/console.log" && fail "a script error: $(grep Uncaught "$work/console.log")"
duration=$(attr video-duration)
frames=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['video_frames'])" \
  "$work/demo/footsteps.json")
[ -n "$duration" ] || fail "the video's metadata never loaded"
python3 - "$duration" "$frames" <<'PY' || fail "video duration $duration s for $frames frames"
import sys
duration, frames = float(sys.argv[1]), int(sys.argv[2])
sys.exit(0 if frames > 0 and abs(duration - frames / 4.0) <= 0.3 else 1)
PY
browse --window-size=1200,1800 --screenshot="$work/shot.png" >/dev/null 2>&1
python3 - "$work/shot.png" <<'PY' || fail "the screenshot is blank"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat = 8, b""
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    if kind == b"IDAT":
        idat += data[pos + 8:pos + 8 + n]
    pos += 12 + n
pixels = zlib.decompress(idat)
# A blank page is one colour: its filtered rows hold a handful of byte values.
sys.exit(0 if len(set(pixels)) > 64 else 1)
PY
echo "report_browser_test: report.html opened with no error; video ${duration} s for ${frames} frames; screenshot not blank"
