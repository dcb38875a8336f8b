"""Runs tp-bench-messaging for a fraction of a second and checks its JSON: every variant of every
message type reported, counts consistent, payload sizes equal to what the Python LCM types encode,
latencies positive (both processes read one monotonic clock, so an arrival cannot precede its send).
Usage: messaging_smoke_test.py PATH/TO/tp-bench-messaging  (PYTHONPATH must hold the tp lcmtypes)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import tp  # generated Python types of lcmtypes/

PROGRAM = None
SUMMARY_KEYS = {"count", "min", "mean", "p50", "p90", "p99", "p999", "max"}


class MessagingSmokeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        out = os.path.join(cls.tmp.name, "messaging.json")
        cmd = [PROGRAM, "--messages", "wrench_t,haptic_state_t,remote_state_t",
               "--duration", "0.2", "--block", "0.1", "--warmup", "0.05", "--rate", "1000",
               "--port-base", "7798", "--udp-port", "15110", "--out", out]
        subprocess.run(cmd, check=True, timeout=60)
        with open(out) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def results(self):
        return {(r["message"], r["variant"]): r for r in self.doc["results"]}

    def test_reports_every_variant_of_every_message(self):
        self.assertEqual(self.doc["benchmark"], "messaging")
        self.assertEqual(set(self.results()),
                         {(m, v) for m in ("wrench_t", "haptic_state_t", "remote_state_t")
                          for v in ("tp", "lcm", "udp")})
        self.assertEqual(set(self.doc["realtime_granted"]), {"sender", "receiver"})

    def test_sends_exactly_rate_times_duration_and_accounts_for_each_message(self):
        for key, r in self.results().items():
            with self.subTest(key):
                self.assertEqual(r["sent"], 200)  # 2 blocks of 0.1 s at 1 kHz, warm-up excluded
                self.assertEqual(r["send_errors"], 0)
                self.assertEqual(r["received"] + r["lost"], r["sent"])
                self.assertGreater(r["received"], 0)
                self.assertEqual(r["unexpected"], 0)
                self.assertEqual(r["latency_us"]["count"], r["received"])

    def test_latencies_are_positive_and_ordered(self):
        for key, r in self.results().items():
            with self.subTest(key):
                s = r["latency_us"]
                self.assertEqual(set(s), SUMMARY_KEYS)
                self.assertGreater(s["min"], 0.0)
                self.assertLessEqual(s["min"], s["p50"])
                self.assertLessEqual(s["p50"], s["p99"])
                self.assertLessEqual(s["p99"], s["p999"])
                self.assertLessEqual(s["p999"], s["max"])

    def test_payload_sizes_match_the_python_encoding(self):
        r = self.results()
        self.assertEqual(r[("wrench_t", "tp")]["payload_bytes"], len(tp.wrench_t().encode()))
        self.assertEqual(r[("haptic_state_t", "udp")]["payload_bytes"],
                         len(tp.haptic_state_t().encode()))
        empty_remote = len(tp.remote_state_t().encode())
        self.assertGreater(r[("remote_state_t", "lcm")]["payload_bytes"], empty_remote + 6 * 56)

    def test_reports_ratios_to_raw_lcm(self):
        ratios = {x["message"]: x for x in self.doc["ratios"]}
        self.assertEqual(set(ratios), {"wrench_t", "haptic_state_t", "remote_state_t"})
        for m, x in ratios.items():
            with self.subTest(m):
                expected = self.results()[(m, "tp")]["latency_us"]["p50"] / \
                    self.results()[(m, "lcm")]["latency_us"]["p50"]
                self.assertAlmostEqual(x["tp_over_lcm_p50"], expected, places=6)
                for k in ("tp_over_lcm_p99", "lcm_over_udp_p50", "tp_minus_lcm_p50_us"):
                    self.assertIn(k, x)


if __name__ == "__main__":
    PROGRAM = sys.argv.pop(1)
    unittest.main()
