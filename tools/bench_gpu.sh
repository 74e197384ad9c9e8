#!/usr/bin/env bash
# On a machine with an NVIDIA GPU: build comb (release, no viewer), run `comb bench --only seed,scaling` on the NVIDIA
# adapter and write the results beside the lavapipe ones (docs/bench/) in docs/bench-gpu/, with the GPU targets checked:
# the seed scene (400 guides x 64 strands) at 1920x1080 in at most 2 ms a frame, 1,000,000 strands at 60 fps (16.7 ms).
# One command, under 10 minutes (the build takes most of it; BIN=path/to/comb skips it). No tests are run.
# Usage: bash tools/bench_gpu.sh        (env: BIN, ADAPTER=NVIDIA, OUT=docs/bench-gpu, LIMIT_S=570)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT=${OUT:-$ROOT/docs/bench-gpu}
ADAPTER=${ADAPTER:-NVIDIA}
LIMIT_S=${LIMIT_S:-570}
START=$(date +%s)
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}

if command -v nvidia-smi >/dev/null; then
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
else
  echo "warning: no nvidia-smi on PATH; comb picks the first adapter whose name contains '$ADAPTER'" >&2
fi

if [ -z "${BIN:-}" ]; then
  # Every core; the viewer (egui, winit) is not needed to bench. --offline where the machine cannot reach crates.io.
  ( cd "$ROOT" && timeout $((LIMIT_S - 60)) cargo build --release --no-default-features ${CARGO_FLAGS:-} )
  BIN="$ROOT/target/release/comb"
fi
"$BIN" --version

left=$((LIMIT_S - ($(date +%s) - START)))
[ "$left" -gt 30 ] || { echo "error: the build left no time to bench" >&2; exit 1; }
mkdir -p "$OUT"
echo "== comb bench --only seed,scaling on '$ADAPTER' (${left} s left)"
timeout "$left" "$BIN" bench --only seed,scaling --adapter "$ADAPTER" --out "$OUT"

# The GPU targets, from the bench's own CSV (median frame time; "frame" is interpolation + every pass but readback).
python3 - "$OUT/timings.csv" <<'PY' | tee "$OUT/targets.md"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def frame(suite, cfg):
    for r in rows:
        if r["suite"] == suite and r["configuration"] == cfg and r["pass"] == "frame":
            return float(r["median_ms"])
    return None
print("| target | measured | met |")
print("|---|---|---|")
for label, suite, cfg, limit in [
    ("seed scene (400 x 64) at 1920x1080: at most 2 ms a frame", "seed", "400 guides x 64 = 25600 strands", 2.0),
    ("1,000,000 strands at 60 fps: at most 16.7 ms a frame", "strands", "1000000 strands", 1000.0 / 60.0),
]:
    ms = frame(suite, cfg)
    print(f"| {label} | {'missing' if ms is None else f'{ms:.2f} ms'} | {'-' if ms is None else ('yes' if ms <= limit else 'no')} |")
PY
echo "wrote $OUT (bench.md, timings.csv, plots, targets.md) in $(( $(date +%s) - START )) s"
