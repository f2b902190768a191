#!/usr/bin/env python3
"""./cell calibrate-check [bag:=FILE] [checks:=N] [timeout_s:=S]

Prints each inner camera's calibration check (README "Calibration check"): its live depth
against the static cell rendered from its calibrated pose, as the RobotFilter nodelets publish it
on <camera>/calibration. On a running cell it listens to that cell. With bag:=FILE it replays a
bag recorded with `./cell run record:=FILE` through the depth pipeline (replay.launch, on a
master of its own, so a running cell is not disturbed) and reports the checks of the recording.

Per camera: the checks seen, the verdict, and from the newest check the static-scene residual at the calibrated pose and
after alignment (mm), the pose error (mm, degrees), the correction (true pose = calibrated pose *
correction, in the optical frame) and the check's time. It stops after `checks` checks per
camera, at `timeout_s`, at the end of the bag, or when the simulated cell's scenario is over
(/sim/finished). Exit status: 0 every camera passes, 1 a camera is faulted or failed a check, 2 a
camera gave no decided check.
"""
import math
import os
import socket
import subprocess
import sys
import time

DEFAULT_CAMERAS = ["kinect_inner_left", "kinect_inner_right"]


def parse(argv):
    opts = {"bag": "", "checks": "4", "timeout_s": "60"}
    for a in argv:
        if ":=" not in a:
            sys.exit("calibrate-check: arguments are key:=value (bag, checks, timeout_s), not %r" % a)
        k, v = a.split(":=", 1)
        if k not in opts:
            sys.exit("calibrate-check: unknown argument %r (known: %s)" % (k, ", ".join(sorted(opts))))
        opts[k] = v
    try:
        opts["checks"] = int(opts["checks"])
        opts["timeout_s"] = float(opts["timeout_s"])
    except ValueError as e:
        sys.exit("calibrate-check: %s" % e)
    if opts["checks"] < 1 or opts["timeout_s"] <= 0:
        sys.exit("calibrate-check: checks must be >= 1 and timeout_s > 0")
    if opts["bag"] and not os.path.isfile(opts["bag"]):
        sys.exit("calibrate-check: no such bag: %s" % opts["bag"])
    return opts


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def rpy(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return [math.degrees(a) for a in (roll, pitch, yaw)]


def main():
    opts = parse(sys.argv[1:])
    replay = None
    if opts["bag"]:
        port = free_port()
        os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
        bag = os.path.abspath(opts["bag"])
        print("[calibrate-check] replaying %s through the depth pipeline (master on port %d)" % (bag, port), flush=True)
        replay = subprocess.Popen(
            ["roslaunch", "-p", str(port), "cell_description", "replay.launch", "bag:=" + bag, "scanners:=false",
             "safety:=false", "status:=false"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    import rospy
    from cell_msgs.msg import CalibrationCheck
    from std_msgs.msg import Bool

    deadline = time.monotonic() + opts["timeout_s"]
    while True:
        try:
            rospy.init_node("calibrate_check", anonymous=True, disable_signals=True)
            break
        except Exception:
            if time.monotonic() > deadline:
                sys.exit("calibrate-check: no ROS master (start the cell with ./cell run, or give bag:=FILE)")
            time.sleep(0.5)
    cameras = DEFAULT_CAMERAS
    try:
        sensors = rospy.get_param("/cell_sensors/cameras")
        inner = sorted(n for n, c in sensors.items() if c.get("role") == "inner")
        cameras = inner or cameras
    except Exception:
        pass
    results = {c: [] for c in cameras}

    def on_check(msg):
        if msg.camera in results:
            results[msg.camera].append(msg)

    subs = [rospy.Subscriber(c + "/calibration", CalibrationCheck, on_check, queue_size=100) for c in cameras]
    finished = []  # the simulator's scenario is over: no more checks will come

    def on_finished(msg):
        if msg.data and not finished:
            finished.append(time.monotonic())

    subs.append(rospy.Subscriber("/sim/finished", Bool, on_finished, queue_size=1))
    print("[calibrate-check] waiting for %d checks of %s (timeout %.0f s)" % (opts["checks"], ", ".join(cameras),
                                                                              opts["timeout_s"]), flush=True)
    last_report = 0
    try:
        while time.monotonic() < deadline:
            counts = [len(results[c]) for c in cameras]
            if min(counts) >= opts["checks"]:
                break
            if replay is not None and replay.poll() is not None and time.monotonic() > last_report + 1:
                break  # the bag is over
            if finished and time.monotonic() > finished[0] + 1.0:
                print("[calibrate-check] the scenario is over", flush=True)
                break
            if time.monotonic() > last_report + 2:
                print("[calibrate-check] " + ", ".join("%s %d/%d" % (c, n, opts["checks"]) for c, n in zip(cameras, counts)),
                      flush=True)
                last_report = time.monotonic()
            time.sleep(0.1)
    finally:
        for s in subs:
            s.unregister()
        rospy.signal_shutdown("done")
        if replay is not None and replay.poll() is None:
            replay.terminate()
            try:
                replay.wait(10)
            except subprocess.TimeoutExpired:
                replay.kill()

    status = 0
    print()
    print("%-20s %6s %8s %10s %10s %10s %9s %-28s %8s" % ("camera", "checks", "verdict", "resid mm", "aligned mm",
                                                            "moved mm", "turned", "correction xyz mm / rpy deg", "check ms"))
    for c in cameras:
        checks = [m for m in results[c] if m.decided]
        if not checks:
            print("%-20s %6d %8s  %s" % (c, len(results[c]), "NONE", results[c][-1].reason if results[c] else "no check seen"))
            status = max(status, 2)
            continue
        last = checks[-1]
        faulted = any(m.faulted for m in checks)
        failed = sum(1 for m in checks if not m.ok)
        verdict = "FAULT" if faulted else ("FAILED" if failed else "ok")
        if verdict != "ok":
            status = max(status, 1)
        t = last.correction.translation
        r = rpy(last.correction.rotation)
        print("%-20s %6d %8s %10.1f %10.1f %10.1f %8.2f° [%5.1f %5.1f %5.1f] [%5.2f %5.2f %5.2f] %8.1f" % (
            c, len(checks), verdict, last.residual_mm, last.aligned_residual_mm, last.translation_mm, last.rotation_deg, 1000 * t.x, 1000 * t.y, 1000 * t.z, r[0], r[1], r[2],
            max(m.duration_ms for m in checks)))
        first = checks[0].header.stamp.to_sec()
        failing = [m for m in checks if not m.ok]
        print("    %d passed, %d failed%s; over %.1f s of data" % (
            len(checks) - len(failing), len(failing),
            ", the first failing %.2f s after the first check" % (failing[0].header.stamp.to_sec() - first) if failing else "",
            checks[-1].header.stamp.to_sec() - first))
        if verdict != "ok":
            print("    %s" % failing[-1].reason if failing else last.reason)
    print()
    print("[calibrate-check] %s" % {0: "every camera passes", 1: "a camera is off its calibration",
                                     2: "a camera gave no decided check"}[status])
    return status


if __name__ == "__main__":
    sys.exit(main())
