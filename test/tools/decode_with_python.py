#!/usr/bin/env python3
"""Upstream LCM Python binding + the generated `tp` package decode what tp-test-publisher sends.

usage: decode_with_python.py LCM_URL COUNT   (prints "ready" once subscribed, then one JSON summary)
Checks every field against the formulas of test/tools/test_messages.hpp (written again here, on
purpose: an independent reading of the same bytes). Exit 0 when COUNT messages of each channel
arrived and all matched.
"""
import json
import select
import sys
import time

import lcm
import tp

url, count = sys.argv[1], int(sys.argv[2])
got = {"HAPTIC_LEFT_STATE": [], "REMOTE_STATE": [], "TP_HEARTBEAT": []}
errors = []


def check(cond, what):
    if not cond:
        errors.append(what)


def on_haptic(channel, data):
    m = tp.haptic_state_t.decode(data)
    s = m.seq
    check(m.side == s % 2, f"side {s}")
    for i in range(7):
        check(m.q[i] == 0.001 * s + 0.1 * i, f"q[{i}] {s}")
    check(m.p_WE_W[0] == 1e-3 * s and m.p_WE_W[1] == -2e-3 * s and m.p_WE_W[2] == 1.0, f"p_WE_W {s}")
    check(m.manipulability == 0.5 + 1e-4 * (s % 100), f"manipulability {s}")
    check(m.flags == s % 8, f"flags {s}")
    got[channel].append(s)


def on_remote(channel, data):
    m = tp.remote_state_t.decode(data)
    s = m.seq
    check(m.num_objects == s % 3 + 1 and len(m.objects) == m.num_objects, f"num_objects {s}")
    for k, o in enumerate(m.objects):
        check(o.name == f"obj{k}", f"name {s}")
        check(list(o.p) == [k, 0.5 * s, -1.0], f"p {s} {list(o.p)}")
    check(m.base_x == 0.25 * s and m.grasp_left == (s % 2 == 1), f"base {s}")
    got[channel].append(s)


def on_heartbeat(channel, data):
    m = tp.heartbeat_t.decode(data)
    if m.process != "tp-test-publisher":
        return  # other processes' heartbeats on a shared test port
    check(m.status == f"seq {m.seq}, ok" and m.cycles == m.seq, f"heartbeat {m.seq}")
    check(m.state == tp.heartbeat_t.RUNNING, "state")
    got[channel].append(m.seq)


lc = lcm.LCM(url)
lc.subscribe("HAPTIC_LEFT_STATE", on_haptic)
lc.subscribe("REMOTE_STATE", on_remote)
lc.subscribe("TP_HEARTBEAT", on_heartbeat)
print("ready", flush=True)
deadline = time.monotonic() + 30
while time.monotonic() < deadline and any(len(v) < count for v in got.values()):
    r, _, _ = select.select([lc.fileno()], [], [], 0.1)
    if r:
        lc.handle()
summary = {"counts": {k: len(v) for k, v in got.items()},
           "in_order": all(v == sorted(v) for v in got.values()),
           "errors": errors[:10]}
print(json.dumps(summary), flush=True)
sys.exit(0 if not errors and all(len(v) >= count for v in got.values()) and summary["in_order"] else 1)
