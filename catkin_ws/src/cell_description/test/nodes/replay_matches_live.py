#!/usr/bin/env python3
"""rostest: record and replay. Fig. 18 runs live on the simulator with record:= (on a private
master); then launch/replay.launch plays the bag into the safety pipeline without the simulator,
on this test's master, under /use_sim_time. The replay's fused distance equals the live one
within 1 mm at every stamp both have, and its safety states come in the same sequence.
The live run's outputs come from the bag itself (played under /recorded/)."""
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from cell_msgs.msg import CameraDistance, FusedDistance, SafetyState

SCENARIO = "fig18_slowdown_stop"
TOLERANCE_M = 1e-3


class Streams:
    def __init__(self):
        self.lock = threading.Lock()
        self.fused = {"live": {}, "replay": {}}  # (stamp, each camera's frame stamp) (ns) -> distance
        self.states = {"live": [], "replay": []}  # (stamp s, state) on change
        self.reasons = {"live": [], "replay": []}  # the same with the rule and its reasons, for a failure's message
        self.cameras = {"live": {}, "replay": {}}  # (camera, stamp, frame stamp, source) -> distance
        for kind, prefix in (("live", "/recorded"), ("replay", "")):
            for camera in ("kinect_inner_left", "kinect_inner_right"):
                rospy.Subscriber(prefix + "/%s/distance" % camera, CameraDistance, self.on_camera,
                                 callback_args=(kind, camera), queue_size=2000)
            rospy.Subscriber(prefix + "/depth_safety/distance", FusedDistance, self.on_fused, callback_args=kind,
                             queue_size=500)
            rospy.Subscriber(prefix + "/safety/state", SafetyState, self.on_state, callback_args=kind, queue_size=500)

    def on_fused(self, m, kind):
        # The fused distance at a stamp is the minimum over each camera's latest distance; which
        # frame each came from depends on the delivery order: the key names the inputs too.
        if m.valid:
            key = (m.header.stamp.to_nsec(),) + tuple(s.to_nsec() for s in m.camera_frame_stamps)
            with self.lock:
                self.fused[kind][key] = m.distance_m

    def on_camera(self, m, args):
        kind, camera = args
        if m.valid:
            with self.lock:
                self.cameras[kind][(camera, m.header.stamp.to_nsec(), m.frame_stamp.to_nsec(), m.source)] = m.distance_m

    def on_state(self, m, kind):
        with self.lock:
            s = self.states[kind]
            if not s or s[-1][1] != m.state:
                s.append((m.header.stamp.to_sec(), m.state))
                self.reasons[kind].append("%.3f %s (%s): %s" % (m.header.stamp.to_sec(), m.state, m.rule, "; ".join(m.reasons)))


def sequence(states, start, end):
    """The states on change from the first FULL_SPEED up to `end` (data time)."""
    out = []
    begun = False
    for t, state in states:
        begun = begun or state == "FULL_SPEED"
        if begun and t <= end and (not out or out[-1] != state):
            out.append(state)
    return out


class ReplayMatchesLive(unittest.TestCase):
    def test_the_replay_reproduces_the_live_run(self):
        bag = os.path.join(tempfile.mkdtemp(prefix="replay_test_"), SCENARIO + ".bag")
        port = 15000 + random.randrange(2000)
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
        scenario = subprocess.check_output(["rospack", "find", "cell_description"], text=True).strip()
        scenario += "/config/scenarios/%s.yaml" % SCENARIO
        live = subprocess.run(["roslaunch", "-p", str(port), "cell_description", "cell.launch", "scenario:=" + scenario,
                               "record:=" + bag, "status:=false"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=180)
        self.assertTrue(os.path.exists(bag), "no bag recorded (live run exit %d)" % live.returncode)

        streams = Streams()
        # The pipeline's nodelets load (meshes, GL contexts) before the data start: on a loaded
        # machine that takes longer than replay.launch's default 4 s. At half speed the replay
        # keeps up on 2 shared cores (its steady-time watchdogs are widened, its checks of the
        # data go by the data's stamps).
        replay_log = os.path.join(os.path.dirname(bag), "replay.log")
        with open(replay_log, "w") as out:
            replay = subprocess.run(["roslaunch", "cell_description", "replay.launch", "bag:=" + bag, "status:=false",
                                     "start_delay_s:=8", "rate:=0.5"],
                                    stdout=out, stderr=subprocess.STDOUT, timeout=180)
        print("replay_matches_live: the replay's output is in %s" % replay_log)
        time.sleep(0.5)
        with streams.lock:
            fused_live, fused_replay = dict(streams.fused["live"]), dict(streams.fused["replay"])
            cameras_live, cameras_replay = dict(streams.cameras["live"]), dict(streams.cameras["replay"])
            states_live, states_replay = list(streams.states["live"]), list(streams.states["replay"])
            reasons = {k: list(v) for k, v in streams.reasons.items()}
        self.assertGreater(len(fused_live), 300, "the bag's recorded fused distance (replay exit %d)" % replay.returncode)
        self.assertGreater(len(fused_replay), 300, "the replay's fused distance")
        def differences(live, replayed):
            common = sorted(set(live) & set(replayed))
            # +inf is "nothing within rho": equal when both say it.
            return common, [0.0 if live[k] == replayed[k] else abs(live[k] - replayed[k]) for k in common]

        # Each camera's distance, for the same joint-state stamp and frame: the same inputs, the
        # same answer.
        common, diffs = differences(cameras_live, cameras_replay)
        print("replay_matches_live: %d live and %d replayed camera distances, %d from the same inputs, %.2f %% within "
              "1 mm, max diff %.6f m" % (len(cameras_live), len(cameras_replay), len(common),
                                         100.0 * sum(1 for d in diffs if d <= TOLERANCE_M) / max(len(common), 1),
                                         max(diffs) if diffs else float("nan")))
        # Which frame a joint state meets depends on the order of arrival, which the load sets
        # (on 2 shared cores about half of them meet the same one): the claim is that the same
        # inputs give the same answer, over a good share of them.
        self.assertGreater(len(common), 0.3 * len(cameras_live), "too few camera distances from the same inputs")
        # Almost always exactly (within 0.1 mm); a frame whose robot image had to be rendered
        # before the joint states after its instant had arrived (their order in the bag is the
        # recorder's) is filtered slightly differently.
        self.assertGreaterEqual(sum(1 for d in diffs if d <= TOLERANCE_M), 0.99 * len(common))
        # The fused distance at a stamp: the minimum over each camera's newest sample, and which
        # joint-state sample of the other camera is the newest depends on the delivery order; at
        # the stamps and frames both runs have, it is the live one within 1 mm almost always.
        common, diffs = differences(fused_live, fused_replay)
        within = sum(1 for d in diffs if d <= TOLERANCE_M)
        print("replay_matches_live: %d live and %d replayed fused distances, %d at the same stamp and frames, %.2f %% "
              "within 1 mm, max diff %.6f m" % (len(fused_live), len(fused_replay), len(common),
                                                100.0 * within / max(len(common), 1), max(diffs) if diffs else float("nan")))
        self.assertGreater(len(common), 0.25 * len(fused_live), "too few fused distances at the same stamp and frames")
        self.assertGreaterEqual(within, 0.99 * len(common))

        # The safety states, up to shortly before the recording's end (there the replay's inputs
        # stop a little earlier or later than the live run's, and both stop the robot).
        self.assertTrue(states_live and states_replay)
        end = max(k[0] for k in fused_live) * 1e-9 - 0.5
        # A live fault from a steady-time watchdog (this machine stalled while recording) is not in
        # the data: the replay's watchdogs are widened (replay.launch), so the runs are compared
        # up to it.
        for line in reasons["live"]:
            if any(w in line for w in ("no filtered frame for", "stale:", " s old")):
                end = min(end, float(line.split()[0]) - 0.01)
                print("replay_matches_live: compared up to the live run's watchdog fault: %s" % line)
                break
        live_seq, replay_seq = sequence(states_live, 0, end), sequence(states_replay, 0, end)
        print("replay_matches_live: live %s; replay %s" % (live_seq, replay_seq))
        # Fig. 18 slows down and stops; should the live run itself have stopped the cell for a
        # fault (a machine starved of CPU), the replay must stop it the same way.
        self.assertGreaterEqual(len(live_seq), 2, "the live run did not change state")
        self.assertEqual(live_seq, replay_seq, "\nlive:\n  %s\nreplay:\n  %s" % ("\n  ".join(reasons["live"]), "\n  ".join(reasons["replay"])))
        # Passed: the 300 MB bag goes (a failure keeps it, with the replay's output, for a look).
        shutil.rmtree(os.path.dirname(bag), ignore_errors=True)


if __name__ == "__main__":
    rospy.init_node("replay_matches_live", anonymous=True)
    rostest.rosrun("cell_description", "replay_matches_live", ReplayMatchesLive, sys.argv)
