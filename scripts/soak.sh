#!/usr/bin/env bash
# Soak test (issue 12): does memory stay flat over a long run?
#
#   1. `animate` FRAMES frames (default 10 000) at 64x48 with the GPU renderer, of two-pens
#      (looping: casters move every frame, so silhouettes and planes are rebuilt each frame);
#   2. the viewer for FRAMES frames at 64x48 under Xvfb (its own, unless DISPLAY is set).
#
# Each process's resident set (VmRSS, which on lavapipe also holds the "GPU" memory: its
# buffers and textures are host memory) is sampled every second. The first 20% of the samples
# are warm-up; the growth is the mean of the last 10% minus the mean of the 10% after warm-up.
# The run passes when the growth is at most 2 MB for both. Not a CI test: it takes minutes.
#
#   BIN=target/release/crepuscular FRAMES=10000 SCENE=two-pens bash scripts/soak.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BIN=${BIN:-target/release/crepuscular}
FRAMES=${FRAMES:-10000}
SCENE=${SCENE:-two-pens}
SIZE=${SIZE:-64x48}
LIMIT_KB=${LIMIT_KB:-2048}
if [ ! -x "$BIN" ]; then
    echo "soak: $BIN is missing; build it with cargo build --release" >&2
    exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"; [ -n "${xvfb_pid:-}" ] && kill "$xvfb_pid" 2>/dev/null || true' EXIT

# sample PID LOG: VmRSS in KiB once a second until the process ends.
sample() {
    while kill -0 "$1" 2>/dev/null; do
        awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null >>"$2" || true
        sleep 1
    done
}

# report NAME LOG SECONDS: the warm-up and final RSS, and the verdict.
report() {
    python3 - "$1" "$2" "$3" "$LIMIT_KB" <<'EOF'
import sys
name, log, seconds, limit = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
s = [int(x) for x in open(log).read().split()]
n = len(s)
if n < 20:
    print(f"{name}: only {n} RSS samples; run longer (FRAMES) to judge")
    sys.exit(0)
mean = lambda v: sum(v) / len(v)
base = mean(s[n // 5 : n // 5 + n // 10])
end = mean(s[-(n // 10):])
growth = end - base
verdict = "flat" if growth <= limit else "GROWS"
print(f"{name}: {n} samples over {seconds:.0f} s; RSS first {s[0]/1024:.1f} MB, after warm-up "
      f"{base/1024:.1f} MB, at the end {end/1024:.1f} MB, max {max(s)/1024:.1f} MB; growth "
      f"{growth/1024:+.2f} MB (limit {limit/1024:.0f} MB): {verdict}")
sys.exit(0 if growth <= limit else 1)
EOF
}

status=0
echo "soak: $BIN, $FRAMES frames of $SCENE at $SIZE"

start=$(date +%s)
"$BIN" animate "$SCENE" --renderer gpu --size "$SIZE" --frames "$FRAMES" --fps 24 \
    -o "$work/f-#####.png" 2>"$work/animate.err" &
pid=$!
sample "$pid" "$work/animate.rss"
wait "$pid" || { echo "soak: animate failed:"; tail -5 "$work/animate.err"; exit 1; }
report "animate (gpu)" "$work/animate.rss" "$(( $(date +%s) - start ))" || status=1
rm -f "$work"/f-*.png

if [ -z "${DISPLAY:-}" ]; then
    if ! command -v Xvfb >/dev/null; then
        echo "soak: no DISPLAY and no Xvfb; the viewer part is skipped"
        exit "$status"
    fi
    Xvfb -displayfd 3 -screen 0 640x480x24 3>"$work/display" 2>/dev/null &
    xvfb_pid=$!
    for _ in $(seq 50); do [ -s "$work/display" ] && break; sleep 0.1; done
    export DISPLAY=":$(cat "$work/display")"
fi
start=$(date +%s)
"$BIN" view "$SCENE" --size "$SIZE" --frames "$FRAMES" 2>"$work/view.err" >/dev/null &
pid=$!
sample "$pid" "$work/view.rss"
wait "$pid" || { echo "soak: view failed:"; tail -5 "$work/view.err"; exit 1; }
report "view (gpu, Xvfb)" "$work/view.rss" "$(( $(date +%s) - start ))" || status=1
exit "$status"
