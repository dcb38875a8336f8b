#!/usr/bin/env bash
# The loopback stack's loop statistics without and with `tp foxglove` and a client (README
# "Foxglove"): tp-bench-loop reads every process' TP_HEARTBEAT for SECONDS in four runs of the
# stack standing still on lanes: alone; with the server and no client; with the server and a client
# subscribed to every channel; with the server and a slow client (reads one message a second).
# Prints them side by side (overruns count from each process' start) with the server's CPU, and
# writes build/bench/foxglove/*.json. Multicast: run it in a network namespace of its own.
#   tools/tp run bench/foxglove/run.sh [SECONDS]
set -euo pipefail
S="${1:-60}"
ROOT="${TP_ROOT:?run through tools/tp run}"
OUT="$ROOT/build/bench/foxglove"
mkdir -p "$OUT"
URL="${TP_BENCH_URL:-udpm://239.255.76.67:7667?ttl=0&lanes=1}"
PY="$ROOT/.venv/bin/python"
stack="TP_LCM_URL='$URL' exec tp-launch $ROOT/config/stacks/loopback.yaml --var SCENARIO=$ROOT/bench/e2e/stand_still_long.yaml"
server="exec $PY -m tp_foxglove.server --lcm-url '$URL' --port 8765 2>$OUT/server-\$\$.err"
client="exec $PY $ROOT/bench/foxglove/client.py ws://127.0.0.1:8765 --duration $((S + 40)) >/dev/null"
beats='haptic-arm|platform|tracking|master-sim|remote-sim|teleop'
run() {  # run NAME [--spawn CMD ...]
  local name="$1"; shift
  echo "bench foxglove: $name (${S} s)" >&2
  rm -f "$OUT"/server-*.err
  tp-bench-loop --no-self --duration "$S" --warmup 5 --settle 20 --label "$name" --lcm-url "$URL" \
    --heartbeat "$beats" --spawn "$stack" "$@" --out "$OUT/$name.json"
  cat "$OUT"/server-*.err 2>/dev/null | grep stopped >"$OUT/$name-server.txt" || true
}
run alone
run server-only --spawn "$server"
run fast-client --spawn "$server" --spawn "sleep 5; $client"
run slow-client --spawn "$server" --spawn "sleep 5; $client --slow"
"$PY" - "$OUT" <<'PY'
import json, sys, os
out = sys.argv[1]
runs = ["alone", "server-only", "fast-client", "slow-client"]
data = {r: {p["process"]: p for p in json.load(open(f"{out}/{r}.json"))["heartbeat"]["processes"]}
        for r in runs}
print("process | " + " | ".join(f"{r}: period p99 / max [us], overruns" for r in runs))
for proc in sorted(data["alone"]):
    cells = []
    for r in runs:
        p = data[r].get(proc)
        cells.append("-" if p is None else
                     f"{p['window_period_p99_us']['p50']:.0f} / {p['window_period_max_us']['max']:.0f}, {p['overruns']}")
    print(f"{proc} | " + " | ".join(cells))
for r in runs[1:]:
    f = f"{out}/{r}-server.txt"
    if os.path.exists(f):
        print(r, open(f).read().strip())
PY
