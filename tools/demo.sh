#!/usr/bin/env bash
# The loopback demo (run through `tools/tp demo`, which builds first and sets PATH):
# both sites and both simulations on this machine, the simulated operator walking a scenario while
# carrying the box through the remote robot; every run logged, then evaluated by tp-report.
set -euo pipefail

ROOT="${TP_ROOT:?run through tools/tp demo}"
SCENARIO="paper_path"
STRATEGY="manipulability"
OUT=""
VIEW=""
VIDEO=1
STACK_VARS=()
usage() {
  cat <<USAGE
usage: tools/tp demo [--scenario NAME|FILE] [--strategy manipulability|arm_workspace|both] [--out DIR]
                     [--view [topdown|hmd]] [--no-video] [--var KEY=VALUE ...]
  --scenario   a scenario in config/scenarios/ (default paper_path) or a file
  --strategy   platform position strategy; 'both' runs the scenario once with each and compares them
  --out        output folder (default out/demo-<date>-<time>)
  --view       open a live window (needs a display): the top-down view of the room (default), or
               hmd: what the operator sees in the head-mounted display (tp-hmd-view)
  --no-video   do not render head_view.mp4 after the run
  --var        set a variable of config/stacks/loopback.yaml for this run (repeatable), e.g.
               --var REMOTE_RT_PRIORITY=50
USAGE
}
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) SCENARIO="$2"; shift 2 ;;
    --strategy) STRATEGY="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --view)
      case "${2:-}" in
        topdown|hmd) VIEW="$2"; shift 2 ;;
        *) VIEW=topdown; shift ;;
      esac ;;
    --no-video) VIDEO=0; shift ;;
    --var)
      [[ "${2:-}" == ?*=* ]] || { echo "tp demo: --var needs KEY=VALUE (got '${2:-}')" >&2; exit 2; }
      STACK_VARS+=(--var "$2"); shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage; echo "tp demo: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
case "$STRATEGY" in
  manipulability|arm_workspace) STRATEGIES=("$STRATEGY") ;;
  both) STRATEGIES=(manipulability arm_workspace) ;;
  *) echo "tp demo: --strategy must be manipulability, arm_workspace or both (got '$STRATEGY')" >&2; exit 2 ;;
esac
# A path (with a '/' or ending in .yaml) is used as given; a bare name is one of config/scenarios/.
case "$SCENARIO" in
  */*|*.yaml) SCENARIO_FILE="$SCENARIO" ;;
  *) SCENARIO_FILE="$ROOT/config/scenarios/$SCENARIO.yaml" ;;
esac
[ -f "$SCENARIO_FILE" ] || { echo "tp demo: scenario '$SCENARIO': no file $SCENARIO_FILE (a path is used as given; names: $(cd "$ROOT/config/scenarios" && ls *.yaml | sed 's/\.yaml$//' | tr '\n' ' '))" >&2; exit 2; }
OUT="${OUT:-$ROOT/out/demo-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT"
# Everything on one machine, every channel on one port: upstream lcm-spy, lcm-logger and
# lcm-logplayer on this URL see and replay all of it; each process' socket filter admits only
# the channels it subscribed to (README "One port, filtered").
export TP_LCM_URL="${TP_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
echo "tp demo: LCM on $TP_LCM_URL (watch it: TP_LCM_URL='$TP_LCM_URL' tools/tp spy)"

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
trap 'cleanup; echo; echo "tp demo: interrupted" >&2; exit 130' INT TERM

reports=()
for strategy in "${STRATEGIES[@]}"; do
  session="$OUT/$strategy"
  echo "tp demo: scenario $(basename "$SCENARIO_FILE" .yaml), strategy $strategy -> $session"
  tp-log record --dir "$OUT" --name "$strategy" --stack "$ROOT/config/stacks/loopback.yaml" \
    --config "$SCENARIO_FILE" >"$OUT/$strategy-record.log" 2>&1 &
  pids+=($!)
  tp-progress 2>/dev/null &
  pids+=($!)
  case "$VIEW" in
    topdown) tp-report --live --scenario "$SCENARIO_FILE" >"$OUT/view.log" 2>&1 & pids+=($!) ;;
    hmd) tp-hmd-view --window >"$OUT/view.log" 2>&1 & pids+=($!) ;;
  esac
  sleep 0.5
  set +e
  tp-launch "$ROOT/config/stacks/loopback.yaml" --var SCENARIO="$SCENARIO_FILE" \
    --var STRATEGY="$strategy" "${STACK_VARS[@]}" >"$OUT/$strategy-stack.log" 2>&1
  rc=$?
  set -e
  sleep 0.3
  cleanup
  echo
  if [ $rc -ne 0 ]; then
    echo "tp demo: the stack failed (exit $rc); its output is in $OUT/$strategy-stack.log:" >&2
    tail -n 20 "$OUT/$strategy-stack.log" >&2
    exit 1
  fi
  video=(); [ "$VIDEO" = 1 ] && video=(--video)
  tp-report "$session" --out "$session" --scenario "$SCENARIO_FILE" --strategy "$strategy" "${video[@]}" >/dev/null
  reports+=("$session/report.json")
done
tp-report --merge "${reports[@]}" --out "$OUT"
echo "tp demo: report in $OUT/report.html (open it in a browser; data in report.json), pictures in ${reports[0]%/report.json}/*.png"
[ "$VIDEO" = 1 ] && echo "tp demo: what the operator saw: ${reports[0]%/report.json}/head_view.mp4"
exit 0
