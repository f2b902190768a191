#!/usr/bin/env python3
"""Detection latency of the safety stack, in data time (the simulator's /clock): from the moment
the true human-robot distance crosses d_max, or a person truly enters the cabin, to the first
speed command that reacts (a cap at v_slow or a stop; an emergency stop). A reaction that began
before the truth crossed (the estimate is conservative) counts as a negative latency.

Run beside a scenario with the safety manager, e.g.
  ./cell env roslaunch cell_description cell.launch scenario:=$PWD/config/scenarios/fig18_slowdown_stop.yaml safety:=true &
  ./cell env python3 scripts/measure_safety_latency.py [SECONDS]
It prints one line per event and a summary when it ends (SECONDS of data time, default 15)."""
import sys

import rospy
from cell_msgs.msg import HumanRobotDistance, PersonArray, SpeedCommand

D_MAX = 0.25
V_SLOW = 20.0


class Probe:
    def __init__(self):
        self.last_distance = None
        self.inside = {}
        self.pending = []  # (kind, data time)
        self.latencies = {"d_max": [], "enter": []}
        self.reacting_since = {"d_max": None, "enter": None}  # data time the current reaction began
        rospy.Subscriber("ground_truth/distance", HumanRobotDistance, self.on_distance, queue_size=200)
        rospy.Subscriber("ground_truth/people", PersonArray, self.on_people, queue_size=50)
        rospy.Subscriber("safety/speed_command", SpeedCommand, self.on_command, queue_size=500)

    def on_distance(self, m):
        d = m.min_distance_m
        if self.last_distance is not None and self.last_distance > D_MAX >= d:
            self.event("d_max", m.header.stamp.to_sec())
        self.last_distance = d

    def on_people(self, m):
        for p in m.people:
            if p.inside_cabin and not self.inside.get(p.name, False):
                self.event("enter", m.header.stamp.to_sec())
            self.inside[p.name] = p.inside_cabin

    def event(self, kind, at):
        since = self.reacting_since[kind]
        if since is not None and since <= at:
            # The estimate is conservative: the reaction can come before the truth crosses.
            self.latencies[kind].append(since - at)
            print("%s at %.3f s: already reacting, since %.1f ms before" % (kind, at, 1e3 * (at - since)))
        else:
            self.pending.append((kind, at))

    def on_command(self, m):
        t = m.header.stamp.to_sec()
        reacts = {
            "d_max": m.mode != SpeedCommand.MODE_RUN or (m.speed_limit_active and m.speed_limit_mm_s <= V_SLOW + 1e-6),
            "enter": m.mode == SpeedCommand.MODE_EMERGENCY_STOP,
        }
        for kind, now in reacts.items():
            if not now:
                self.reacting_since[kind] = None
            elif self.reacting_since[kind] is None:
                self.reacting_since[kind] = t
        for event in list(self.pending):
            kind, at = event
            if t >= at and reacts[kind]:
                self.latencies[kind].append(t - at)
                print("%s at %.3f s: speed command %.1f ms later (%s)" % (kind, at, 1e3 * (t - at), m.reason))
                self.pending.remove(event)


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 15.0
    rospy.init_node("measure_safety_latency", anonymous=True)
    probe = Probe()
    while rospy.Time.now().to_sec() == 0.0 and not rospy.is_shutdown():
        rospy.sleep(0.01)
    end = rospy.Time.now().to_sec() + seconds
    try:
        while not rospy.is_shutdown() and rospy.Time.now().to_sec() < end:
            rospy.sleep(0.05)
    except rospy.exceptions.ROSInterruptException:
        pass  # the scenario ended first
    for kind, values in probe.latencies.items():
        if values:
            v = sorted(values)
            print("%s: %d events, median %.1f ms, max %.1f ms" % (kind, len(v), 1e3 * v[len(v) // 2], 1e3 * v[-1]))
    for kind, at in probe.pending:
        print("%s at %.3f s: no reaction seen%s" % (kind, at, " (an emergency stop is expected only with the cameras failed)" if kind == "enter" else ""))


if __name__ == "__main__":
    main()
