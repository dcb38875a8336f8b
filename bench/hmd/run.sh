#!/usr/bin/env bash
# The loopback stack's loop statistics without and with the live head-mounted view (tp-hmd-view,
# headless, 1280 x 1024 at 30 Hz, README "What the operator sees"): tp-bench-loop reads every
# process' TP_HEARTBEAT for SECONDS in two runs of the stack standing still on lanes, alone and
# with the view. Prints them side by side (overruns count from each process' start), with the
# view's own frame statistics and CPU, and writes build/bench/hmd/*.json. Multicast: run it in a
# network namespace of its own.
#   tools/tp run bench/hmd/run.sh [SECONDS]
set -euo pipefail
S="${1:-60}"
ROOT="${TP_ROOT:?run through tools/tp run}"
OUT="$ROOT/build/bench/hmd"
mkdir -p "$OUT"
URL="${TP_BENCH_URL:-udpm://239.255.76.67:7667?ttl=0&lanes=1}"
PY="$ROOT/.venv/bin/python"
stack="TP_LCM_URL='$URL' exec tp-launch $ROOT/config/stacks/loopback.yaml --var SCENARIO=$ROOT/bench/e2e/stand_still_long.yaml"
view="exec tp-hmd-view --lcm-url '$URL' --seconds $((S + 30)) >$OUT/view.log 2>&1"
beats='haptic-arm|platform|tracking|master-sim|remote-sim|teleop|hmd-view'
run() {  # run NAME [--spawn CMD ...]
  local name="$1"; shift
  echo "bench hmd: $name (${S} s)" >&2
  tp-bench-loop --no-self --duration "$S" --warmup 5 --settle 20 --label "$name" --lcm-url "$URL" \
    --heartbeat "$beats" --spawn "$stack" "$@" --out "$OUT/$name.json"
}
rm -f "$OUT/view.log"
run alone
run hmd-view --spawn "$view"
"$PY" - "$OUT" <<'PY'
import json, sys, os
out = sys.argv[1]
runs = ["alone", "hmd-view"]
data = {r: {p["process"]: p for p in json.load(open(f"{out}/{r}.json"))["heartbeat"]["processes"]}
        for r in runs}
print("| process | " + " | ".join(f"{r}: period p99 / max [us], overruns" for r in runs) + " |")
print("|---|" + "---|" * len(runs))
for proc in sorted(set(data["alone"]) | set(data["hmd-view"])):
    cells = []
    for r in runs:
        p = data[r].get(proc)
        cells.append("-" if p is None else
                     f"{p['window_period_p99_us']['p50']:.0f} / {p['window_period_max_us']['max']:.0f}, {p['overruns']}")
    print(f"| {proc} | " + " | ".join(cells) + " |")
v = data["hmd-view"].get("tp-hmd-view")
if v:
    print(f"tp-hmd-view: {v['rate_hz']:.1f} frames/s over {v['elapsed_s']:.0f} s, frame time p50 "
          f"{v['window_compute_p50_us']['p50'] / 1000:.1f} ms (max {v['window_compute_max_us']['max'] / 1000:.1f} ms), "
          f"{v['overruns']} late frames (their missed slots dropped)")
f = f"{out}/view.log"
if os.path.exists(f):
    for line in open(f):
        if "stopped" in line or "llvmpipe" in line:
            print(line.strip())
PY
