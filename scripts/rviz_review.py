#!/usr/bin/env python3
"""Headless review of rviz configs: for each config, every enabled display's topic must be
published (a message must arrive) and every frame it names must exist in TF; then rviz opens the
config under Xvfb and a screenshot is saved. Fails (exit 1) naming each display that is not.

  ./cell review [--scenario FILE | --bag BAG] [--out DIR] [--settle S] [CONFIG ...]

Default: every config in rviz/, against the default scenario, screenshots in docs/images/
(rviz_<config>.png). The cell (or the replay of the bag) runs on a private master, so that a cell
already running on this machine is not disturbed. `--check-only` skips the screenshots. Must run
inside the ROS environment (./cell review does that)."""
import argparse
import glob
import os
import random
import subprocess
import sys
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
TOPIC_KEYS = ("Topic", "Marker Topic", "Image Topic")
FRAME_KEYS = ("Reference Frame", "Fixed Frame", "Target Frame")
NOT_A_FRAME = ("<Fixed Frame>", "")


def load_config(path):
    with open(path) as f:
        return yaml.safe_load(f)


def displays(config):
    """(name, class, topics, frames) of every enabled display, groups included, and the fixed frame."""
    manager = config.get("Visualization Manager", {})
    fixed = manager.get("Global Options", {}).get("Fixed Frame", "")
    found = []

    def walk(items, prefix):
        for d in items or []:
            if not d.get("Enabled", True):
                continue
            name = prefix + d.get("Name", d.get("Class", "?"))
            if "Displays" in d:  # a group
                walk(d["Displays"], name + "/")
                continue
            topics = [d[k] for k in TOPIC_KEYS if isinstance(d.get(k), str) and d[k]]
            frames = [d[k] for k in FRAME_KEYS if isinstance(d.get(k), str) and d[k] not in NOT_A_FRAME]
            if d.get("Class") == "rviz/TF":  # the frames it is told to show
                frames += [f for f, v in (d.get("Frames") or {}).items()
                           if isinstance(v, dict) and v.get("Value") and f != "All Enabled"]
            found.append((name, d.get("Class", "?"), topics, frames))

    walk(manager.get("Displays"), "")
    return fixed, found


def problems(fixed, found, topic_has_data, frame_exists):
    """Every display that names a topic without data or a frame that does not exist (pure: the
    checks are passed in, so that the rules are tested without a cell)."""
    out = []
    if not fixed or not frame_exists(fixed):
        out.append("Global Options: fixed frame '%s' does not exist" % fixed)
    for name, kind, topics, frames in found:
        for t in topics:
            if not topic_has_data(t):
                out.append("display '%s' (%s): topic %s is not published" % (name, kind, t))
        for f in frames:
            if not frame_exists(f):
                out.append("display '%s' (%s): frame '%s' does not exist" % (name, kind, f))
    return out


class Live:
    """Checks against the running graph (rospy, tf2)."""

    def __init__(self, wait_s):
        import rospy
        import tf2_ros
        self.rospy = rospy
        rospy.init_node("rviz_review", anonymous=True, disable_signals=True)
        self.wait_s = wait_s
        self.tf = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.tf)
        self.seen = {}

    def topic_has_data(self, topic):
        if topic not in self.seen:
            from rospy.msg import AnyMsg
            got = []
            sub = self.rospy.Subscriber(topic, AnyMsg, lambda m: got.append(1), queue_size=1)
            end = time.monotonic() + self.wait_s
            while not got and time.monotonic() < end:
                time.sleep(0.05)
            sub.unregister()
            self.seen[topic] = bool(got)
        return self.seen[topic]

    def frame_exists(self, frame):
        end = time.monotonic() + self.wait_s
        while time.monotonic() < end:
            if self.tf._frameExists(frame):  # noqa: SLF001 (tf2's own check)
                return True
            time.sleep(0.05)
        return False


def screenshot(config, out_png, settle_s):
    display = ":%d" % (90 + random.randrange(60))
    env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
    xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rviz = None
    try:
        for _ in range(50):
            if subprocess.run(["xdpyinfo"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0:
                break
            time.sleep(0.1)
        rviz = subprocess.Popen(["rosrun", "rviz", "rviz", "-d", config, "__name:=rviz_review_%d" % os.getpid()],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(120):
            tree = subprocess.run(["xwininfo", "-root", "-tree"], env=env, capture_output=True, text=True).stdout
            if "rviz" in tree.lower():
                break
            time.sleep(0.5)
        else:
            return "no rviz window within 60 s"
        time.sleep(settle_s)
        subprocess.run(["import", "-window", "root", out_png], env=env, check=True)
        return None
    finally:
        if rviz:
            rviz.terminate()
            rviz.wait()
        xvfb.terminate()
        xvfb.wait()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("configs", nargs="*", help="rviz configs (default: every rviz/*.rviz)")
    parser.add_argument("--scenario", default=os.path.join(ROOT, "config/scenarios/default.yaml"))
    parser.add_argument("--bag", help="replay this bag (cell.launch record:=) instead of running a scenario")
    parser.add_argument("--out", default=os.path.join(ROOT, "docs/images"), help="where the screenshots go")
    parser.add_argument("--settle", type=float, default=10.0, help="seconds between the rviz window and the screenshot")
    parser.add_argument("--wait", type=float, default=5.0, help="seconds a topic or frame may take to appear")
    parser.add_argument("--check-only", action="store_true", help="no screenshots")
    args = parser.parse_args()
    configs = [os.path.realpath(c) for c in args.configs] or sorted(glob.glob(os.path.join(ROOT, "rviz", "*.rviz")))
    if not configs:
        sys.exit("rviz_review: no rviz config")

    port = 13000 + random.randrange(2000)
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    log = open("/tmp/rviz_review_%d.log" % port, "w")
    if args.bag:
        launch = ["roslaunch", "-p", str(port), "cell_description", "replay.launch", "bag:=" + os.path.realpath(args.bag),
                  "start_delay_s:=2"]
    else:
        # exit_at_end false: the last state stays up while the configs are reviewed; clouds for
        # the configs' point cloud displays.
        launch = ["roslaunch", "-p", str(port), "cell_description", "cell.launch", "scenario:=" + os.path.realpath(args.scenario),
                  "clouds:=true", "exit_at_end:=false", "status:=false"]
    cell = subprocess.Popen(launch, stdout=log, stderr=subprocess.STDOUT)
    failures = []
    try:
        time.sleep(8.0)  # the cell's start (the nodelets load, the first frames come)
        live = Live(args.wait)
        os.makedirs(args.out, exist_ok=True)
        for config in configs:
            name = os.path.splitext(os.path.basename(config))[0]
            fixed, found = displays(load_config(config))
            bad = problems(fixed, found, live.topic_has_data, live.frame_exists)
            for b in bad:
                failures.append("%s: %s" % (name, b))
            print("rviz_review: %s: %d displays, %s" % (name, len(found), "ok" if not bad else "%d problems" % len(bad)))
            if not args.check_only:
                png = os.path.join(args.out, "rviz_%s.png" % name)
                error = screenshot(config, png, args.settle)
                if error:
                    failures.append("%s: screenshot: %s" % (name, error))
                else:
                    print("rviz_review: %s -> %s" % (name, png))
    finally:
        cell.terminate()
        cell.wait()
        log.close()
    for f in failures:
        print("rviz_review: FAIL " + f, file=sys.stderr)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
