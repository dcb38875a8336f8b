"""Runs bench/run.sh --smoke against a build directory (our Google Benchmark binary only) and checks
the merged results JSON: machine description, Google Benchmark medians, both messaging runs, the
four loop runs, the codec summary, and the printed table.
Usage: run_smoke_test.py SOURCE_DIR BUILD_DIR"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE = BUILD = None


class RunSmokeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        out = os.path.join(cls.tmp.name, "results.json")
        proc = subprocess.run(
            [os.path.join(SOURCE, "bench", "run.sh"), "--smoke", "--build", BUILD, "--out", out,
             "--binaries", "^bench_codec$", "--port-base", "7794"],
            capture_output=True, text=True, timeout=240)
        cls.stdout, cls.stderr = proc.stdout, proc.stderr
        if proc.returncode != 0:
            raise AssertionError(f"run.sh failed ({proc.returncode}):\n{proc.stderr}")
        with open(out) as f:
            cls.doc = json.load(f)
        cls.parts = os.path.join(cls.tmp.name, "parts")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_describes_the_machine(self):
        m = self.doc["machine"]
        self.assertEqual(m["nproc"], os.cpu_count())
        for k in ("cpu_model", "kernel_release", "preempt_rt", "sched_fifo_allowed",
                  "loadavg_start", "git_commit"):
            self.assertIn(k, m)
        self.assertIsInstance(m["preempt_rt"], bool)
        self.assertEqual(self.doc["mode"], "smoke")

    def test_keeps_google_benchmark_median_aggregates(self):
        gb = self.doc["google_benchmark"]
        self.assertEqual(list(gb), ["bench_codec"])
        medians = [b for b in gb["bench_codec"]["benchmarks"]
                   if b.get("aggregate_name") == "median"]
        self.assertEqual(len(medians), 15 * 5)  # 15 message types x 5 benchmarks
        self.assertFalse(any(b.get("run_type") == "iteration"
                             for b in gb["bench_codec"]["benchmarks"]))

    def test_summarises_the_codec_per_message_type(self):
        codec = self.doc["summary"]["codec"]
        self.assertEqual(len(codec), 15)
        for msg, r in codec.items():
            with self.subTest(msg):
                self.assertGreater(r["pubsub_over_raw_cpu"], 0)
                self.assertAlmostEqual(r["pubsub_over_raw_cpu"],
                                       r["PubSubMemoryBus"]["cpu_ns"] / r["RawRoundTrip"]["cpu_ns"])

    def test_runs_messaging_with_and_without_sched_fifo(self):
        self.assertEqual([d["rt_priority_requested"] for d in self.doc["messaging"]], [0, 80])
        for d in self.doc["messaging"]:
            self.assertEqual(len(d["results"]), 9)

    def test_runs_the_four_loop_configurations_in_order(self):
        labels = [d["label"] for d in self.doc["loop"]]
        self.assertEqual(labels, ["idle", "idle-fifo", "busy", "busy-fifo"])
        self.assertEqual(self.doc["loop"][2]["load"]["busy_processes"], os.cpu_count())

    def test_notes_what_it_skipped_and_prints_the_table(self):
        self.assertTrue(any("loopback-stack" in n for n in self.doc["notes"]))
        self.assertTrue(any("end to end" in n for n in self.doc["notes"]))
        self.assertIsNone(self.doc["e2e"])
        self.assertIn("bench_codec", self.stdout)
        self.assertIn("tp/lcm p50", self.stdout)
        self.assertIn("busy-fifo", self.stdout)


if __name__ == "__main__":
    SOURCE, BUILD = sys.argv.pop(1), sys.argv.pop(1)
    unittest.main()
