#!/usr/bin/env python3
"""Detection latency of the safety stack, in data time (the simulator's /clock): from the moment
the true human-robot distance crosses d_max, or a person truly enters the cabin, to the first
speed command that reacts (a cap at v_slow or a stop; an emergency stop). A reaction that began
before the truth crossed (the estimate is conservative) counts as a negative latency.

Run beside a scenario with the safety manager, e.g.
  ./cell env roslaunch cell_description cell.launch scenario:=$PWD/config/scenarios/fig18_slowdown_stop.yaml safety:=true &
  ./cell env python3 scripts/measure_safety_latency.py [SECONDS]
It prints one line per event and a summary when it ends (SECONDS of data time, default 15).
With --log the latencies are appended to a file; --summarize prints the summary of such files
(several runs together). With --reset-when-empty the emergency stop is reset once the cabin is
empty again, so that every entry of a scenario is an event of its own."""
import argparse
import math
import time

import rospy
from cell_msgs.msg import HumanRobotDistance, PersonArray, SpeedCommand
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

D_MAX = 0.25
V_SLOW = 20.0


class Probe:
    def __init__(self):
        self.last_distance = None
        self.inside = {}
        self.empty_since = None
        self.pending = []  # (kind, data time)
        self.latencies = {"d_max": [], "enter": []}
        self.reacting_since = {"d_max": None, "enter": None}  # data time the current reaction began
        rospy.Subscriber("ground_truth/distance", HumanRobotDistance, self.on_distance, queue_size=200)
        rospy.Subscriber("ground_truth/people", PersonArray, self.on_people, queue_size=50)
        rospy.Subscriber("safety/speed_command", SpeedCommand, self.on_command, queue_size=500)
        # The scenario's end: the inputs stop, the safety manager stops the robot; not an event's answer.
        self.finished = False
        rospy.Subscriber("sim/finished", Bool, self.on_finished, queue_size=1)

    def on_finished(self, m):
        self.finished = self.finished or m.data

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
        if any(self.inside.values()):
            self.empty_since = None
        elif self.empty_since is None:
            self.empty_since = m.header.stamp.to_sec()

    def empty_for(self, now):
        return 0.0 if self.empty_since is None else now - self.empty_since

    def event(self, kind, at):
        since = self.reacting_since[kind]
        if since is not None and since <= at:
            # The estimate is conservative: the reaction can come before the truth crosses.
            self.latencies[kind].append(since - at)
            print("%s at %.3f s: already reacting, since %.1f ms before" % (kind, at, 1e3 * (at - since)))
        else:
            self.pending.append((kind, at))

    def on_command(self, m):
        if self.finished:
            return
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


def summarize(latencies):
    for kind, values in latencies.items():
        if values:
            v = sorted(values)
            p99 = v[min(len(v) - 1, int(math.ceil(0.99 * len(v))) - 1)]  # nearest rank
            print("%s: %d events, median %.1f ms, p99 %.1f ms, min %.1f ms, max %.1f ms"
                  % (kind, len(v), 1e3 * v[len(v) // 2], 1e3 * p99, 1e3 * v[0], 1e3 * v[-1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("seconds", nargs="?", type=float, default=15.0, help="data time to watch")
    parser.add_argument("--log", help="append each event's latency to this file ('kind seconds' per line)")
    parser.add_argument("--reset-when-empty", action="store_true",
                        help="call safety/reset once the cabin has truly been empty for 1.5 s after an emergency stop, "
                             "so that the next entry is an event of its own")
    parser.add_argument("--summarize", nargs="+", metavar="LOG", help="only print the summary of these logs")
    args = parser.parse_args()
    if args.summarize:
        latencies = {}
        for path in args.summarize:
            with open(path) as f:
                for line in f:
                    kind, value = line.split()
                    latencies.setdefault(kind, []).append(float(value))
        summarize(latencies)
        return
    rospy.init_node("measure_safety_latency", anonymous=True)
    probe = Probe()
    while rospy.Time.now().to_sec() == 0.0 and not rospy.is_shutdown():
        rospy.sleep(0.01)
    end = rospy.Time.now().to_sec() + args.seconds
    reset = rospy.ServiceProxy("safety/reset", Trigger) if args.reset_when_empty else None
    next_reset = 0.0
    try:
        while not rospy.is_shutdown() and rospy.Time.now().to_sec() < end and not probe.finished:
            time.sleep(0.05)  # wall time: the simulated clock stops with the scenario
            now = rospy.Time.now().to_sec()
            if reset and probe.reacting_since["enter"] is not None and probe.empty_for(now) > 1.5 and now > next_reset:
                answer = reset()
                print("reset at %.3f s: %s" % (now, "accepted" if answer.success else answer.message))
                next_reset = now + 0.5
    except rospy.exceptions.ROSInterruptException:
        pass  # the scenario ended first
    summarize(probe.latencies)
    if args.log:
        with open(args.log, "a") as f:
            for kind, values in probe.latencies.items():
                for v in values:
                    f.write("%s %.6f\n" % (kind, v))
    for kind, at in probe.pending:
        print("%s at %.3f s: no reaction seen%s" % (kind, at, " (an emergency stop is expected only with the cameras failed)" if kind == "enter" else ""))


if __name__ == "__main__":
    main()
