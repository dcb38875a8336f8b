#!/usr/bin/env python3
"""Merges the parts bench/run.sh wrote (Google Benchmark JSON, tp-bench-messaging and tp-bench-loop
JSON, tp-bench-e2e JSON) into one results JSON with the machine description, and prints a table of medians and ratios.
Usage: results.py --parts DIR --out FILE [--mode full|quick|smoke] [--repetitions N] [--root DIR]"""
import argparse
import datetime
import glob
import json
import os
import platform
import subprocess
import sys


def read(path, default=""):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        return default


def machine(parts, root):
    cpuinfo = read("/proc/cpuinfo")
    model = next((l.split(":", 1)[1].strip() for l in cpuinfo.splitlines()
                  if l.startswith("model name")), platform.processor())
    flags = next((l.split(":", 1)[1].split() for l in cpuinfo.splitlines()
                  if l.startswith("flags")), [])
    version = platform.version()
    cmdline = read("/proc/cmdline")
    isolated = [a.split("=", 1)[1] for a in cmdline.split() if a.startswith("isolcpus=")]
    commit = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip() != ""
    return {
        "nproc": os.cpu_count(),
        "cpu_model": model,
        "virtual_machine": "hypervisor" in flags,
        "kernel_release": platform.release(),
        "kernel_version": version,
        "preempt_rt": read("/sys/kernel/realtime") == "1" or "PREEMPT_RT" in version,
        "preempt": next((w for w in ("PREEMPT_RT", "PREEMPT_DYNAMIC", "PREEMPT") if w in version),
                        "none"),
        "isolcpus": isolated[0] if isolated else "",
        "sched_rt_runtime_us": read("/proc/sys/kernel/sched_rt_runtime_us"),
        "sched_fifo_allowed": read(os.path.join(parts, "fifo.txt")) == "yes",
        "loadavg_start": read(os.path.join(parts, "loadavg_start.txt")),
        "loadavg_end": read(os.path.join(parts, "loadavg_end.txt")),
        "git_commit": commit + ("-dirty" if dirty else ""),
    }


def load_json(path, notes):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        notes.append(f"unreadable {os.path.basename(path)}: {e}")
        return None


def gbench_medians(doc):
    """{benchmark name: (real_time, cpu_time, unit)} of the median aggregates (or plain runs)."""
    out = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        if b.get("error_occurred"):
            out[name] = (float("nan"), float("nan"), "error: " + b.get("error_message", ""))
            continue
        out[name] = (b["real_time"], b["cpu_time"], b.get("time_unit", "ns"))
    return out


def to_ns(value, unit):
    return value * {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}.get(unit, float("nan"))


def fmt(x, digits=1):
    if x is None or x != x:
        return "-"
    return f"{x:.{digits}f}"


def codec_summary(medians):
    """Per message type: cpu ns of each codec benchmark and our-layer / raw ratio."""
    rows = {}
    for name, (real, cpu, unit) in medians.items():
        kind, _, msg = name.partition("/")
        rows.setdefault(msg, {})[kind] = {"real_ns": to_ns(real, unit), "cpu_ns": to_ns(cpu, unit)}
    for msg, r in rows.items():
        if "PubSubMemoryBus" in r and "RawRoundTrip" in r:
            raw = r["RawRoundTrip"]["cpu_ns"]
            r["pubsub_over_raw_cpu"] = r["PubSubMemoryBus"]["cpu_ns"] / raw if raw else None
    return rows


def controllers_summary(doc):
    """Per benchmark of bench_controllers: median real and cpu time [ns], and the physics
    real-time factor (median over repetitions of the counter)."""
    rows = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("error_occurred"):
            continue
        unit = b.get("time_unit", "ns")
        row = {"real_ns": to_ns(b["real_time"], unit), "cpu_ns": to_ns(b["cpu_time"], unit)}
        if "real_time_factor" in b:
            row["real_time_factor"] = b["real_time_factor"]
        rows[b.get("run_name", b["name"])] = row
    return rows


def e2e_summary(doc):
    """p50/p99 [us] of the end-to-end measures and of each hop (both hop methods)."""
    def pick(entry):
        s = entry["latency_us"]
        return {"p50": s["p50"], "p99": s["p99"], "max": s["max"], "count": s["count"],
                "unmatched": entry["unmatched"]}
    out = {k: pick(doc[k]) for k in ("forward", "return", "round_trip", "wrench_to_rendered")}
    out["hops"] = {h: {m: pick(x[m]) for m in x} for h, x in doc["hops"].items()}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--parts", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--mode", default="full")
    ap.add_argument("--repetitions", type=int, default=0)
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    a = ap.parse_args()

    notes = [l for l in read(os.path.join(a.parts, "notes.txt")).splitlines() if l]
    gbench = {}
    for path in sorted(glob.glob(os.path.join(a.parts, "gbench_*.json"))):
        doc = load_json(path, notes)
        if doc is not None:
            gbench[os.path.basename(path)[len("gbench_"):-len(".json")]] = doc
    messaging = [d for p in sorted(glob.glob(os.path.join(a.parts, "messaging_*.json")))
                 if (d := load_json(p, notes)) is not None]
    order = ["idle", "idle-fifo", "busy", "busy-fifo", "haptic-arm-alone", "haptic-arm-alone-fifo",
             "stack", "stack-fifo"]
    loops = [d for p in glob.glob(os.path.join(a.parts, "loop_*.json"))
             if (d := load_json(p, notes)) is not None]
    loops.sort(key=lambda d: order.index(d["label"]) if d["label"] in order else len(order))

    # e2e.json: the stack at normal scheduling; e2e_lanes.json: the same on lanes (lanes=1);
    # e2e_fifo.json: every loop at SCHED_FIFO; e2e_loop.json: only the four processes of the left
    # arm's haptic loop, on lanes.
    e2e_runs = {}
    for key in ("e2e", "e2e_lanes", "e2e_loop", "e2e_fifo"):
        path = os.path.join(a.parts, key + ".json")
        if os.path.exists(path) and (doc := load_json(path, notes)) is not None:
            e2e_runs[key] = doc

    m = machine(a.parts, a.root)
    result = {
        "schema": 1,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "mode": a.mode,
        "repetitions": a.repetitions,
        "machine": m,
        "google_benchmark": gbench,
        "messaging": messaging,
        "loop": loops,
        "e2e": e2e_runs.get("e2e"),
        "e2e_lanes": e2e_runs.get("e2e_lanes"),
        "e2e_fifo": e2e_runs.get("e2e_fifo"),
        "e2e_loop": e2e_runs.get("e2e_loop"),
        "notes": notes,
        "summary": {},
    }
    medians = {name: gbench_medians(doc) for name, doc in gbench.items()}
    if "bench_codec" in medians:
        result["summary"]["codec"] = codec_summary(medians["bench_codec"])
    if "bench_controllers" in gbench:
        result["summary"]["controllers"] = controllers_summary(gbench["bench_controllers"])
    for key, doc in e2e_runs.items():
        result["summary"][key] = e2e_summary(doc)
    result["summary"]["messaging"] = [
        {"rt_priority_requested": d["rt_priority_requested"],
         "realtime_granted": d["realtime_granted"], "ratios": d["ratios"]} for d in messaging]
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")

    p = print
    p(f"\n== tp benchmarks ({a.mode}) on {m['cpu_model']}, {m['nproc']} CPUs, "
      f"kernel {m['kernel_release']} ({m['preempt']}{', VM' if m['virtual_machine'] else ''}), "
      f"load average {m['loadavg_start']} -> {m['loadavg_end']}, SCHED_FIFO "
      f"{'allowed' if m['sched_fifo_allowed'] else 'not allowed'}")
    for name, med in medians.items():
        if name in ("bench_codec", "bench_controllers"):
            continue
        p(f"\n-- {name}: median of {a.repetitions} repetitions")
        p(f"{'benchmark':<52} {'real':>12} {'cpu':>12}")
        for bname, (real, cpu, unit) in med.items():
            p(f"{bname:<52} {fmt(real, 3):>9} {unit:<2} {fmt(cpu, 3):>9} {unit:<2}")
    if "codec" in result["summary"]:
        p(f"\n-- bench_codec: median cpu time [ns] of {a.repetitions} repetitions "
          "(ratio: our Publisher/MemoryBus/Subscriber path over raw encode+decode)")
        cols = ["Encode", "Decode", "RawRoundTrip", "MemoryBusRaw", "PubSubMemoryBus"]
        p(f"{'message':<22}" + "".join(f"{c:>16}" for c in cols) + f"{'ratio':>8}")
        for msg, r in sorted(result["summary"]["codec"].items()):
            p(f"{msg:<22}" + "".join(f"{fmt(r.get(c, {}).get('cpu_ns'), 1):>16}" for c in cols)
              + f"{fmt(r.get('pubsub_over_raw_cpu'), 2):>8}")
    if "controllers" in result["summary"]:
        p(f"\n-- bench_controllers: median of {a.repetitions} repetitions, one cycle [us] "
          "(physics: 1 ms simulated per step; real-time factor = 1 ms / wall time)")
        p(f"{'benchmark':<36}{'real':>10}{'cpu':>10}{'RTF':>8}")
        for bname, r in result["summary"]["controllers"].items():
            p(f"{bname:<36}{fmt(r['real_ns'] / 1e3, 3):>10}{fmt(r['cpu_ns'] / 1e3, 3):>10}"
              f"{fmt(r.get('real_time_factor'), 2):>8}")
    for d in messaging:
        g = d["realtime_granted"]
        p(f"\n-- messaging: one-way latency [us] at {fmt(d['rate_hz'], 0)} Hz, {d['duration_s']} s "
          f"per variant, rt priority {d['rt_priority_requested']} (granted: sender "
          f"{g['sender']}, receiver {g['receiver']})")
        p(f"{'message':<16}{'bytes':>6} {'variant':<8}{'p50':>9}{'p99':>9}{'p99.9':>9}{'max':>10}"
          f"{'lost':>7}")
        for r in d["results"]:
            s = r["latency_us"]
            p(f"{r['message']:<16}{r['payload_bytes']:>6} {r['variant']:<8}{fmt(s['p50']):>9}"
              f"{fmt(s['p99']):>9}{fmt(s['p999']):>9}{fmt(s['max']):>10}{r['lost']:>7}")
        for x in d["ratios"]:
            p(f"  {x['message']:<16} tp/lcm p50 {fmt(x.get('tp_over_lcm_p50'), 2)} "
              f"p99 {fmt(x.get('tp_over_lcm_p99'), 2)} p99.9 {fmt(x.get('tp_over_lcm_p999'), 2)}"
              f" (tp-lcm p50 {fmt(x.get('tp_minus_lcm_p50_us'))} us); lcm/udp p50 "
              f"{fmt(x.get('lcm_over_udp_p50'), 2)}")
    if loops:
        p("\n-- loop: 1 kHz tp::PeriodicLoop, period jitter |T_k - 1 ms| and wake-up latency [us]")
        p(f"{'run':<24}{'sched':<12}{'cycles':>8}{'jit p50':>9}{'p99':>9}{'p99.9':>9}{'max':>10}"
          f"{'lat p50':>9}{'lat p99':>9}{'lat max':>10}{'missed':>8}")
        for d in loops:
            s = d["self"]
            if isinstance(s, dict):
                j, w = s["jitter_us"], s["wake_latency_us"]
                sched = s["scheduler"] if s["realtime_granted"] or not d["rt_priority_requested"] \
                    else "FIFO denied"
                p(f"{d['label']:<24}{sched:<12}{s['cycles']:>8}{fmt(j['p50']):>9}{fmt(j['p99']):>9}"
                  f"{fmt(j['p999']):>9}{fmt(j['max']):>10}{fmt(w['p50']):>9}{fmt(w['p99']):>9}"
                  f"{fmt(w['max']):>10}{s['missed_slots']:>8}")
            for c in d["load"]["commands"]:
                if not c["alive_at_end"]:
                    p(f"  warning: '{c['command']}' exited before the end of run '{d['label']}'")
        beats = [(d["label"], x) for d in loops for x in d.get("heartbeat", {}).get("processes", [])]
        if beats:
            p("\n-- loop, from TP_HEARTBEAT (per-window values over the run) [us]")
            p(f"{'run':<24}{'process':<26}{'rate Hz':>9}{'jit p99 med':>12}{'jit p99 max':>12}"
              f"{'per max':>10}{'overruns':>9}")
            for label, x in beats:
                p(f"{label:<24}{x['process']:<26}{fmt(x['rate_hz']):>9}"
                  f"{fmt(x['window_jitter_p99_us']['p50']):>12}"
                  f"{fmt(x['window_jitter_p99_us']['max']):>12}"
                  f"{fmt(x['window_period_max_us']['max']):>10}{x['overruns']:>9}")
    for key, e2e in e2e_runs.items():
        x = result["summary"][key]
        what = {"e2e_fifo": "loopback stack at SCHED_FIFO",
                "e2e_lanes": "loopback stack at normal scheduling, lanes=1",
                "e2e_loop": "its haptic loop alone (4 processes), lanes=1"}.get(
            key, "loopback stack at normal scheduling")
        p(f"\n-- end to end ({e2e['side']} arm, {what}, {e2e['duration_s']} s): "
          "receive times at one subscriber [us]")
        p(f"{'measure':<36}{'p50':>9}{'p99':>9}{'max':>10}{'count':>8}{'unmatched':>10}")
        rows = [(k, x[k]) for k in ("forward", "return", "round_trip", "wrench_to_rendered")]
        rows += [(f"{h} ({'next' if mth == 'next_output' else 'latest'})", v)
                 for h, hop in x["hops"].items() for mth, v in hop.items()]
        for k, v in rows:
            p(f"{k:<36}{fmt(v['p50']):>9}{fmt(v['p99']):>9}{fmt(v['max']):>10}{v['count']:>8}"
              f"{v['unmatched']:>10}")
        for c in e2e["commands"]:
            if not c["alive_at_end"]:
                p(f"  warning: '{c['command']}' exited before the end of the end-to-end run")
    for n in notes:
        p(f"note: {n}")
    p(f"\nresults: {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
