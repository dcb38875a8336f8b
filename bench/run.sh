#!/usr/bin/env bash
# bench/run.sh [--quick] [--out FILE]: runs every benchmark that is built and writes one JSON
# (build/bench/results.json by default) plus a printed table of medians and ratios.
# Builds nothing: `tools/tp bench` runs setup first. See BENCHMARKS.md for the method.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${TP_BUILD_DIR:-$ROOT/build}"
MODE=full
OUT=""
REPS=""
BIN_REGEX='^bench_'
PORT_BASE=7790
RT_PRIORITY=80

usage() {
  cat <<USAGE
usage: bench/run.sh [--quick] [--out FILE] [options]
  --quick            short runs: 3 repetitions, 2 s per messaging variant, 10 s per loop run
  --smoke            fractions of a second everywhere (checks the pipeline, figures meaningless)
  --out FILE         results JSON (default: BUILD/bench/results.json; parts next to it)
  --build DIR        build directory holding bin/ and bench/ (default: \$TP_BUILD_DIR or build)
  --repetitions N    Google Benchmark repetitions (default 5, quick 3)
  --binaries REGEX   which Google Benchmark binaries to run (default '^bench_')
  --port-base P      LCM ports P..P+3 and UDP port 15100+(P-7790) (default 7790)
  --rt-priority N    SCHED_FIFO priority of the real-time variants (default 80)
USAGE
}

while [ $# -gt 0 ]; do
  case "$1" in
    --quick) MODE=quick ;;
    --smoke) MODE=smoke ;;
    --out) OUT="$2"; shift ;;
    --build) BUILD="$2"; shift ;;
    --repetitions) REPS="$2"; shift ;;
    --binaries) BIN_REGEX="$2"; shift ;;
    --port-base) PORT_BASE="$2"; shift ;;
    --rt-priority) RT_PRIORITY="$2"; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; echo "bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

case "$MODE" in
  full)  : "${REPS:=5}"; MIN_TIME="";     MSG_S=10;  MSG_BLOCK=1;   LOOP_S=60;  WARM=1;   SETTLE=5;   E2E_S=60 ;;
  quick) : "${REPS:=3}"; MIN_TIME=0.05;   MSG_S=2;   MSG_BLOCK=0.5; LOOP_S=10;  WARM=1;   SETTLE=5;   E2E_S=10 ;;
  smoke) : "${REPS:=2}"; MIN_TIME=0.001;  MSG_S=0.1; MSG_BLOCK=0.05; LOOP_S=0.3; WARM=0.1; SETTLE=0.2; E2E_S=0.3 ;;
esac
OUT="${OUT:-$BUILD/bench/results.json}"
PARTS="$(dirname "$OUT")/parts"
mkdir -p "$PARTS"
rm -f "$PARTS"/*.json "$PARTS"/*.txt
export PATH="$BUILD/bin:$BUILD/bench:$ROOT/.venv/bin:$PATH"
export TP_ROOT="$ROOT"
PY="$ROOT/.venv/bin/python"
[ -x "$PY" ] || PY=python3

[ "$MODE" != full ] || say "full run: about 17 minutes on a 2-core VM (--quick for a short one)"

MSG_URL_PORT=$PORT_BASE                       # messaging: P (ours) and P+1 (raw LCM)
LOOP_URL="udpm://239.255.76.67:$((PORT_BASE + 2))?ttl=0"   # heartbeats of our loop
STACK_URL="udpm://239.255.76.67:$((PORT_BASE + 3))?ttl=0"  # the loopback stack under test
UDP_PORT=$((15100 + PORT_BASE - 7790))

# Progress: every step says what runs and how long the whole run has taken so far.
say() { printf 'bench [%d:%02d]: %s\n' $((SECONDS / 60)) $((SECONDS % 60)) "$*" >&2; }
note() { say "$*"; echo "$*" >>"$PARTS/notes.txt"; }
: >"$PARTS/notes.txt"
cut -d' ' -f1-3 /proc/loadavg >"$PARTS/loadavg_start.txt"
if chrt -f 1 true 2>/dev/null; then echo yes >"$PARTS/fifo.txt"; else echo no >"$PARTS/fifo.txt"; fi

# ---- Google Benchmark binaries (ours and the other modules'), median over repetitions
found=0
for dir in "$BUILD/bin" "$BUILD/bench"; do
  [ -d "$dir" ] || continue
  for bin in "$dir"/bench_*; do
    [ -f "$bin" ] && [ -x "$bin" ] || continue
    name="$(basename "$bin")"
    [[ "$name" =~ $BIN_REGEX ]] || continue
    found=1
    say "$name ($REPS repetitions)" >&2
    args=(--benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true --benchmark_format=json)
    [ -n "$MIN_TIME" ] && args+=(--benchmark_min_time="$MIN_TIME")
    if ! "$bin" "${args[@]}" >"$PARTS/gbench_$name.json" 2>"$PARTS/gbench_$name.err"; then
      note "skipped $name: it failed (see $PARTS/gbench_$name.err)"
      rm -f "$PARTS/gbench_$name.json"
    fi
  done
done
[ "$found" = 1 ] || note "no Google Benchmark binaries (bench_*) in $BUILD/bin or $BUILD/bench"
for expected in bench_codec bench_controllers; do
  [[ "$expected" =~ $BIN_REGEX ]] || continue
  [ -x "$BUILD/bin/$expected" ] || [ -x "$BUILD/bench/$expected" ] || note "skipped $expected: not built"
done

# ---- Messaging: our layer vs raw LCM vs raw UDP, normal scheduling and SCHED_FIFO
if command -v tp-bench-messaging >/dev/null; then
  for rt in 0 "$RT_PRIORITY"; do
    say "messaging, rt priority $rt (${MSG_S} s per variant and message)" >&2
    tp-bench-messaging --duration "$MSG_S" --block "$MSG_BLOCK" --rate 1000 --rt-priority "$rt" \
      --port-base "$MSG_URL_PORT" --udp-port "$UDP_PORT" --out "$PARTS/messaging_rt$rt.json" \
      || note "messaging (rt $rt) failed"
  done
else
  note "skipped messaging: tp-bench-messaging not built"
fi

# ---- Loop jitter
loop_run() {  # loop_run NAME LCM_URL ARGS...
  local name="$1" url="$2"; shift 2
  say "loop '$name' (${LOOP_S} s)" >&2
  tp-bench-loop --duration "$LOOP_S" --warmup "$WARM" --rate 1000 --label "$name" \
    --lcm-url "$url" --out "$PARTS/loop_$name.json" "$@" || note "loop '$name' failed"
}
if command -v tp-bench-loop >/dev/null; then
  NPROC="$(nproc)"
  loop_run idle "$LOOP_URL"
  loop_run idle-fifo "$LOOP_URL" --rt-priority "$RT_PRIORITY"
  loop_run busy "$LOOP_URL" --load "$NPROC"
  loop_run busy-fifo "$LOOP_URL" --load "$NPROC" --rt-priority "$RT_PRIORITY"

  # The haptic arm on its own, and the whole loopback stack, when they are built.
  HAPTIC_CONFIG="$ROOT/config/haptic_arm.yaml"
  if command -v tp-haptic-arm >/dev/null && [ -f "$HAPTIC_CONFIG" ] && [ "$MODE" != smoke ]; then
    # Alone there is no sensor to clock it: the arm runs on its own 1 kHz timer here (loop.clock).
    sed 's/^\(  clock:\) *sensor/\1 timer/' "$HAPTIC_CONFIG" >"$PARTS/haptic_arm_timer.yaml"
    arm="tp-haptic-arm --side left --config $PARTS/haptic_arm_timer.yaml --lcm-url '$STACK_URL'"
    loop_run haptic-arm-alone "$STACK_URL" --no-self --heartbeat haptic-arm \
      --spawn "exec $arm" --settle "$SETTLE"
    loop_run haptic-arm-alone-fifo "$STACK_URL" --no-self --heartbeat haptic-arm \
      --spawn "exec $arm --rt-priority $RT_PRIORITY" --settle "$SETTLE"
  else
    note "skipped haptic-arm-alone: tp-haptic-arm or $HAPTIC_CONFIG missing (or --smoke)"
  fi
  STACK="$ROOT/config/stacks/loopback.yaml"
  missing=""
  if [ -f "$STACK" ]; then
    for prog in tp-launch $(grep -o 'command: \[[A-Za-z0-9_-]*' "$STACK" | sed 's/command: \[//' | sort -u); do
      command -v "$prog" >/dev/null || missing="$missing $prog"
    done
  else
    missing=" $STACK"
  fi
  if [ -z "$missing" ] && [ "$MODE" != smoke ]; then
    stack="TP_LCM_URL='$STACK_URL' exec tp-launch $STACK"
    beats='haptic-arm|platform|tracking|master-sim|remote-sim|teleop'
    loop_run stack "$STACK_URL" --spawn "$stack" --settle "$SETTLE" --heartbeat "$beats"
    loop_run stack-fifo "$STACK_URL" --spawn "$stack" --settle "$SETTLE" --heartbeat "$beats" \
      --rt-priority "$RT_PRIORITY"
  elif [ "$MODE" = smoke ]; then
    note "skipped loopback-stack runs (--smoke)"
  else
    note "skipped loopback-stack runs: not built:$missing"
  fi
else
  note "skipped loop: tp-bench-loop not built"
fi

# ---- End to end: the haptic round trip of the loopback stack, the operator standing still
E2E_SCENARIO="$ROOT/bench/e2e/stand_still_long.yaml"
if command -v tp-bench-e2e >/dev/null && [ -z "${missing-x}" ] && [ "$MODE" != smoke ]; then
  say "end to end, loopback stack (${E2E_S} s)" >&2
  stack="TP_LCM_URL='$STACK_URL' exec tp-launch $ROOT/config/stacks/loopback.yaml --var SCENARIO=$E2E_SCENARIO"
  tp-bench-e2e --spawn "$stack" --settle "$((SETTLE + 2))" --duration "$E2E_S" --lcm-url "$STACK_URL" \
    --out "$PARTS/e2e.json" || note "end to end failed"
  # The same stack with lanes=1 (each high-rate stream on a multicast port of its own, see
  # MakeLcmBus), beside the default above (one port, each process' socket filtered to its
  # channels in the kernel; BENCHMARKS.md "One port, filtered").
  say "end to end, loopback stack on lanes (${E2E_S} s)" >&2
  LANES_URL="$STACK_URL&lanes=1"
  stack_lanes="TP_LCM_URL='$LANES_URL' exec tp-launch $ROOT/config/stacks/loopback.yaml --var SCENARIO=$E2E_SCENARIO"
  tp-bench-e2e --spawn "$stack_lanes" --settle "$((SETTLE + 2))" --duration "$E2E_S" --lcm-url "$LANES_URL" \
    --out "$PARTS/e2e_lanes.json" || note "end to end (lanes) failed"
  # Only the processes of the left arm's haptic loop (bench/e2e/haptic_loop.yaml), on lanes: what
  # the other six processes of the stack cost the round trip on this machine.
  say "end to end, the one-arm haptic loop alone on lanes (${E2E_S} s)" >&2
  stack_loop="TP_LCM_URL='$LANES_URL' exec tp-launch $ROOT/bench/e2e/haptic_loop.yaml --var SCENARIO=$E2E_SCENARIO"
  tp-bench-e2e --spawn "$stack_loop" --settle "$((SETTLE + 2))" --duration "$E2E_S" --lcm-url "$LANES_URL" \
    --out "$PARTS/e2e_loop.json" || note "end to end (one-arm loop) failed"
  say "end to end, loopback stack at SCHED_FIFO $RT_PRIORITY (${E2E_S} s)" >&2
  tp-bench-e2e --spawn "$stack --var RT_PRIORITY=$RT_PRIORITY" --settle "$((SETTLE + 2))" --duration "$E2E_S" \
    --lcm-url "$STACK_URL" --out "$PARTS/e2e_fifo.json" || note "end to end (SCHED_FIFO) failed"
elif [ "$MODE" = smoke ]; then
  note "skipped end to end (--smoke)"
else
  note "skipped end to end: tp-bench-e2e or the loopback stack not built"
fi

cut -d' ' -f1-3 /proc/loadavg >"$PARTS/loadavg_end.txt"
"$PY" "$ROOT/bench/results.py" --parts "$PARTS" --out "$OUT" --mode "$MODE" --repetitions "$REPS" \
  --root "$ROOT"
say "done: $OUT"
