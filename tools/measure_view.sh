#!/usr/bin/env bash
# The viewer's numbers, in real windows under Xvfb: frame rate at 640x360 with 2,560 and 25,600
# strands (--continuous, median of 11 frames, with a `comb render` frame of the same scene beside
# it), reload latency save -> new frame for the default groom (10 saves at each of SIZES, default
# 640x360 and 1280x720: the first picture, and where the viewer shows a preview first, the picture
# at the groom's own settings), and 100 rapid saves of which 30 are invalid (the viewer must
# survive and end on the last valid one).
# Usage: cargo build --release && bash tools/measure_view.sh
#   PARTS="fps latency saves" (any of them), SIZES="640x360 1280x720", VIEW_ARGS="" (e.g. --no-progressive)
set -u
PARTS=${PARTS:-fps latency saves}
SIZES=${SIZES:-640x360 1280x720}
VIEW_ARGS=${VIEW_ARGS:-}
XVFB_SCREEN="-screen 0 1920x1080x24"
median() { sort -n | awk '{a[NR]=$1} END {if (NR == 0) print "none"; else print "median of", NR, ":", (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), "ms"}'; }
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN=${BIN:-$ROOT/target/release/comb}
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan}
W=$(mktemp -d)
export XDG_RUNTIME_DIR="$W/xdg"; mkdir -m 700 "$XDG_RUNTIME_DIR"
mkdir -p "$W/grooms" "$W/assets"
cp $ROOT/grooms/hairball.ron "$W/grooms/"
cp $ROOT/assets/sphere.glb $ROOT/assets/hairmap.png "$W/assets/"
G="$W/grooms/hairball.ron"
case " $PARTS " in *" fps "*)
echo "== frame rate, 640x360 (load: $(cut -d" " -f1-3 /proc/loadavg))"
for guides in 40 400; do
  echo "-- guides.count=$guides (x64 strands)"
  "$BIN" render "$G" --set guides.count=$guides --width 640 --height 360 --layers beauty -o "$W/r.exr" --timings 2>&1 | grep -E "^frame "
  xvfb-run -a -s "$XVFB_SCREEN" "$BIN" view "$G" --continuous --set guides.count=$guides --width 640 --height 360 --frames ${FRAMES:-12} 2>&1 | grep -E "frames:|hair frame"
done
;; esac
# start_viewer WIDTH HEIGHT
start_viewer() {
  : > "$W/log"
  # shellcheck disable=SC2086
  xvfb-run -a -s "$XVFB_SCREEN" sh -c 'echo $$ > "$0"; exec "$@"' "$W/pid" "$BIN" view "$G" --width "$1" --height "$2" $VIEW_ARGS 2>"$W/log" &
  XPID=$!
  for _ in $(seq 600); do grep -q watching "$W/log" && break; sleep 0.1; done
  sleep 3
}
stop_viewer() { kill -TERM "$(cat "$W/pid")" 2>/dev/null; wait $XPID 2>/dev/null; }
case " $PARTS " in *" latency "*)
for size in $SIZES; do
  w=${size%x*}; h=${size#*x}
  cp $ROOT/grooms/hairball.ron "$G"
  echo "== reload latency, default groom at ${w}x${h}, 10 saves (load: $(cut -d" " -f1-3 /proc/loadavg))"
  start_viewer "$w" "$h"
  for i in $(seq 10); do
    sed -i "s/intensity: 1.5,/intensity: 1.5$i,/; s/intensity: 1.5[0-9]*,/intensity: 1.5$i,/" "$G"
    before=$(grep -c "on screen" "$W/log")
    for _ in $(seq 200); do [ "$(grep -c "on screen" "$W/log")" -gt "$before" ] && break; sleep 0.05; done
    # The groom's own settings follow a preview when idle: wait for them too before the next save.
    before_full=$(grep -c "at the groom's settings on screen" "$W/log")
    if grep -q "(preview" "$W/log"; then
      for _ in $(seq 200); do [ "$(grep -c "at the groom's settings on screen" "$W/log")" -gt "$before_full" ] && break; sleep 0.05; done
    fi
    sleep 1
  done
  stop_viewer
  echo "save to the first new picture on screen:"
  grep "reload: generation .* on screen" "$W/log" | grep -v "groom's settings" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | sort -n | tr '\n' ' '; echo
  grep "reload: generation .* on screen" "$W/log" | grep -v "groom's settings" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | median
  echo "  what it was: $(grep "reload: generation .* on screen" "$W/log" | grep -v "groom's settings" | head -1 | sed 's/.*frame)//; s/^ *//')"
  echo "save to the start of that frame:"; grep "reload: generation .* on screen" "$W/log" | grep -v "groom's settings" | sed 's/.*(\([-0-9]*\) ms before.*/\1/' | median
  if grep -q "at the groom's settings on screen" "$W/log"; then
    echo "save to the picture at the groom's own settings:"
    grep "at the groom's settings on screen" "$W/log" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | sort -n | tr '\n' ' '; echo
    grep "at the groom's settings on screen" "$W/log" | sed 's/.* on screen \([0-9]*\) ms.*/\1/' | median
  fi
done
;; esac
case " $PARTS " in *" saves "*)
echo "== 100 rapid saves, 30 invalid"
cp $ROOT/grooms/hairball.ron "$G"
start_viewer 640 360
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
;; esac
