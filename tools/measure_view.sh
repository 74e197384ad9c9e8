#!/usr/bin/env bash
# The viewer's numbers, in real windows under Xvfb: frame rate at 640x360 with 2,560 and 25,600
# strands (--continuous, median of 11 frames, with a `comb render` frame of the same scene beside
# it), reload latency save -> new frame for the default groom (10 saves), and 100 rapid saves of
# which 30 are invalid (the viewer must survive and end on the last valid one).
# Usage: cargo build --release && bash tools/measure_view.sh
set -u
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN=${BIN:-$ROOT/target/release/comb}
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan}
W=$(mktemp -d)
export XDG_RUNTIME_DIR="$W/xdg"; mkdir -m 700 "$XDG_RUNTIME_DIR"
mkdir -p "$W/grooms" "$W/assets"
cp $ROOT/grooms/hairball.ron "$W/grooms/"
cp $ROOT/assets/sphere.glb $ROOT/assets/hairmap.png "$W/assets/"
G="$W/grooms/hairball.ron"
echo "== frame rate, 640x360 (load: $(cut -d" " -f1-3 /proc/loadavg))"
for guides in 40 400; do
  echo "-- guides.count=$guides (x64 strands)"
  "$BIN" render "$G" --set guides.count=$guides --width 640 --height 360 --layers beauty -o "$W/r.exr" --timings 2>&1 | grep -E "^frame "
  xvfb-run -a -s "-screen 0 1280x720x24" "$BIN" view "$G" --continuous --set guides.count=$guides --width 640 --height 360 --frames ${FRAMES:-12} 2>&1 | grep -E "frames:|hair frame"
done
start_viewer() {
  : > "$W/log"
  xvfb-run -a -s "-screen 0 1280x720x24" sh -c 'echo $$ > "$0"; exec "$@"' "$W/pid" "$BIN" view "$G" --width 640 --height 360 2>"$W/log" &
  XPID=$!
  for _ in $(seq 600); do grep -q watching "$W/log" && break; sleep 0.1; done
  sleep 3
}
stop_viewer() { kill -TERM "$(cat "$W/pid")" 2>/dev/null; wait $XPID 2>/dev/null; }
echo "== reload latency, default groom, 10 saves"
start_viewer
for i in $(seq 10); do
  sed -i "s/intensity: 1.5,/intensity: 1.5$i,/; s/intensity: 1.5[0-9]*,/intensity: 1.5$i,/" "$G"
  before=$(grep -c "on screen" "$W/log")
  for _ in $(seq 200); do [ "$(grep -c "on screen" "$W/log")" -gt "$before" ] && break; sleep 0.05; done
  sleep 1
done
stop_viewer
grep "on screen" "$W/log" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | sort -n | tr '\n' ' '; echo
grep "on screen" "$W/log" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | sort -n | awk '{a[NR]=$1} END {print "median of", NR, ":", (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), "ms"}'
echo "save to the start of the new frame:"; grep "on screen" "$W/log" | sed 's/.*(\([-0-9]*\) ms before.*/\1/' | sort -n | tr '\n' ' '; echo
grep "on screen" "$W/log" | sed 's/.*(\([-0-9]*\) ms before.*/\1/' | sort -n | awk '{a[NR]=$1} END {print "median of", NR, ":", (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), "ms + one frame"}'
echo "== 100 rapid saves, 30 invalid"
cp $ROOT/grooms/hairball.ron "$G"
start_viewer
python3 - "$G" <<'PY'
import random, sys, time, os
g = sys.argv[1]
base = open(g).read()
random.seed(7)
invalid = set(random.sample(range(99), 30))
for i in range(100):
    if i in invalid:
        k = i % 4
        if k == 0: text = base.replace("radius: 0.001", "radus: 0.001")
        elif k == 1: text = base.replace("radius: 0.001", "radius: 9")
        elif k == 2: text = base[:200]
        else:
            os.remove(g); time.sleep(random.random() * 0.04); continue
    else:
        text = base.replace("radius: 0.001", "radius: %.5f" % (0.001 + i * 1e-5))
    tmp = g + ".swp"
    open(tmp, "w").write(text); os.rename(tmp, g)
    time.sleep(0.3 if i % 10 == 9 else random.random() * 0.04)
print("last valid radius %.5f" % (0.001 + 99 * 1e-5))
PY
sleep 6
alive=no; kill -0 "$(cat "$W/pid")" 2>/dev/null && alive=yes
stop_viewer
echo "viewer alive after the saves: $alive"
echo "reload lines: $(grep -c '^reload: generation .*(' "$W/log") swapped, $(grep -c '^reload: error' "$W/log") errors shown"
echo "last reload lines:"; grep "^reload" "$W/log" | tail -3 | cut -c1-200
grep -c panicked "$W/log" | sed 's/^/panics: /'
