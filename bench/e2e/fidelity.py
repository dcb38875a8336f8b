#!/usr/bin/env python3
"""Fidelity on the paper's path: the demo run N times per operator preset, one table.

Runs `tools/demo.sh` (the loopback stack, the simulated operator walking the scenario, the
session recorded and evaluated by tp-report) --runs times for each operator preset, alternating
the presets, and prints one row per run from its report.json: distance, time, the walk's time
over the operator model's own time, the remote hand error rms / max per hand, slips and drops of
the box, the worst one-second real-time factor of the remote simulation (and in brackets that of
the seconds without a machine pause, in which all of the loop's streams fell silent at once: a host
stopping the machine's CPUs), the machine pauses, how far the simulation fell behind the wall clock
at worst and the longest platform stop while the operator walks. The slips are counted twice: by
tp-report from the log (a hand letting go while its command closes the grip) and from
tp-remote-sim's own "slipped" lines in the stack log; a run whose two counts disagree is flagged.
The table and every figure go to OUT/fidelity.json and OUT/fidelity.md.

  tools/tp fidelity [--runs 5] [--presets unexperienced,experienced] [--strategy manipulability]
                    [--scenario paper_path] [--compare KEY=VALUE] [--out out/fidelity-DATE]

--compare runs every (preset, run) twice, once as shipped and once with the loopback stack's
variable KEY set to VALUE (tools/tp demo --var), back to back, so a change is measured side by
side under the same load; the table gets a variant column and the medians of both variants.

--stall PATTERN pauses the demo's processes whose name matches the regular expression PATTERN (e.g.
tp-haptic-arm, or 'tp-.*' for all, as a host that steals the CPU would) with SIGSTOP for a random
--stall-ms (default 20-80) every --stall-every-s on average (exponential gaps, default 1 s), then
resumes them with SIGCONT: how the loop rides out a stalled controller. The pauses are seeded per run
(--seed), counted in the row (stalls, stalled_s) and named in the table's heading.

The demo's multicast port is fixed (TP_LCM_URL): run it alone on the machine or in a network
namespace of its own. Exit status 0 when every run finished, whatever the figures.
"""
import argparse
import datetime
import json
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time

TARGETS = {"hand_rms_m": 0.01, "hand_max_m": 0.05, "walk_excess": 0.02, "stop_s": 0.2,
           "rtf_without_pauses": 0.99, "sim_lost_s": 0.001}


def scenario_for(root, scenario, preset, out):
    """The scenario file with the operator preset as its style (a copy in OUT)."""
    src = scenario if scenario.endswith(".yaml") else os.path.join(root, "config", "scenarios", scenario + ".yaml")
    with open(src) as f:
        text = f.read()
    if not re.search(r"^style:", text, re.M):
        raise SystemExit(f"fidelity: {src} has no top-level 'style:' key to set the operator preset in")
    text = re.sub(r"^style:.*$", f"style: {preset}", text, count=1, flags=re.M)
    path = os.path.join(out, f"{os.path.basename(src)[:-5]}-{preset}.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def pair(j, key):
    v = j.get(key) or {}
    return v.get("left"), v.get("right")


def row_of(report, stack_log, preset, index, variant):
    """One table row from a run's report.json and stack log."""
    run = report["runs"][0]
    grasp, wait, rtf = run.get("grasp") or {}, run.get("waiting") or {}, run.get("real_time_factor") or {}
    slips = [s or 0 for s in pair(grasp, "slips")]
    with open(stack_log, errors="replace") as f:
        logged = sum(1 for line in f if "slipped out of the" in line)
    return {
        "preset": preset, "run": index, "variant": variant,
        "distance_m": run.get("distance_m"), "duration_s": run.get("duration_s"),
        "walk_excess": wait.get("walk_excess_fraction"),
        "hand_rms_m": list(pair(run, "remote_hand_error_rms_m")),
        "hand_max_m": list(pair(run, "remote_hand_error_max_m")),
        "slips": sum(slips), "slips_logged": logged, "drops": (run.get("box") or {}).get("drops"),
        "box_dropped": run.get("box_dropped"),
        "squeeze_max_n": grasp.get("squeeze_max_n"),
        "rtf_worst": rtf.get("worst"),
        "rtf_own": rtf.get("worst_without_pauses"),
        "machine_pauses": rtf.get("machine_pauses"),
        "sim_lag_max_s": rtf.get("lag_max_s"), "sim_lost_s": rtf.get("lost_s"),
        "stop_s": wait.get("longest_platform_stop_s"),
        "breakdown": run.get("hand_error_breakdown"),
    }


def fmt(x, d=3):
    return "-" if x is None else f"{x:.{d}f}"


def cm(x):
    """Metres as centimetres in a table cell."""
    return "-" if x is None else f"{100 * x:.1f}"


def ms(x):
    """Seconds as milliseconds in a table cell."""
    return "-" if x is None else f"{1000 * x:.0f}"


def percent(x):
    """A fraction as a signed percentage in a table cell."""
    return "-" if x is None else f"{100 * x:+.1f} %"


def table(rows):
    head = ("| preset | run | variant | distance [m] | time [s] | walk over own | hand rms L / R [cm] | "
            "hand max L / R [cm] | slips (log / sim) | drops | squeeze max [N] | worst RTF (without pauses) | "
            "pauses | sim late max [ms] | longest stop [s] |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        excess = percent(r["walk_excess"])
        flag = "" if r["slips"] == r["slips_logged"] else " (differ)"
        lines.append(
            f"| {r['preset']} | {r['run']} | {r['variant']} | {fmt(r['distance_m'], 2)} | {fmt(r['duration_s'], 1)} | {excess} | "
            f"{cm(r['hand_rms_m'][0])} / {cm(r['hand_rms_m'][1])} | {cm(r['hand_max_m'][0])} / {cm(r['hand_max_m'][1])} | "
            f"{r['slips']} / {r['slips_logged']}{flag} | {r['drops']} | {fmt(r['squeeze_max_n'], 0)} | "
            f"{fmt(r['rtf_worst'], 2)} ({fmt(r['rtf_own'], 2)}) | {r['machine_pauses']} | {ms(r['sim_lag_max_s'])} | "
            f"{fmt(r['stop_s'], 2)} |")
    return "\n".join(lines)


def verdict(rows):
    """Which runs miss which target of issue 20 (one line per miss)."""
    misses = []
    for r in rows:
        name = f"{r['preset']} run {r['run']} ({r['variant']})"
        for arm, v in zip("LR", r["hand_rms_m"]):
            if v is None or v > TARGETS["hand_rms_m"]:
                misses.append(f"{name}: hand {arm} rms {fmt(v, 4)} m > {TARGETS['hand_rms_m']} m")
        for arm, v in zip("LR", r["hand_max_m"]):
            if v is None or v > TARGETS["hand_max_m"]:
                misses.append(f"{name}: hand {arm} max {fmt(v, 4)} m > {TARGETS['hand_max_m']} m")
        if r["slips"] or r["slips_logged"] or r["box_dropped"]:
            misses.append(f"{name}: {max(r['slips'], r['slips_logged'])} slip(s), dropped: {r['box_dropped']}")
        if r["walk_excess"] is None or r["walk_excess"] > TARGETS["walk_excess"]:
            misses.append(f"{name}: walk {fmt(r['walk_excess'])} over the operator's own time")
        if r["stop_s"] is None or r["stop_s"] > TARGETS["stop_s"]:
            misses.append(f"{name}: platform stopped {fmt(r['stop_s'], 2)} s while the operator walked")
        # Real time: every second in which the machine ran (a second overlapping a machine pause,
        # all of the loop's streams silent at once, reads short by what the simulation is still
        # catching up) within 1 % of real time, and no simulated time given up.
        if r["rtf_own"] is None or r["rtf_own"] < TARGETS["rtf_without_pauses"]:
            misses.append(f"{name}: worst one-second real-time factor without machine pauses {fmt(r['rtf_own'], 3)}")
        if r["sim_lost_s"] is None or r["sim_lost_s"] > TARGETS["sim_lost_s"]:
            misses.append(f"{name}: the simulation gave up {ms(r['sim_lost_s'])} ms of real time")
    return misses


def median(values):
    v = sorted(x for x in values if x is not None)
    if not v:
        return None
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def medians(rows):
    """Per preset and variant: the medians of the figures that a side-by-side comparison is about."""
    head = ("| preset | variant | runs | hand rms L / R [cm] | hand max L / R [cm] | slips | worst RTF (without pauses) | "
            "longest stop [s] | walk over own |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for preset in dict.fromkeys(r["preset"] for r in rows):
        for variant in dict.fromkeys(r["variant"] for r in rows):
            rs = [r for r in rows if r["preset"] == preset and r["variant"] == variant]
            arm = lambda key, i: median(r[key][i] for r in rs)
            excess = percent(median(r["walk_excess"] for r in rs))
            lines.append(
                f"| {preset} | {variant} | {len(rs)} | {cm(arm('hand_rms_m', 0))} / {cm(arm('hand_rms_m', 1))} | "
                f"{cm(arm('hand_max_m', 0))} / {cm(arm('hand_max_m', 1))} | {sum(r['slips'] for r in rs)} | "
                f"{fmt(median(r['rtf_worst'] for r in rs), 2)} ({fmt(median(r['rtf_own'] for r in rs), 2)}) | "
                f"{fmt(median(r['stop_s'] for r in rs), 2)} | "
                f"{excess} |")
    return "\n".join(lines)


def descendants(pid):
    """The pids of every process below pid (from /proc: parent links)."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def comm(pid):
    try:
        with open(f"/proc/{pid}/comm") as f:
            return f.read().strip()
    except OSError:
        return ""


class Staller(threading.Thread):
    """Pauses the processes below root_pid whose name matches pattern (SIGSTOP, then SIGCONT)."""

    def __init__(self, root_pid, pattern, ms, every_s, seed):
        super().__init__(daemon=True)
        self.root_pid, self.pattern, self.ms, self.every_s = root_pid, re.compile(pattern), ms, every_s
        self.rng = random.Random(seed)
        self.stop = threading.Event()
        self.count, self.total_s = 0, 0.0

    def pause_once(self):
        pids = [p for p in descendants(self.root_pid) if self.pattern.fullmatch(comm(p))]
        if not pids:
            return
        length = self.rng.uniform(*self.ms) / 1000
        stopped = []
        try:
            for p in pids:
                try:
                    os.kill(p, signal.SIGSTOP)
                    stopped.append(p)
                except OSError:
                    pass
            time.sleep(length)
        finally:
            for p in stopped:
                try:
                    os.kill(p, signal.SIGCONT)
                except OSError:
                    pass
        self.count += 1
        self.total_s += length

    def run(self):
        while not self.stop.wait(self.rng.expovariate(1 / self.every_s)):
            self.pause_once()


def run_demo(root, args, scenario, run_dir, var, seed):
    """One demo run; its report.json and what was stalled (None if the demo failed)."""
    cmd = [os.path.join(root, "tools", "demo.sh"), "--scenario", scenario, "--strategy", args.strategy,
           "--out", run_dir, "--no-video"] + (["--var", var] if var else [])
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    staller = None
    if args.stall:
        staller = Staller(proc.pid, args.stall, args.stall_ms, args.stall_every_s, seed)
        staller.start()
    try:
        _, err = proc.communicate()
    finally:  # also on Ctrl-C: nothing is left paused
        if staller:
            staller.stop.set()
            staller.join()
    if proc.returncode != 0:
        print(f"fidelity: the demo failed (exit {proc.returncode}):\n{err[-2000:]}", file=sys.stderr)
        return None, None
    with open(os.path.join(run_dir, args.strategy, "report.json")) as f:
        return json.load(f), (staller.count, staller.total_s) if staller else (0, 0.0)


def stall_range(text):
    m = re.fullmatch(r"(\d+(?:\.\d*)?)-(\d+(?:\.\d*)?)", text)
    if not m or not 0 < float(m.group(1)) <= float(m.group(2)) <= 10000:
        raise argparse.ArgumentTypeError(f"needs MIN-MAX in milliseconds, 0 < MIN <= MAX <= 10000 (got '{text}')")
    return float(m.group(1)), float(m.group(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=5, help="runs per preset (default 5)")
    ap.add_argument("--presets", default="unexperienced,experienced")
    ap.add_argument("--strategy", default="manipulability", choices=["manipulability", "arm_workspace"])
    ap.add_argument("--scenario", default="paper_path", help="a name in config/scenarios/ or a file")
    ap.add_argument("--compare", default=None, metavar="KEY=VALUE",
                    help="also run each one with this loopback stack variable, side by side")
    ap.add_argument("--out", default=None)
    ap.add_argument("--stall", default=None, metavar="PATTERN",
                    help="pause the demo's processes whose name matches this regular expression now and then")
    ap.add_argument("--stall-ms", type=stall_range, default=(20.0, 80.0), metavar="MIN-MAX",
                    help="length of a pause [ms] (default 20-80)")
    ap.add_argument("--stall-every-s", type=float, default=1.0, help="mean time between pauses [s] (default 1)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the pauses (run k of a preset uses seed + k)")
    args = ap.parse_args()
    if args.stall is not None:
        try:
            re.compile(args.stall)
        except re.error as e:
            ap.error(f"--stall: '{args.stall}' is not a regular expression ({e})")
    if not args.stall_every_s > 0:
        ap.error(f"--stall-every-s must be positive (got {args.stall_every_s})")
    if args.runs < 1:
        ap.error("--runs must be at least 1")
    if args.compare is not None and not re.fullmatch(r"[A-Z_][A-Z0-9_]*=.+", args.compare):
        ap.error(f"--compare needs KEY=VALUE with an upper-case stack variable (got '{args.compare}')")
    variants = [("shipped", None)] + ([(args.compare, args.compare)] if args.compare else [])
    root = os.environ.get("TP_ROOT") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    out = args.out or os.path.join(root, "out", "fidelity-" + datetime.datetime.now().strftime("%Y%m%d-%H%M%S"))
    os.makedirs(out, exist_ok=True)
    presets = [p for p in args.presets.split(",") if p]
    scenarios = {p: scenario_for(root, args.scenario, p, out) for p in presets}
    rows = []
    for index in range(1, args.runs + 1):
        for preset in presets:  # alternating, so a slow spell of the machine hits both
            for name, var in (variants if index % 2 else variants[::-1]):  # neither always first
                run_dir = os.path.join(out, f"{preset}-{index}" + ("" if var is None else "-compare"))
                print(f"fidelity: {preset} run {index} ({name}) -> {run_dir}", flush=True)
                report, stalls = run_demo(root, args, scenarios[preset], run_dir, var, args.seed + index)
                if report is None:
                    return 1
                stack_log = os.path.join(run_dir, f"{args.strategy}-stack.log")
                rows.append(row_of(report, stack_log, preset, index, name))
                rows[-1]["stalls"], rows[-1]["stalled_s"] = stalls
                print(table(rows[-1:]).splitlines()[-1], flush=True)
    text = table(rows)
    if args.stall:
        text = (f"Processes matching '{args.stall}' paused {args.stall_ms[0]:g}-{args.stall_ms[1]:g} ms every "
                f"{args.stall_every_s:g} s on average: " +
                ", ".join(f"{r['preset']} {r['run']} {r['variant']}: {r['stalls']} ({r['stalled_s']:.1f} s)" for r in rows) +
                "\n\n" + text)
    misses = verdict(rows)
    if args.compare:
        text += "\n\nMedians:\n\n" + medians(rows)
    summary = text + "\n\n" + ("Every target of issue 20 met." if not misses else
                               "Targets missed:\n" + "\n".join("- " + m for m in misses)) + "\n"
    print("\n" + summary)
    with open(os.path.join(out, "fidelity.md"), "w") as f:
        f.write(summary)
    with open(os.path.join(out, "fidelity.json"), "w") as f:
        json.dump({"strategy": args.strategy, "scenario": args.scenario, "compare": args.compare,
                   "stall": args.stall and {"pattern": args.stall, "ms": args.stall_ms, "every_s": args.stall_every_s,
                                            "seed": args.seed},
                   "runs": rows, "misses": misses}, f, indent=2)
    print(f"fidelity: table in {out}/fidelity.md, figures in {out}/fidelity.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
