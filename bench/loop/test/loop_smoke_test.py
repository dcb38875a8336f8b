"""Runs tp-bench-loop for a fraction of a second, on its own loop under load and on the heartbeats
of a loop it spawns, and checks the JSON keys and their consistency.
Usage: loop_smoke_test.py PATH/TO/tp-bench-loop"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

PROGRAM = None
SUMMARY_KEYS = {"count", "min", "mean", "p50", "p90", "p99", "p999", "max"}
URL = "udpm://239.255.76.67:7797?ttl=0"


def run(args, tmp, name):
    out = os.path.join(tmp, name)
    subprocess.run([PROGRAM, *args, "--out", out], check=True, timeout=60)
    with open(out) as f:
        return json.load(f)


class LoopSmokeTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def assertOrdered(self, s):
        self.assertEqual(set(s), SUMMARY_KEYS)
        self.assertLessEqual(s["min"], s["p50"])
        self.assertLessEqual(s["p50"], s["p99"])
        self.assertLessEqual(s["p99"], s["p999"])
        self.assertLessEqual(s["p999"], s["max"])

    def test_measures_its_own_loop_under_load(self):
        doc = run(["--duration", "0.3", "--warmup", "0.1", "--settle", "0", "--load", "1",
                   "--no-publish-heartbeat", "--label", "smoke"], self.tmp.name, "self.json")
        self.assertEqual(doc["benchmark"], "loop")
        self.assertEqual(doc["label"], "smoke")
        self.assertEqual(doc["load"]["busy_processes"], 1)
        self_ = doc["self"]
        self.assertIsInstance(self_["realtime_granted"], bool)
        self.assertEqual(self_["scheduler"], "SCHED_OTHER")
        self.assertGreater(self_["cycles"], 1)
        self.assertEqual(self_["period_us"]["count"], self_["cycles"])  # warm-up gives the first
        self.assertEqual(self_["wake_latency_us"]["count"], self_["cycles"])
        for k in ("period_us", "jitter_us", "wake_latency_us"):
            self.assertOrdered(self_[k])
        self.assertGreaterEqual(self_["wake_latency_us"]["min"], 0.0)
        self.assertGreaterEqual(self_["jitter_us"]["min"], 0.0)
        # An absolute-deadline loop cannot wake earlier than its period on average.
        self.assertGreaterEqual(self_["period_us"]["mean"], 999.0)

    def test_measures_a_spawned_process_from_its_heartbeats_and_stops_it(self):
        pidfile = os.path.join(self.tmp.name, "pid")
        spawn = (f"echo $$ > {pidfile}; exec {PROGRAM} --duration 60 --lcm-url '{URL}' "
                 f"--out /dev/null")
        doc = run(["--no-self", "--heartbeat", "^tp-bench-loop$", "--lcm-url", URL,
                   "--spawn", spawn, "--settle", "0.5", "--warmup", "0.2", "--duration", "1.0"],
                  self.tmp.name, "heartbeat.json")
        self.assertEqual(doc["self"], "not measured (--no-self)")
        self.assertEqual(doc["load"]["commands"][0]["alive_at_end"], True)
        hb = doc["heartbeat"]
        self.assertEqual(hb["regex"], "^tp-bench-loop$")
        self.assertEqual(len(hb["processes"]), 1)
        p = hb["processes"][0]
        self.assertEqual(p["process"], "tp-bench-loop")
        self.assertGreater(p["heartbeats"], 1)
        self.assertEqual(p["period_target_us"], 1000.0)
        self.assertGreater(p["cycles"], 0)
        self.assertGreater(p["rate_hz"], 0)
        for k in ("window_period_p50_us", "window_period_max_us", "window_jitter_p99_us"):
            self.assertOrdered(p[k])
            self.assertEqual(p[k]["count"], p["heartbeats"])
        # The spawned 60 s loop was stopped (and reaped) when the measurement ended.
        with open(pidfile) as f:
            pid = int(f.read())
        with self.assertRaises(ProcessLookupError):
            os.kill(pid, 0)


if __name__ == "__main__":
    PROGRAM = sys.argv.pop(1)
    unittest.main()
