"""Runs bench_controllers for a fraction of a second and checks its JSON: every benchmark ran
without error, and the physics step reports its real-time factor.
Usage: controllers_smoke_test.py PATH/TO/bench_controllers  (TP_ROOT: the repository)."""
import json
import subprocess
import sys
import unittest

PROGRAM = None
EXPECTED = {"HapticArmCycle", "Vishard7InverseKinematics", "Vishard7DampedLeastSquares",
            "PlatformCycle/manipulability",
            "PlatformCycle/arm_workspace", "RemoteArmInverseKinematics", "RemoteSimStep",
            "RemoteSimJammed/shipped", "RemoteSimJammed/hull", "RemoteSimJammed/iterations20",
            "PassivityCycle"}


class ControllersSmokeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        out = subprocess.run([PROGRAM, "--benchmark_min_time=0.001", "--benchmark_format=json"],
                             check=True, timeout=60, capture_output=True, text=True).stdout
        cls.runs = {b["name"]: b for b in json.loads(out)["benchmarks"]}

    def test_every_benchmark_ran(self):
        self.assertEqual(set(self.runs), EXPECTED)
        for name, b in self.runs.items():
            with self.subTest(name):
                self.assertNotIn("error_occurred", b)
                self.assertGreater(b["iterations"], 0)
                self.assertGreater(b["cpu_time"], 0)

    def test_haptic_arm_runs_and_physics_reports_its_real_time_factor(self):
        self.assertEqual(self.runs["HapticArmCycle"]["running"], 1)
        step = self.runs["RemoteSimStep"]
        self.assertEqual(step["time_step_s"], 0.001)
        self.assertGreater(step["real_time_factor"], 0)
        self.assertEqual(step["grasped"], 0)


if __name__ == "__main__":
    PROGRAM = sys.argv.pop(1)
    unittest.main()
