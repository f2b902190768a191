#!/usr/bin/env python3
"""The operator of the simulated polishing session (`./cell run process:=true strategy:=...`):
intervenes once when the step ~intervene_at (default qa_after_af) executes, so that the demo shows
the manual intervention: the session turns it into an MF step, the doors open, the simulated
operator walks in to the part (config/scenarios/process_session.yaml), works, leaves; this node
confirms once the scanners have seen them come in and the cabin is empty again (or, if nobody
comes in within ~enter_timeout_s, 60 s, as soon as the session accepts it). It uses only the
session executor's operator interface (process/command), as the HMI does, and prints what it does."""
import time

import rospy
from cell_msgs.msg import ScannerZones, SessionState
from cell_msgs.srv import SessionCommand


def main():
    rospy.init_node("demo_operator")
    step_id = rospy.get_param("~intervene_at", "qa_after_af")
    latest = {}
    enter_timeout_s = rospy.get_param("~enter_timeout_s", 60.0)
    rospy.Subscriber("process/session", SessionState, lambda m: latest.__setitem__("s", m), queue_size=5)
    seen = {"inside": False, "now": 1}

    def on_scanners(m):
        seen["now"] = m.persons_in_cabin if m.ok else 1
        if latest.get("awaiting") and m.ok and m.persons_in_cabin > 0:
            seen["inside"] = True

    rospy.Subscriber("scanner_zones/state", ScannerZones, on_scanners, queue_size=5)
    rospy.wait_for_service("process/command")
    command = rospy.ServiceProxy("process/command", SessionCommand)
    intervened = False
    while not rospy.is_shutdown():
        time.sleep(0.5)  # wall time: the operator's pace
        s = latest.get("s")
        if s is None or not 0 <= s.current < len(s.steps):
            continue
        step = s.steps[s.current]
        if not intervened and step.id == step_id and step.stage == "executing":
            answer = command(command="intervene", user="demo operator")
            print("demo operator: intervene during %s: %s" % (step_id, answer.message), flush=True)
            intervened = answer.ok
        elif s.state == "awaiting_confirm":
            if not latest.get("awaiting"):
                latest["awaiting"] = time.time()
                print("demo operator: in the cell for the manual work", flush=True)
            came_and_left = seen["inside"] and seen["now"] == 0
            if came_and_left or time.time() - latest["awaiting"] > enter_timeout_s:
                answer = command(command="confirm", user="demo operator")
                if answer.ok:
                    print("demo operator: confirmed (out of the cell): %s" % answer.message, flush=True)
                    latest["awaiting"] = None
                    seen["inside"] = False
        elif s.state in ("finished", "aborted", "stopped"):
            print("demo operator: the session is %s" % s.state, flush=True)
            return


if __name__ == "__main__":
    main()
