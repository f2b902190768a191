#!/usr/bin/env python3
"""rostest: a polishing session end to end (config/scenarios/process_session.yaml, the shipped
strategy cell_process/strategies/mould_insert_A.yaml). This node is the operator: it intervenes
during the second QA step, confirms once the session accepts it (the scanners see the cell
empty), and then checks what the session did:
- the steps in the strategy's order, the intervention's MF step before the interrupted QA;
- every tool change (the right tool on the flange while each step executes);
- doors closed and no person inside while AF and FP ran, phases as the safety table says;
- the QA mean Sa falling towards the target (each QA after a finishing step lower);
- the session closed in the database with every step run, its parameters and every QA patch."""
import sqlite3
import sys
import threading
import time
import unittest

import rospy
import rostest
from cell_msgs.msg import CellIO, PersonArray, ProcessMessage, RobotStatus, SafetyState, SensorHealth, SessionState
from cell_msgs.srv import SessionCommand
from std_msgs.msg import String

COLLABORATIVE_CAP_MM_S = 250.0  # ISO 10218-1 (config/safety_manager.yaml collaborative_cap_mm_s)


class Cell:
    def __init__(self):
        self.lock = threading.Lock()
        self.session = None
        self.io = None
        self.phase = ""
        self.safety = None
        self.people_inside = 0
        self.inside_since = None
        self.max_speed_inside = 0.0
        self.speed_samples_inside = 0
        self.executing = []  # (step id, phase, tool on the flange, doors closed, persons inside, safety phase)
        self.messages = []
        self.max_invalid = {}  # camera -> the highest invalid-pixel fraction with a person inside
        self.emergency_stops = 0
        self.emergency_reasons = []
        rospy.Subscriber("/process/session", SessionState, self.on_session, queue_size=50)
        rospy.Subscriber("/cell/io", CellIO, self.on_io, queue_size=10)
        rospy.Subscriber("/safety/phase", String, self.on_phase, queue_size=10)
        rospy.Subscriber("/safety/state", SafetyState, self.on_safety, queue_size=10)
        rospy.Subscriber("/ground_truth/people", PersonArray, self.on_people, queue_size=10)
        rospy.Subscriber("/robot/status", RobotStatus, self.on_robot, queue_size=500)
        rospy.Subscriber("/process/messages", ProcessMessage, self.on_message, queue_size=200)
        for camera in ("kinect_inner_left", "kinect_inner_right"):
            rospy.Subscriber("/%s/health" % camera, SensorHealth, self.on_health, queue_size=10)

    def on_session(self, m):
        with self.lock:
            self.session = m
            if 0 <= m.current < len(m.steps):
                s = m.steps[m.current]
                if s.state == "running" and s.stage == "executing" and self.io is not None:
                    self.executing.append((s.id, s.phase, self.io.mounted_tool, all(self.io.door_closed),
                                           self.people_inside, self.phase))

    def on_io(self, m):
        with self.lock:
            self.io = m

    def on_phase(self, m):
        with self.lock:
            self.phase = m.data

    def on_safety(self, m):
        with self.lock:
            if m.state == "EMERGENCY_STOP" and (self.safety is None or self.safety.state != "EMERGENCY_STOP"):
                self.emergency_stops += 1
                self.emergency_reasons.append(list(m.reasons))
            self.safety = m

    def on_people(self, m):
        with self.lock:
            self.people_inside = sum(1 for p in m.people if p.inside_cabin)
            if self.people_inside > 0 and self.inside_since is None:
                self.inside_since = time.time()

    def on_robot(self, m):
        with self.lock:
            if self.people_inside > 0:
                self.speed_samples_inside += 1
                self.max_speed_inside = max(self.max_speed_inside, m.tcp_speed_mm_s)

    def on_health(self, m):
        with self.lock:
            if self.people_inside > 0:
                self.max_invalid[m.sensor] = max(self.max_invalid.get(m.sensor, 0.0), m.invalid_fraction)

    def on_message(self, m):
        with self.lock:
            self.messages.append(m.text)

    def wait(self, predicate, timeout_s, what):
        deadline = time.time() + timeout_s
        while time.time() < deadline and not rospy.is_shutdown():
            with self.lock:
                if self.session is not None and predicate(self):
                    return
            time.sleep(0.1)
        with self.lock:
            s = self.session
            state = "no session state" if s is None else "%s, step %d: %s" % (
                s.state, s.current, [(x.id, x.state, x.stage, x.reason) for x in s.steps])
        raise AssertionError("timed out waiting for %s (%s)" % (what, state))


def current(cell):
    s = cell.session
    return s.steps[s.current] if 0 <= s.current < len(s.steps) else None


class ProcessSession(unittest.TestCase):
    def test_a_whole_session_with_an_intervention(self):
        cell = Cell()
        rospy.wait_for_service("/process/command", timeout=120)
        command = rospy.ServiceProxy("/process/command", SessionCommand)
        # The session starts by itself (strategy:= loads it, autostart).
        cell.wait(lambda c: c.session.state == "running", 240, "the session to start")
        # The second QA (after AF) executing: the operator intervenes.
        cell.wait(lambda c: current(c) is not None and current(c).id == "qa_after_af" and current(c).stage == "executing",
                  900, "the second QA to execute")
        answer = command(command="intervene", user="test operator")
        self.assertTrue(answer.ok, answer.message)
        cell.wait(lambda c: c.session.state == "awaiting_confirm", 120, "the intervention's MF step")
        with cell.lock:
            self.assertEqual(cell.phase, "MF")
            self.assertFalse(all(cell.io.door_closed), "the entry doors are open for the operator")
        # The operator walks in (the simulated person waits for the door), works and leaves. The
        # scanners (not the ground truth) decide: a confirm while they are inside is refused, one
        # once the session sees the cabin empty is accepted.
        cell.wait(lambda c: c.inside_since is not None and time.time() - c.inside_since > 1.5, 180,
                  "the operator to be inside for 1.5 s")
        answer = command(command="confirm", user="test operator")
        self.assertFalse(answer.ok, "confirm accepted with the operator inside")
        print("process_session: confirm with the operator inside: %s" % answer.message)
        cell.wait(lambda c: c.people_inside == 0, 180, "the operator to leave")
        deadline = time.time() + 60
        while True:
            answer = command(command="confirm", user="test operator")
            if answer.ok or time.time() > deadline:
                break
            time.sleep(0.5)
        self.assertTrue(answer.ok, answer.message)
        with cell.lock:
            self.assertEqual(cell.people_inside, 0, "confirm accepted with the operator still inside")
            samples_during_mf = cell.speed_samples_inside
        self.assertGreater(samples_during_mf, 0, "the operator was in the cabin during the MF step")
        cell.wait(lambda c: c.session.state == "finished", 1200, "the session to finish")

        with cell.lock:
            s = cell.session
            executing = list(cell.executing)
            messages = list(cell.messages)
            max_inside, samples_inside = cell.max_speed_inside, cell.speed_samples_inside
        print("process_session: steps %s" % [(x.id, x.phase, x.state) for x in s.steps])
        print("process_session: robot at most %.1f mm/s over %d samples with a person inside" % (max_inside, samples_inside))
        with cell.lock:
            print("process_session: invalid pixels at most %s with a person inside" % {k: "%.2f %%" % (100 * v) for k, v in cell.max_invalid.items()})
        # The order: the strategy's, the MF intervention before the QA it interrupted.
        ids = [x.id for x in s.steps]
        self.assertEqual(ids, ["qa_initial", "af_1", "intervention_1", "qa_after_af", "fp_1", "qa_final"])
        self.assertTrue(all(x.state == "done" for x in s.steps), [(x.id, x.state) for x in s.steps])
        self.assertTrue(s.steps[2].intervention and s.steps[2].phase == "MF")
        # Each step executed with its tool on the flange, AF/FP with the doors closed and nobody inside.
        tools = {"QA": "qa_head", "AF": "spindle", "FP": "fluidjet_lance"}
        seen = set()
        for step, phase, tool, closed, inside, safety_phase in executing:
            seen.add(step)
            if phase in tools:
                self.assertEqual(tool, tools[phase], "%s executed with %r on the flange" % (step, tool))
                self.assertEqual(safety_phase, phase, "%s executed in safety phase %r" % (step, safety_phase))
            if phase in ("AF", "FP"):
                self.assertTrue(closed, "%s executed with a door open" % step)
                self.assertEqual(inside, 0, "%s executed with a person inside" % step)
        self.assertTrue({"qa_initial", "af_1", "qa_after_af", "fp_1", "qa_final"} <= seen, seen)
        # Whenever a person was in the cabin, the robot kept to the collaborative limit, and the
        # depth channel watched them without a camera fault (no emergency stop).
        self.assertLessEqual(max_inside, COLLABORATIVE_CAP_MM_S + 1e-6)
        with cell.lock:
            self.assertEqual(cell.emergency_stops, 0, "emergency stops during the session: %s" % cell.emergency_reasons)

        # The database: the session closed, every step run with its parameters, every QA patch.
        db = sqlite3.connect(rospy.get_param("~database"))
        sid = s.session_id
        state, ended = db.execute("SELECT state, ended_s FROM sessions WHERE id = ?", (sid,)).fetchone()
        self.assertEqual(state, "completed")
        self.assertIsNotNone(ended)
        runs = db.execute("SELECT id, step_id, phase, state, intervention FROM step_runs WHERE session_id = ? ORDER BY step_index",
                          (sid,)).fetchall()
        print("process_session: step runs %s" % [(r[1], r[2], r[3]) for r in runs])
        completed = [r[1] for r in runs if r[3] == "completed"]
        self.assertEqual(completed, ["qa_initial", "af_1", "intervention_1", "qa_after_af", "fp_1", "qa_final"])
        self.assertIn(("qa_after_af", "aborted"), [(r[1], r[3]) for r in runs], "the interrupted run is kept")
        af_params = dict(db.execute("SELECT p.name, p.value FROM step_parameters p JOIN step_runs r ON r.id = p.step_run_id "
                                    "WHERE r.session_id = ? AND r.step_id = 'af_1'", (sid,)).fetchall())
        self.assertEqual(af_params.get("abrasive_grade"), 400.0)
        means = []
        for run_id, step_id, _, run_state, _ in runs:
            if step_id.startswith("qa") and run_state == "completed":
                n, mean = db.execute("SELECT COUNT(*), AVG(sa_um) FROM qa_results WHERE step_run_id = ?", (run_id,)).fetchone()
                self.assertEqual(n, 48, "%s: every patch of the 6 x 8 grid" % step_id)
                means.append(mean)
        print("process_session: QA mean Sa %s um" % ["%.4f" % m for m in means])
        self.assertEqual(len(means), 3)
        # The QA head's repeatability is 1 % per patch (0.15 % on the mean of 48): a 10 % drop is the
        # process, not the noise.
        self.assertLess(means[1], 0.9 * means[0], "AF lowered the roughness")
        self.assertLess(means[2], 0.9 * means[1], "FP lowered it further")
        n_messages = db.execute("SELECT COUNT(*) FROM messages WHERE session_id = ? AND source = 'safety_manager'",
                                (sid,)).fetchone()[0]
        self.assertGreater(n_messages, 0, "the session's safety events are in its record")


if __name__ == "__main__":
    rospy.init_node("test_process_session")
    rostest.rosrun("cell_description", "process_session", ProcessSession, sys.argv)
