#!/usr/bin/env python3
"""Writes the frame player's test bag (test/frame_player.test) to the path given and prints it
(roslaunch runs it for a parameter's value, before any node starts). 1 s of data in the order a recorder receives
it: joint states at 100 Hz recorded at their stamps, depth frames at 20 Hz recorded 30 ms after
their stamps (rendering and transport), and a recorded run's output (std_msgs/String, no header)
at 5 Hz."""
import os
import sys

import rosbag
import rospy
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import String

T0 = 1000.0
FRAME_LAG_S = 0.030


def main():
    path = sys.argv[1]
    os.makedirs(os.path.dirname(path), exist_ok=True)
    messages = []
    for k in range(100):
        js = JointState(name=["axis_1"], position=[0.01 * k])
        js.header.stamp = rospy.Time.from_sec(T0 + 0.01 * k)
        messages.append((T0 + 0.01 * k, "/joint_states", js))
    for k in range(20):
        img = Image(height=3, width=4, encoding="16UC1", step=8, is_bigendian=0)
        img.header.stamp = rospy.Time.from_sec(T0 + 0.005 + 0.05 * k)
        img.header.frame_id = "kinect_inner_left_depth_optical_frame"
        img.data = bytes([k, 255 - k] * 12)
        messages.append((T0 + 0.005 + 0.05 * k + FRAME_LAG_S, "/kinect_inner_left/depth/image_raw", img))
    for k in range(5):
        messages.append((T0 + 0.2 * k + 0.001, "/some/output", String(data="recorded %d" % k)))
    messages.sort(key=lambda m: m[0])
    with rosbag.Bag(path, "w") as bag:
        for t, topic, msg in messages:
            bag.write(topic, msg, t=rospy.Time.from_sec(t))
    sys.stdout.write(path)


if __name__ == "__main__":
    main()
