#!/usr/bin/env bash
# A real one-node Slurm cluster in a temp dir, and comb's farm commands run on it:
#   bash tools/slurm_test.sh PATH/TO/comb
# Writes slurm.conf (proctrack/linuxproc, task/none, select/cons_tres, this node's CPUs and memory from `slurmd -C`,
# every state, spool, log and pid file in the temp dir, auth/munge over its own socket), starts munged, slurmctld and
# slurmd (recording their pids; a trap stops exactly those), then:
#   1. submits an 8-frame 160x90 turntable as 4 array tasks of 2 frames with `comb farm slurm`, one task made to fail
#      for real (a directory stands where frame 5's EXR goes, so its `comb render` exits non-zero);
#   2. waits, checks `comb farm status` reports 6 finished and exactly frames 5-6 failed;
#   3. removes the obstacle, `comb farm collect` must resubmit exactly frames 5-6 as one task, and they come back;
#   4. deletes frame 3's EXR, `collect` must resubmit exactly frame 3;
#   5. checks every EXR and PNG equals the same frame rendered locally (`comb render --frames`), byte for byte;
#   6. cancels (scancel) a running task of another job: collect resubmits exactly the frames it had not finished;
#   7. `comb farm collect --movie` makes an H.264 mp4 of 8 frames and a contact sheet.
# Exit 0: passed; 77: Slurm cannot start here (the reason printed); anything else: failed.
#
#   bash tools/slurm_test.sh PATH/TO/comb --cache
# instead, on the same cluster: simulates a small turning groom with dynamics (`comb simulate -o sim.usdc`), submits
# frame 12 alone as one array task of a groom whose dynamics.cache names that cache (relative to the groom), and checks
# the task read its guides from the cache without simulating (its log's counters: simulated for 0 frames, read from
# the cache for 1) and that its PNG is the same bytes as a local `comb render --frames 12` that simulates frames 2-12.
#
#   bash tools/slurm_test.sh PATH/TO/comb --bench [FRAMES]
# instead measures, on the same cluster (2 task slots on a 2-CPU machine): a FRAMES-frame (default 120) turntable of
# the default groom at 960x540 in one process (all CPUs, then one CPU: a slot's share), then as 2 array tasks of
# FRAMES/2 frames; prints the wall times,
# their ratio to the one-process time divided by the slots, and the scheduling overhead (submission to the last
# frame finished, less the longest task's own run time from its log).
set -uo pipefail

COMB="${1:?usage: slurm_test.sh PATH/TO/comb [--bench [FRAMES]]}"
MODE="${2:-test}"
BENCH_FRAMES="${3:-120}"
COMB="$(cd "$(dirname "$COMB")" && pwd)/$(basename "$COMB")"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SKIP=77

skip() { echo "SKIP: Slurm cannot start here: $*"; exit "$SKIP"; }
fail() { echo "FAIL: $*"; exit 1; }
log() { echo "[slurm_test $(date +%T)] $*"; }

for tool in munged slurmctld slurmd sbatch squeue sinfo scancel; do
    command -v "$tool" >/dev/null 2>&1 || skip "$tool is not installed (bash tools/setup.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || skip "the daemons run as root here, and this is uid $(id -u)"

T="$(mktemp -d /tmp/comb-slurm.XXXXXX)"
chmod 0755 "$T"
PIDS=()
cleanup() {
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null
    done
    if [ -z "${KEEP_SLURM_TEST:-}" ]; then rm -rf "$T"; else echo "kept $T"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- munge: our own key copy, socket, pid and log ----------------------------------------------------------------
mkdir -p "$T/munge"
chmod 0700 "$T/munge"
if [ -r /etc/munge/munge.key ]; then
    cp /etc/munge/munge.key "$T/munge/munge.key"
else
    dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
fi
chown root:root "$T/munge/munge.key"
chmod 0600 "$T/munge/munge.key"
SOCK="$T/munge/munge.socket"
munged --foreground --force --socket="$SOCK" --key-file="$T/munge/munge.key" --pid-file="$T/munge/munged.pid" \
    --log-file="$T/munge/munged.log" --seed-file="$T/munge/munged.seed" >"$T/munge/stdout.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.1; done
[ -S "$SOCK" ] || skip "munged did not start: $(tail -3 "$T/munge/munged.log" "$T/munge/stdout.log" 2>/dev/null)"

# ---- slurm.conf: one node, this machine -------------------------------------------------------------------------
HOST="$(hostname -s)"
NODE="$(slurmd -C | head -1)"
CPUS="$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$NODE")"
MEM="$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$NODE")"
[ -n "$CPUS" ] && [ -n "$MEM" ] || skip "slurmd -C said: $NODE"
PORT=$((20000 + RANDOM % 20000))
mkdir -p "$T/state" "$T/spool" "$T/log"
export SLURM_CONF="$T/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=comb
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerParameters=defer_batch=0
MessageTimeout=10
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=comb Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$T/log/slurmctld.stdout" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$HOST" >"$T/log/slurmd.stdout" 2>&1 &
PIDS+=($!)
up=""
for _ in $(seq 100); do
    state="$(sinfo -h -n "$HOST" -o %T 2>/dev/null | head -1)"
    if [ "$state" = "idle" ]; then up=1; break; fi
    sleep 0.2
done
[ -n "$up" ] || skip "the node did not come up (state '${state:-none}'): $(tail -5 "$T/log/slurmctld.log" "$T/log/slurmd.log" 2>/dev/null)"
log "Slurm up: node $HOST, $CPUS CPUs, $MEM MB, port $PORT"

if [ "$MODE" = "--bench" ]; then
    N="$BENCH_FRAMES"
    SETS=(--set outputs.width=960 --set outputs.height=540 --set animation.turntable_degrees=360 --set "animation.period_frames=$N")
    now() { date +%s.%N; }
    t0="$(now)"
    "$COMB" render "${SETS[@]}" --frames "1-$N" -o "$T/one/t.####.exr" --png "$T/one/t.####.png" 2>"$T/one.log" || fail "one process: $(tail -3 "$T/one.log")"
    t1a="$(now)"
    # One process on one slot's CPU (what each array task gets: --cpus-per-task 1, LP_NUM_THREADS=1).
    LP_NUM_THREADS=1 "$COMB" render "${SETS[@]}" --frames "1-$N" -o "$T/slot/t.####.exr" --png "$T/slot/t.####.png" 2>"$T/slot.log" || fail "one slot: $(tail -3 "$T/slot.log")"
    t1b="$(now)"
    "$COMB" farm slurm "${SETS[@]}" --frames "1-$N" --chunk $(((N + 1) / 2)) -o "$T/farm/t.####.exr" --dir "$T/benchjob" 2>"$T/submit.log" || fail "farm slurm: $(cat "$T/submit.log")"
    st="$("$COMB" farm status "$T/benchjob" --wait 1200)"
    t2="$(now)"
    grep -qx "finished $N: 1-$N" <<<"$st" || fail "$st"
    for f in 1 $((N / 2)) $N; do
        n="$(printf %04d "$f")"
        cmp "$T/one/t.$n.exr" "$T/farm/t.$n.exr" || fail "frame $f differs"
    done
    longest=0
    for l in "$T"/benchjob/logs/1-*.log; do
        s0="$(sed -n 's/.*start \([0-9.]*\)$/\1/p' "$l")"
        s1="$(sed -n 's/.*end \([0-9.]*\)$/\1/p' "$l")"
        longest="$(python3 -c "print(max($longest, $s1 - $s0))")"
    done
    python3 - "$t0" "$t1a" "$t1b" "$t2" "$longest" "$N" <<'PY'
import sys
t0, t1a, t1b, t2, longest, n = (float(v) for v in sys.argv[1:])
one, slot, farm = t1a - t0, t1b - t1a, t2 - t1b
print(f"one process on one CPU (LP_NUM_THREADS=1, a slot's share): {slot:.1f} s; slurm / (that / 2 slots) = {farm / (slot / 2):.2f}")
print(f"one process: {n:.0f} frames in {one:.1f} s ({one / n * 1e3:.0f} ms per frame)")
print(f"slurm, 2 array tasks: {farm:.1f} s; one process / 2 slots = {one / 2:.1f} s; ratio {farm / (one / 2):.2f} (target <= 1.2)")
print(f"longest task ran {longest:.1f} s; scheduling, baking and collecting overhead {farm - longest:.1f} s")
PY
    echo "PASS"
    exit 0
fi

if [ "$MODE" = "--cache" ]; then
    C="$T/cache"
    mkdir -p "$C/cached"
    groom() {
        cat <<EOF
(
    version: 1,
    scalp: (mesh: "$ROOT/assets/sphere.glb", hair_map: None),
    guides: (count: 40, control_points: 12),
    strands: (per_guide: 4, vertices: 12),
    outputs: (width: 96, height: 64),
    dynamics: (enabled: true, cache: $1),
    animation: (keys: [
        (path: "scalp.rotate", frame: 1, value: (0, 0, 0)),
        (path: "scalp.rotate", frame: 8, value: (0, 90, 10), interp: smooth),
    ]),
)
EOF
    }
    groom None >"$C/turn.ron"
    groom 'Some("../sim.usdc")' >"$C/cached/turn.ron"
    "$COMB" simulate "$C/turn.ron" --frames 1-12 -o "$C/sim.usdc" 2>"$C/simulate.log" || fail "comb simulate: $(cat "$C/simulate.log")"
    "$COMB" farm slurm "$C/cached/turn.ron" --frames 12 --chunk 1 -o "$C/out/t.####.exr" --dir "$C/job" 2>"$C/submit.log" || fail "farm slurm: $(cat "$C/submit.log")"
    st="$("$COMB" farm status "$C/job" --wait 120)"
    echo "$st"
    grep -qx 'finished 1: 12' <<<"$st" || fail "frame 12 did not finish: $st"
    task="$C/job/logs/1-0.log"
    grep -q 'guides simulated for 0 frames and read from the cache for 1,' "$task" || fail "the task simulated, or did not read the cache: $(cat "$task")"
    "$COMB" render "$C/turn.ron" --frames 12 -o "$C/local/t.####.exr" --png "$C/local/t.####.png" 2>"$C/local.log" || fail "local render: $(cat "$C/local.log")"
    grep -q 'guides simulated for 11 frames and read from the cache for 0,' "$C/local.log" || fail "the local render did not simulate frames 2-12: $(cat "$C/local.log")"
    cmp "$C/job/preview/frame.0012.png" "$C/local/t.0012.png" || fail "frame 12 from the cache on the farm differs from the local simulated render"
    log "frame 12 rendered by a farm task from the cache (no simulation) is the same PNG bytes as the local simulated render"
    echo "PASS"
    exit 0
fi

# ---- the turntable --------------------------------------------------------------------------------------------
cat >"$T/turntable.ron" <<EOF
(
    version: 1,
    scalp: (mesh: "$ROOT/assets/sphere.glb", hair_map: "$ROOT/assets/hairmap.png"),
    guides: (count: 100),
    strands: (per_guide: 4),
    outputs: (width: 160, height: 90),
    animation: (turntable_degrees: 360, light_orbit_degrees: 90, period_frames: 8,
        keys: [(path: "light.intensity", frame: 1, value: 1.0, interp: smooth), (path: "light.intensity", frame: 8, value: 3.0)]),
)
EOF
OUT="$T/out"
JOB="$T/job"
mkdir -p "$OUT/t.0005.exr"   # a real failure: frame 5's EXR cannot be written, so task 2 (frames 5-6) exits non-zero
"$COMB" farm slurm "$T/turntable.ron" --frames 1-8 --chunk 2 -o "$OUT/t.####.exr" --dir "$JOB" || fail "comb farm slurm exited $?"
grep -q -- '--array=0-3' "$JOB/submit-1.sbatch" || fail "not 4 array tasks: $(cat "$JOB/submit-1.sbatch")"

status() { "$COMB" farm status "$JOB" --wait 100; }
st="$(status)" || fail "comb farm status exited $?"
echo "$st"
grep -qx 'finished 6: 1-4,7-8' <<<"$st" || fail "expected frames 1-4 and 7-8 finished"
grep -qx 'failed 2: 5-6' <<<"$st" || fail "expected exactly frames 5-6 failed"
grep -q 'task 2 exited [1-9]' <<<"$st" || fail "expected task 2's exit code in the report"
[ "$(cat "$JOB/exit/1.2")" != 0 ] || fail "task 2 recorded exit 0"

rmdir "$OUT/t.0005.exr"
col="$("$COMB" farm collect "$JOB")" || fail "comb farm collect exited $?"
echo "$col"
grep -q '^resubmitted 2 frame(s) as job [0-9]*: 5-6 ' <<<"$col" || fail "collect did not resubmit exactly 5-6"
grep -q -- '--array=0-0' "$JOB/submit-2.sbatch" || fail "the resubmission is not one task"
grep -q '^FRAMES=(5-6)$' "$JOB/submit-2.sbatch" || fail "the resubmission's frames: $(grep FRAMES "$JOB/submit-2.sbatch")"
st="$(status)" || fail "status exited $?"
grep -qx 'finished 8: 1-8' <<<"$st" || fail "after the resubmission: $st"

rm "$OUT/t.0003.exr"
st="$("$COMB" farm status "$JOB")"
grep -qx 'missing 1: 3' <<<"$st" || fail "a deleted frame is missing: $st"
col="$("$COMB" farm collect "$JOB")" || fail "collect exited $?"
grep -q '^resubmitted 1 frame(s) as job [0-9]*: 3 ' <<<"$col" || fail "collect did not resubmit exactly frame 3: $col"
st="$(status)"
grep -qx 'finished 8: 1-8' <<<"$st" || fail "after resubmitting frame 3: $st"
ls "$JOB/logs/1-0.log" "$JOB/logs/2-0.log" "$JOB/logs/3-0.log" >/dev/null || fail "per-task logs missing"

# ---- identical to local frames --------------------------------------------------------------------------------
"$COMB" render "$T/turntable.ron" --frames 1-8 -o "$T/local/t.####.exr" --png "$T/local/t.####.png" 2>"$T/local.log" || fail "local render: $(cat "$T/local.log")"
for f in 1 2 3 4 5 6 7 8; do
    n="$(printf %04d "$f")"
    cmp "$OUT/t.$n.exr" "$T/local/t.$n.exr" || fail "frame $f's EXR differs from the local render"
    cmp "$JOB/preview/frame.$n.png" "$T/local/t.$n.png" || fail "frame $f's PNG differs from the local render"
done
log "8 farm frames equal the local renders byte for byte"

# ---- a task killed while it renders ----------------------------------------------------------------------------
# One task of 6 default-groom frames at 960x540 (seconds of work), cancelled with scancel once its second frame is
# written: the frames it finished stay, and collect resubmits exactly the rest.
KILL=(--set outputs.width=960 --set outputs.height=540 --set animation.turntable_degrees=360 --set animation.period_frames=6)
"$COMB" farm slurm "${KILL[@]}" --frames 1-6 --chunk 6 -o "$T/kill/t.####.exr" --dir "$T/killjob" 2>"$T/kill.log" || fail "farm slurm: $(cat "$T/kill.log")"
id="$(sed -n 's/^submitted job \([0-9]*\):.*/\1/p' "$T/kill.log")"
[ -n "$id" ] || fail "no job id in: $(cat "$T/kill.log")"
for _ in $(seq 600); do [ -e "$T/kill/t.0002.exr" ] && break; sleep 0.05; done
[ -e "$T/kill/t.0002.exr" ] || fail "the task never wrote frame 2"
scancel "$id"
st="$("$COMB" farm status "$T/killjob" --wait 60)"
echo "$st"
left=()   # frames the cancelled task had not written (whole frames only ever appear, by rename)
for f in 1 2 3 4 5 6; do
    [ -e "$T/kill/t.$(printf %04d "$f").exr" ] || left+=("$f")
done
[ "${#left[@]}" -gt 0 ] || fail "the task finished before it was cancelled: $st"
expect="$(IFS=,; echo "${left[*]}")"
expect="$(python3 -c "import sys; f=[int(x) for x in sys.argv[1].split(',')]; print(f'{f[0]}-{f[-1]}' if len(f) > 1 and f == list(range(f[0], f[-1] + 1)) else ','.join(map(str, f)))" "$expect")"
grep -qx "failed ${#left[@]}: $expect" <<<"$st" || fail "expected frames $expect failed"
grep -q 'left the queue without an exit record' <<<"$st" || fail "the cancelled task is not reported as killed: $st"
col="$("$COMB" farm collect "$T/killjob")" || fail "collect exited $?"
echo "$col"
grep -q "^resubmitted ${#left[@]} frame(s) as job [0-9]*: $expect " <<<"$col" || fail "collect did not resubmit exactly $expect"
st="$("$COMB" farm status "$T/killjob" --wait 120)"
grep -qx 'finished 6: 1-6' <<<"$st" || fail "after resubmitting the cancelled task's frames: $st"
"$COMB" render "${KILL[@]}" --frames "$expect" -o "$T/killlocal/t.####.exr" 2>/dev/null || fail "local render of $expect"
for f in "${left[@]}"; do
    n="$(printf %04d "$f")"
    cmp "$T/kill/t.$n.exr" "$T/killlocal/t.$n.exr" || fail "resubmitted frame $f differs from the local render"
done
log "a cancelled task's frames ($expect) were resubmitted exactly and came back identical"

# ---- the review movie -----------------------------------------------------------------------------------------
"$COMB" farm collect "$JOB" --movie "$T/movie/turntable.mp4" || fail "collect --movie exited $?"
probe="$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,nb_read_frames,width,height -of csv=p=0 "$T/movie/turntable.mp4")"
[ "$probe" = "h264,160,90,8" ] || fail "movie: $probe"
[ -s "$T/movie/turntable.sheet.png" ] || fail "no contact sheet"
log "movie: $probe; contact sheet $(stat -c %s "$T/movie/turntable.sheet.png") bytes"
echo "PASS"
