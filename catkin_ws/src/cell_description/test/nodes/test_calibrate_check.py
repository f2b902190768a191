#!/usr/bin/env python3
"""rostest: scripts/calibrate_check.py on the running camera_drift cell (test/calibrate_check.test),
as `./cell calibrate-check` runs it: until the scenario is over, then the table. The left camera
(knocked 5 cm and 2 degrees at 3 s) is FAULT with a pose error near the drift, the right one ok
with none; the exit status is 1 (a camera off its calibration)."""
import os
import re
import subprocess
import sys
import unittest

import rostest

# The repository's scripts/ (beside catkin_ws/; the package's test/ is linked from the root).
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SCRIPT = os.path.realpath(os.path.join(ROOT, "..", "..", "..", "scripts", "calibrate_check.py"))


class CalibrateCheck(unittest.TestCase):
    def test_the_knocked_camera_is_reported_and_the_other_passes(self):
        run = subprocess.run([sys.executable, SCRIPT, "checks:=1000", "timeout_s:=100"], capture_output=True, text=True,
                             timeout=110)
        print(run.stdout)
        self.assertEqual(run.returncode, 1, run.stdout + run.stderr)
        rows = {}
        for line in run.stdout.splitlines():
            m = re.match(r"(kinect_inner_\w+)\s+(\d+)\s+(\w+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)°", line)
            if m:
                rows[m.group(1)] = (int(m.group(2)), m.group(3), float(m.group(6)), float(m.group(7)))
        self.assertIn("kinect_inner_left", rows, run.stdout)
        self.assertIn("kinect_inner_right", rows, run.stdout)
        checks, verdict, moved_mm, turned_deg = rows["kinect_inner_left"]
        self.assertEqual(verdict, "FAULT")
        # The drift: 50 mm and 2.0 degrees (the calibration check's own tolerance in its gtest: 5 mm, 0.15 degree).
        self.assertLess(abs(moved_mm - 50.0), 5.0)
        self.assertLess(abs(turned_deg - 2.0), 0.15)
        checks, verdict, moved_mm, turned_deg = rows["kinect_inner_right"]
        self.assertEqual(verdict, "ok")
        self.assertGreaterEqual(checks, 4)
        self.assertLess(moved_mm, 5.0)
        self.assertIn("the scenario is over", run.stdout)


if __name__ == "__main__":
    rostest.rosrun("cell_description", "calibrate_check", CalibrateCheck)
