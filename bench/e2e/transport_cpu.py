#!/usr/bin/env python3
"""The whole loopback stack's CPU and haptic round trip on each LCM receive design, side by side.

Runs the loopback stack (config/stacks/loopback.yaml, stand-still scenario by default) under
tp-bench-e2e once per variant and round, alternating the variants, and sums the CPU (user + system,
% of one core, from /proc/PID/stat) of every process the stack's launcher started, tp-launch
included, the recorder (tp-bench-e2e) excluded, over the measured window. Variants (the URL's
options, README "One port, filtered"):
  lanes     lanes=1: the high-rate streams on ports of their own, the rest through LCM's thread
  lcm       filter=0: one port, LCM's own receive thread (every process takes every packet)
  filtered  one port, each process' socket filtered in the kernel to its channels (the default)
Multicast: run it in a network namespace of its own.
  tools/tp run python3 bench/e2e/transport_cpu.py [--rounds 3] [--settle 8] [--duration 15]
      [--scenario bench/e2e/stand_still_long.yaml] [--port 7667] [--out build/bench/transport]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

VARIANTS = {"lanes": "&lanes=1", "lcm": "&filter=0", "filtered": ""}
TICK = os.sysconf("SC_CLK_TCK")


def stat(pid):
    """(ppid, comm, user + system ticks) of a process, None once it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            text = f.read()
    except OSError:
        return None
    comm = text[text.index("(") + 1:text.rindex(")")]
    fields = text[text.rindex(")") + 2:].split()
    return int(fields[1]), comm, int(fields[11]) + int(fields[12])


def descendants(root):
    """Every process below `root` (pid -> (comm, ticks))."""
    table = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            s = stat(int(name))
            if s:
                table[int(name)] = s
    out, frontier = {}, [root]
    while frontier:
        parent = frontier.pop()
        for pid, (ppid, comm, ticks) in table.items():
            if ppid == parent and pid not in out:
                out[pid] = (comm, ticks)
                frontier.append(pid)
    return out


def run(variant, args, index):
    url = f"udpm://239.255.76.67:{args.port}?ttl=0{VARIANTS[variant]}"
    root = os.environ["TP_ROOT"]
    stack = (f"TP_LCM_URL='{url}' exec tp-launch {root}/config/stacks/loopback.yaml "
             f"--var SCENARIO={args.scenario}")
    out = os.path.join(args.out, f"{variant}-{index}.json")
    bench = subprocess.Popen(["tp-bench-e2e", "--spawn", stack, "--settle", str(args.settle),
                              "--duration", str(args.duration), "--lcm-url", url, "--out", out],
                             stdout=subprocess.DEVNULL, stderr=open(out + ".err", "w"))
    start = time.monotonic()
    time.sleep(args.settle + 1)  # the stack is up and settled
    before, t0 = descendants(bench.pid), time.monotonic()
    time.sleep(max(1.0, args.duration - 2))
    after, t1 = descendants(bench.pid), time.monotonic()
    bench.wait()
    wall = t1 - t0
    per = {}
    for pid, (comm, ticks) in after.items():
        if pid in before and comm != "tp-bench-e2e":
            per[comm] = per.get(comm, 0.0) + (ticks - before[pid][1]) / TICK / wall * 100
    with open(out) as f:
        rt = json.load(f)["round_trip"]["latency_us"]
    return {"variant": variant, "cpu_pct": sum(per.values()), "per_process_pct": per,
            "round_trip_p50_us": rt.get("p50"), "round_trip_p99_us": rt.get("p99"),
            "window_s": wall, "elapsed_s": time.monotonic() - start}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--settle", type=float, default=8)
    p.add_argument("--duration", type=float, default=15)
    p.add_argument("--port", type=int, default=7667)
    p.add_argument("--variants", default="lanes,lcm,filtered")
    p.add_argument("--scenario", default=os.path.join(os.environ.get("TP_ROOT", "."),
                                                       "bench/e2e/stand_still_long.yaml"))
    p.add_argument("--out", default=os.path.join(os.environ.get("TP_ROOT", "."), "build/bench/transport"))
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    variants = args.variants.split(",")
    runs = []
    for r in range(args.rounds):
        order = variants[r % len(variants):] + variants[:r % len(variants)]  # alternate who goes first
        for v in order:
            res = run(v, args, r)
            runs.append(res)
            print(f"round {r + 1} {v:9s} CPU {res['cpu_pct']:6.1f} %  round trip p50 / p99 "
                  f"{res['round_trip_p50_us']:.0f} / {res['round_trip_p99_us']:.0f} us", flush=True)
    with open(os.path.join(args.out, "runs.json"), "w") as f:
        json.dump(runs, f, indent=1)
    print("| variant | CPU, % of one core (runs) | median | round trip p50 / p99, median [us] |")
    print("|---|---|---|---|")
    for v in variants:
        mine = [x for x in runs if x["variant"] == v]
        cpu = [x["cpu_pct"] for x in mine]
        print(f"| {v} | {' / '.join(f'{c:.0f}' for c in cpu)} | **{statistics.median(cpu):.0f} %** | "
              f"{statistics.median(x['round_trip_p50_us'] for x in mine):.0f} / "
              f"{statistics.median(x['round_trip_p99_us'] for x in mine):.0f} |")
    print("per process (median over the runs, %):")
    comms = sorted({c for x in runs for c in x["per_process_pct"]})
    print("process | " + " | ".join(variants))
    for c in comms:
        cells = [statistics.median(x["per_process_pct"].get(c, 0.0) for x in runs if x["variant"] == v)
                 for v in variants]
        print(f"{c} | " + " | ".join(f"{x:.1f}" for x in cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
