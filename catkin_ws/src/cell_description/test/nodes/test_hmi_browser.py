#!/usr/bin/env python3
"""rostest: the HMI in a real browser, then the HMI killed.
1. Runs the browser suite (catkin_ws/src/cell_hmi/test/browser/hmi_browser.mjs: playwright-core
   driving Debian's chromium) against the running cell and the HMI: login, the shipped session,
   a parameter, an intervention, a refused request with its reason, the after-process view, the
   CSV; on a seeded finished session (hmi_seed_history) the verdict per zone, before/after, the
   zoom to a region and the suggestion for the next part. It prints the latency from a ROS
   message at the HMI to the page updated.
2. kill -9 of the HMI: the safety manager's speed commands go on at their rate, its state and the
   robot's stay what they were, and the robot's safety link stays up (a web server's death is no
   event of the safety chain).
3. The session's report from the database, printed to PDF by headless Chromium (hmi_report)."""
import os
import signal
import subprocess
import sys
import threading
import time
import unittest
import urllib.request

import rospy
import rostest
from cell_msgs.msg import RobotStatus, SafetyState, SpeedCommand


class Watch:
    def __init__(self):
        self.lock = threading.Lock()
        self.samples = []  # (wall time, what)
        rospy.Subscriber("/safety/state", SafetyState, lambda m: self.add(("safety", m.state)), queue_size=100)
        rospy.Subscriber("/robot/status", RobotStatus,
                         lambda m: self.add(("robot", m.state, bool(m.safety_link_ok), bool(m.motors_on))), queue_size=100)
        rospy.Subscriber("/safety/speed_command", SpeedCommand, lambda m: self.add(("speed",)), queue_size=100)

    def add(self, what):
        with self.lock:
            self.samples.append((time.time(), what))

    def last_state(self):
        with self.lock:
            for _, w in reversed(self.samples):
                if w[0] == "safety":
                    return w[1]
        return None

    def between(self, t0, t1):
        with self.lock:
            return [w for t, w in self.samples if t0 <= t < t1]


def hmi_pids():
    out = subprocess.run(["pgrep", "-f", "__name:=cell_hmi"], capture_output=True, text=True).stdout.split()
    return [int(p) for p in out]


class HmiBrowser(unittest.TestCase):
    def settle(self, watch):
        """Waits until the safety manager has been at full speed for 5 s on end (the cell's own
        start-up transients over)."""
        until, steady_since = time.time() + 120, None
        while time.time() < until:
            steady_since = (steady_since or time.time()) if watch.last_state() == "FULL_SPEED" else None
            if steady_since is not None and time.time() - steady_since >= 5.0:
                return
            time.sleep(0.2)
        self.fail("the cell did not settle at full speed within 120 s (it is %s)" % watch.last_state())

    def test_browser_suite_then_a_killed_hmi_changes_nothing(self):
        url = rospy.get_param("~url")
        out_dir = rospy.get_param("~out_dir")
        watch = Watch()
        deadline = time.time() + 120
        password = None
        while time.time() < deadline and password is None:
            try:
                with open(rospy.get_param("~password_file")) as f:
                    password = f.read().split()[1]
                urllib.request.urlopen(url, timeout=2).read()
            except Exception:
                password = None
                time.sleep(0.5)
        self.assertIsNotNone(password, "the HMI did not come up (or made no first supervisor) within 120 s")
        # A finished session with two QA measurements in the database, as the executor records one
        # (minutes of simulated polishing otherwise): the after-process view's zones, comparison,
        # zoom and suggestion are checked on it.
        seed = subprocess.run(["rosrun", "cell_hmi", "hmi_seed_history", rospy.get_param("~database_url"),
                               rospy.get_param("~thresholds_file")], capture_output=True, text=True, timeout=60)
        self.assertEqual(seed.returncode, 0, seed.stdout + seed.stderr)
        history = seed.stdout.split()[-1]
        # The cell's own start-up transients over first.
        self.settle(watch)
        env = dict(os.environ, HMI_SUPERVISOR_PASSWORD=password, HMI_HISTORY_SESSION=history)
        script = rospy.get_param("~script")
        # The browser stands in for the operator's panel, a computer of its own in a real cell:
        # here it shares the cell's 2 cores, so it runs at the lowest priority (Chromium inherits
        # it; the simulator runs at nice 10). The suite waits for the cell to settle again after
        # Chromium's start (and resets it through the HMI if that start stopped it).
        os.makedirs(out_dir, exist_ok=True)
        log_path = os.path.join(out_dir, "hmi_browser.log")
        with open(log_path, "w") as log:
            proc = subprocess.Popen(["nice", "-n", "19", "node", script, url, out_dir], env=env, cwd=os.path.dirname(script),
                                    stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
            try:
                rc = proc.wait(timeout=480)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)  # node and its Chromium
                proc.wait()
                rc = "killed after 480 s"
        with open(log_path) as log:
            lines = log.read().splitlines()
        sys.stdout.write("\n".join(lines) + "\n")
        self.assertEqual(rc, 0, "the browser suite failed (exit %s); the last lines of %s:\n" % (rc, log_path) + "\n".join(lines[-25:]))

        # kill -9 of the HMI.
        pids = hmi_pids()
        self.assertTrue(pids, "the HMI process is running")
        time.sleep(3.0)
        t_kill = time.time()
        for p in pids:
            os.kill(p, signal.SIGKILL)
        time.sleep(3.0)
        t_end = time.time()
        self.assertFalse(hmi_pids(), "the HMI is gone")
        before, after = watch.between(t_kill - 3.0, t_kill), watch.between(t_kill, t_end)
        speed_before = sum(1 for w in before if w[0] == "speed")
        speed_after = sum(1 for w in after if w[0] == "speed")
        print("speed commands in the 3 s before the kill: %d, after: %d" % (speed_before, speed_after))
        self.assertGreater(speed_before, 100)
        self.assertGreaterEqual(speed_after, 0.8 * speed_before, "the safety manager's commands go on")
        states_before = {w[1] for w in before if w[0] == "safety"}
        states_after = {w[1] for w in after if w[0] == "safety"}
        robot_before = {w[1:] for w in before if w[0] == "robot"}
        robot_after = {w[1:] for w in after if w[0] == "robot"}
        print("safety states before: %s, after: %s; robot before: %s, after: %s" %
              (sorted(states_before), sorted(states_after), sorted(robot_before), sorted(robot_after)))
        self.assertTrue(states_after, "the safety state keeps coming")
        self.assertTrue(states_after <= states_before, "no new safety state after the kill")
        self.assertTrue(robot_after and robot_after <= robot_before, "the robot's state, link and motors as before")
        self.assertTrue(all(r[1] for r in robot_after), "the robot's safety link stays up")

        # The session's report, printed to PDF by headless Chromium (hmi_report), from the database.
        html, pdf = os.path.join(out_dir, "report.html"), os.path.join(out_dir, "report.pdf")
        r = subprocess.run(["nice", "-n", "19", "rosrun", "cell_hmi", "hmi_report", "--thresholds", rospy.get_param("~thresholds_file"),
                            rospy.get_param("~database_url"), history, html, pdf],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(pdf, "rb") as f:
            self.assertEqual(f.read(4), b"%PDF")
        with open(html) as f:
            text = f.read()
        self.assertIn("qa_initial", text)
        self.assertIn("Verdict per zone (the zones&#39; own targets): <b>warn</b>", text)
        print("report: %s (%d bytes), %s" % (pdf, os.path.getsize(pdf), html))


if __name__ == "__main__":
    rospy.init_node("test_hmi_browser")
    rostest.rosrun("cell_description", "hmi_browser", HmiBrowser, sys.argv)
