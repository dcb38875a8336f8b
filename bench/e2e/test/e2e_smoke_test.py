"""Runs tp-bench-e2e for a fraction of a second against a stand-in for the stack (this script
publishes the five channels of the left chain in causal order at about 1 kHz, the haptic state
rendering the negated force of the wrench before it) and checks the JSON keys and that every
measure found matches. Usage: e2e_smoke_test.py PATH/TO/tp-bench-e2e (PYTHONPATH: tp lcmtypes)."""
import json
import os
import random
import subprocess
import sys
import tempfile
import time
import unittest

import lcm
import tp  # generated Python types of lcmtypes/

PROGRAM = None
URL = "udpm://239.255.76.67:7808?ttl=0"
SUMMARY_KEYS = {"count", "min", "mean", "p50", "p90", "p99", "p999", "max"}
HOPS = {"sensor_to_state", "state_to_command", "command_to_remote", "remote_to_wrench",
        "wrench_to_state"}


def publish_chain(seconds):
    bus = lcm.LCM(URL)
    wrench = tp.wrench_t()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        bus.publish("HAPTIC_LEFT_SENSOR", tp.haptic_sensor_t().encode())
        state = tp.haptic_state_t()
        state.f_environment_W = [-wrench.force[0], -wrench.force[1], -wrench.force[2], 0, 0, 0]
        bus.publish("HAPTIC_LEFT_STATE", state.encode())
        bus.publish("REMOTE_LEFT_ARM_COMMAND", tp.remote_arm_command_t().encode())
        bus.publish("REMOTE_STATE", tp.remote_state_t().encode())
        wrench = tp.wrench_t()
        wrench.force = [random.random(), random.random(), random.random()]
        bus.publish("REMOTE_LEFT_WRENCH", wrench.encode())
        time.sleep(0.001)


class E2eSmokeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        out = os.path.join(cls.tmp.name, "e2e.json")
        proc = subprocess.Popen([PROGRAM, "--lcm-url", URL, "--settle", "0.2", "--duration", "0.3",
                                 "--out", out])
        publish_chain(0.8)
        proc.wait(timeout=30)
        assert proc.returncode == 0, proc.returncode
        with open(out) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def assertSummary(self, entry):
        s = entry["latency_us"]
        self.assertEqual(set(s), SUMMARY_KEYS)
        self.assertGreater(s["count"], 0)
        self.assertGreater(s["min"], 0.0)
        self.assertLessEqual(s["min"], s["p50"])
        self.assertLessEqual(s["p50"], s["p99"])
        self.assertLessEqual(s["p99"], s["max"])

    def test_reports_every_hop_with_both_methods(self):
        self.assertEqual(self.doc["benchmark"], "e2e")
        self.assertEqual(set(self.doc["hops"]), HOPS)
        for name, hop in self.doc["hops"].items():
            for method in ("next_output", "latest_input"):
                with self.subTest(hop=name, method=method):
                    self.assertSummary(hop[method])

    def test_chains_are_followed_and_the_rendered_force_matched(self):
        received = self.doc["received"]
        for ch in ("sensor", "state", "command", "remote", "wrench"):
            self.assertGreater(received[ch], 0, ch)
        self.assertEqual(received["undecodable"], 0)
        for key in ("wrench_to_rendered", "forward", "return", "round_trip"):
            with self.subTest(key):
                self.assertSummary(self.doc[key])
        # The stand-in renders every wrench in the next cycle's state: nothing goes unmatched but
        # the last ones of the window.
        r = self.doc["wrench_to_rendered"]
        self.assertLessEqual(r["unmatched"], 2)
        self.assertGreater(self.doc["round_trip"]["latency_us"]["p50"],
                           self.doc["forward"]["latency_us"]["p50"])


if __name__ == "__main__":
    PROGRAM = sys.argv.pop(1)
    unittest.main()
