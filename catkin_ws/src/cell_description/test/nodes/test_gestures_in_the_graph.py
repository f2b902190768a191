#!/usr/bin/env python3
"""rostest: gestures in the graph. The GestureTracker nodelets and the GestureCommander run in
the cell's manager on config/scenarios/gestures.yaml; every command the operator shows arrives
on safety/command in order, from the left camera's engaged person, stamped by its frame within
half a second of the end of its hold, and the safety manager logs it as taken (not refused); the
passer-by commands nothing; the tracked operator's head, shoulders and raised hands are within
10 cm of the ground truth."""
import sys
import threading
import time
import unittest

import rospy
import rostest
from cell_msgs.msg import PersonArray, SafetyCommand, SafetyEvent, SimStatus

C = SafetyCommand
# (command, the end of its hold in the scenario: pose start + hold_s of config/gesture_tracking.yaml)
EXPECTED = [(C.ACTIVATE_COMMUNICATION, 1.0 + 1.5), (C.STOP_MOTION, 4.3 + 0.5), (C.START_MOTION, 6.6 + 1.0),
            (C.SPEED_LIMIT_ON, 9.4 + 5.0), (C.SPEED_LIMIT_OFF, 16.2 + 5.0), (C.REQUEST_ENTER, 23.0 + 1.5),
            (C.STOP_MOTION, 27.5 + 0.5), (C.DEACTIVATE_COMMUNICATION, 29.8 + 1.5)]
NAMES = {C.ACTIVATE_COMMUNICATION: "activate communication", C.DEACTIVATE_COMMUNICATION: "deactivate communication",
         C.START_MOTION: "start motion", C.STOP_MOTION: "stop motion", C.SPEED_LIMIT_ON: "speed limitation on",
         C.SPEED_LIMIT_OFF: "speed limitation off", C.REQUEST_ENTER: "request to enter"}
JOINTS = ("head", "shoulder_left", "shoulder_right", "hand_left", "hand_right")


class GesturesInTheGraph(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.commands, self.events, self.tracked, self.truth = [], [], {}, {}
        self.finished = False
        self.start = None
        rospy.Subscriber("/safety/command", SafetyCommand, self.on_command, queue_size=50)
        rospy.Subscriber("/safety/events", SafetyEvent, self.on_event, queue_size=200)
        rospy.Subscriber("/gestures/kinect_outer_left/people", PersonArray, self.on_people, callback_args=self.tracked,
                         queue_size=100)
        rospy.Subscriber("/ground_truth/people", PersonArray, self.on_people, callback_args=self.truth, queue_size=100)
        rospy.Subscriber("/sim/status", SimStatus, self.on_status, queue_size=10)

    def on_command(self, m):
        with self.lock:
            self.commands.append((m.command, m.header.stamp.to_sec(), m.source))

    def on_event(self, m):
        with self.lock:
            self.events.append(m.cause)

    def on_people(self, m, store):
        with self.lock:
            store[round(m.header.stamp.to_sec(), 3)] = m

    def on_status(self, m):
        self.finished = self.finished or m.finished
        self.start = m.header.stamp.to_sec() - m.sim_time_s  # the scenario's t = 0 on /clock

    def test_the_operators_commands_reach_the_safety_manager(self):
        deadline = time.time() + 200.0
        while not rospy.is_shutdown() and time.time() < deadline and not self.finished:
            time.sleep(0.2)
        time.sleep(1.0)
        with self.lock:
            commands, events = list(self.commands), list(self.events)
            tracked, truth = dict(self.tracked), dict(self.truth)
        self.assertTrue(self.finished, "the scenario did not finish")
        print("gestures_in_the_graph: commands %s" % [(c, round(t, 2), s) for c, t, s in commands])
        self.assertEqual([c for c, _, _ in commands], [c for c, _ in EXPECTED])
        for (command, stamp, source), (_, hold_end) in zip(commands, EXPECTED):
            stamp -= self.start
            self.assertTrue(source.startswith("kinect_outer_left/"), source)
            self.assertGreaterEqual(stamp, hold_end - 0.05, "%s too early" % NAMES[command])
            self.assertLessEqual(stamp, hold_end + 0.5, "%s late" % NAMES[command])
        # One engaged person gave them all.
        self.assertEqual(len(set(s.split(":")[0] for _, _, s in commands)), 1)
        # Taken by the safety manager, none refused.
        taken = [e for e in events if e.startswith("command '")]
        print("gestures_in_the_graph: safety events %s" % taken)
        self.assertFalse([e for e in events if "refused" in e or "rejected" in e])
        for command, _ in EXPECTED:
            self.assertTrue(any(e == "command '%s'" % NAMES[command] for e in taken), NAMES[command])

        # The operator's skeleton against the truth at the same stamps (the truth comes at 30 Hz
        # like the frames, at its own phase: the nearest within 20 ms while the pose holds).
        errors = {j: [] for j in JOINTS}
        truth_stamps = sorted(truth)
        for stamp, m in tracked.items():
            near = min(truth_stamps, key=lambda s: abs(s - stamp)) if truth_stamps else None
            if near is None or abs(near - stamp) > 0.02:
                continue
            operator = [p for p in truth[near].people if p.name == "operator"]
            if not operator or not m.people:
                continue
            o = operator[0]
            t = dict(zip(o.joint_names, o.joints))
            best = min(m.people, key=lambda p: (p.position.x - o.position.x) ** 2 + (p.position.y - o.position.y) ** 2)
            e = dict(zip(best.joint_names, best.joints))
            for j in JOINTS:
                if j.startswith("hand") and not (o.left_hand_raised if j.endswith("left") else o.right_hand_raised):
                    continue
                if j in e and j in t:
                    errors[j].append(((e[j].x - t[j].x) ** 2 + (e[j].y - t[j].y) ** 2 + (e[j].z - t[j].z) ** 2) ** 0.5)
        for j in JOINTS:
            within = sum(1 for x in errors[j] if x <= 0.1) / max(1, len(errors[j]))
            print("gestures_in_the_graph: %s: %d frames, %.3f within 10 cm" % (j, len(errors[j]), within))
            self.assertGreater(len(errors[j]), 30, j)
            # The truth is up to 20 ms off the frame: a raised hand moves into place within a frame.
            self.assertGreaterEqual(within, 0.85, j)


if __name__ == "__main__":
    rospy.init_node("test_gestures_in_the_graph")
    rostest.rosrun("cell_description", "gestures_in_the_graph", GesturesInTheGraph, sys.argv)
