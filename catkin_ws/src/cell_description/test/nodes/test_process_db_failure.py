#!/usr/bin/env python3
"""rostest: the database fails in the middle of a session (test/process_db_failure.test).
Once the first step's robot motion runs, this node takes an exclusive lock on the SQLite file
(another program holding the plant database); the executor's next write fails after its busy
timeout. Checked:
- the session stops (state stopped) with the database's error in its messages, naming the lock;
- the safety manager goes to STOPPED and the robot comes to rest (protective stop) and stays;
- every row committed before the failure is still there (the session, its first step run), and
  what came while the database was locked (the step run's end, the safety manager's stop) is
  written, stamped when it happened, once the lock is released;
- the unfinished session is then listed and can be closed."""
import sqlite3
import sys
import threading
import time
import unittest

import rospy
import rostest
from cell_msgs.msg import ProcessMessage, RobotStatus, SafetyState, SessionState
from cell_msgs.srv import SessionCommand


class Cell:
    def __init__(self):
        self.lock = threading.Lock()
        self.session = None
        self.safety = None
        self.speed = None
        self.moving_since = None
        self.max_speed_after_stop = 0.0
        self.stopped_at = None
        self.messages = []
        rospy.Subscriber("/process/session", SessionState, self.on_session, queue_size=50)
        rospy.Subscriber("/safety/state", SafetyState, self.on_safety, queue_size=10)
        rospy.Subscriber("/robot/status", RobotStatus, self.on_robot, queue_size=500)
        rospy.Subscriber("/process/messages", ProcessMessage, self.on_message, queue_size=200)

    def on_session(self, m):
        with self.lock:
            self.session = m

    def on_safety(self, m):
        with self.lock:
            self.safety = m

    def on_robot(self, m):
        with self.lock:
            self.speed = m.tcp_speed_mm_s
            if m.tcp_speed_mm_s > 5.0 and self.moving_since is None:
                self.moving_since = time.time()
            if self.stopped_at is not None and time.time() > self.stopped_at + 1.0:
                self.max_speed_after_stop = max(self.max_speed_after_stop, m.tcp_speed_mm_s)

    def on_message(self, m):
        with self.lock:
            self.messages.append((m.severity, m.text))

    def wait(self, predicate, timeout_s, what):
        deadline = time.time() + timeout_s
        while time.time() < deadline and not rospy.is_shutdown():
            with self.lock:
                if predicate(self):
                    return
            time.sleep(0.05)
        with self.lock:
            s = self.session
            state = "no session state" if s is None else s.state
            safety = None if self.safety is None else self.safety.state
        raise AssertionError("timed out waiting for %s (session %s, safety %s, speed %s)" % (what, state, safety, self.speed))


class ProcessDbFailure(unittest.TestCase):
    def test_a_locked_database_stops_the_session_safely_and_loses_nothing(self):
        cell = Cell()
        path = rospy.get_param("~database")
        rospy.wait_for_service("/process/command", timeout=120)
        command = rospy.ServiceProxy("/process/command", SessionCommand)
        cell.wait(lambda c: c.session is not None and c.session.state == "running" and c.moving_since is not None, 240,
                  "the session's first robot motion")
        with cell.lock:
            session_id = cell.session.session_id
        # Another program takes the database.
        holder = sqlite3.connect(path, timeout=10, isolation_level=None)
        holder.execute("BEGIN EXCLUSIVE")
        locked_at = time.time()
        cell.wait(lambda c: c.session.state == "stopped", 120, "the session to stop")
        stopped_after = time.time() - locked_at
        cell.wait(lambda c: c.safety is not None and c.safety.state == "STOPPED" and c.speed == 0.0, 30,
                  "the safety manager's stop and the robot at rest")
        at_rest_after = time.time() - locked_at
        with cell.lock:
            cell.stopped_at = time.time()
            errors = [t for s, t in cell.messages if s == ProcessMessage.ERROR and "database failed" in t]
        self.assertTrue(errors, "the database's error is in the log")
        self.assertIn("locked", errors[0].lower(), errors[0])
        time.sleep(3.0)  # it stays stopped
        with cell.lock:
            self.assertEqual(cell.safety.state, "STOPPED")
            self.assertEqual(cell.max_speed_after_stop, 0.0, "the robot stays at rest")
        print("process_db_failure: the session stopped %.1f s after the lock, the robot at rest after %.1f s: %s"
              % (stopped_after, at_rest_after, errors[0]))
        holder.rollback()
        holder.close()
        released_at = time.time()
        cell.wait(lambda c: any("database works again" in t for _, t in c.messages), 30, "the records kept meanwhile to be written")
        with cell.lock:
            again = [t for _, t in cell.messages if "database works again" in t][0]
        print("process_db_failure: %.1f s after the lock was released: %s" % (time.time() - released_at, again))

        # Nothing committed is lost; the unfinished session is there and can be closed.
        db = sqlite3.connect(path)
        state, ended = db.execute("SELECT state, ended_s FROM sessions WHERE id = ?", (session_id,)).fetchone()
        self.assertEqual(state, "running", "the session is unfinished in the database")
        self.assertIsNone(ended)
        runs = db.execute("SELECT step_id, state FROM step_runs WHERE session_id = ?", (session_id,)).fetchall()
        self.assertIn(("qa_initial", "failed"), runs, "the first step's run, begun before the lock, its end written after it")
        # What happened while the database was locked is there too: the safety manager's stop.
        stops = db.execute("SELECT time_s, message_text FROM messages WHERE session_id = ? AND source = 'safety_manager' AND message_text LIKE '%-> STOPPED%'",
                           (session_id,)).fetchall()
        self.assertTrue(stops, "the safety manager's stop, which came while the database was locked, is in the record")
        self.assertGreaterEqual(stops[0][0], locked_at - 1.0, "stamped when it happened: %s" % (stops,))
        self.assertLess(stops[0][0], released_at, "stamped when it happened, not when written: %s" % (stops,))
        db.close()
        answer = command(command="unfinished", user="test operator")
        self.assertTrue(answer.ok, answer.message)
        self.assertIn(str(session_id), answer.message)
        answer = command(command="close", user="test operator", session_id=session_id)
        self.assertTrue(answer.ok, answer.message)
        db = sqlite3.connect(path)
        state, ended = db.execute("SELECT state, ended_s FROM sessions WHERE id = ?", (session_id,)).fetchone()
        self.assertEqual(state, "aborted")
        self.assertIsNotNone(ended)


if __name__ == "__main__":
    rospy.init_node("test_process_db_failure")
    rostest.rosrun("cell_description", "process_db_failure", ProcessDbFailure, sys.argv)
