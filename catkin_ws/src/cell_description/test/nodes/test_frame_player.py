#!/usr/bin/env python3
"""rostest: cell_sim/FramePlayer (test/frame_player.test) plays a bag into its manager: every
message arrives, the depth frames (recorded 30 ms after their stamps) in step with the joint
states of their stamps rather than 30 ms behind, at the bag's pace times ~rate, the pixels
intact; a recorded run's output goes to /recorded/...; /clock reaches the last stamp."""
import statistics
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import String

T0 = 1000.0
FRAME_LAG_S = 0.030


class FramePlayer(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.rate = rospy.get_param("~rate")
        self.arrivals = {"joint": [], "image": []}  # (wall time, stamp)
        self.images = []
        self.recorded, self.unrenamed = [], []
        self.clock = 0.0
        rospy.Subscriber("/joint_states", JointState, self.on_joint, queue_size=500)
        rospy.Subscriber("/kinect_inner_left/depth/image_raw", Image, self.on_image, queue_size=50)
        rospy.Subscriber("/recorded/some/output", String, lambda m: self.recorded.append(m.data), queue_size=50)
        rospy.Subscriber("/some/output", String, lambda m: self.unrenamed.append(m.data), queue_size=50)
        rospy.Subscriber("/clock", Clock, self.on_clock, queue_size=50)

    def on_joint(self, m):
        with self.lock:
            self.arrivals["joint"].append((time.monotonic(), m.header.stamp.to_sec()))

    def on_image(self, m):
        with self.lock:
            self.arrivals["image"].append((time.monotonic(), m.header.stamp.to_sec()))
            self.images.append(m)

    def on_clock(self, m):
        with self.lock:
            self.clock = max(self.clock, m.clock.to_sec())

    def test_plays_in_stamp_order_at_the_bags_pace(self):
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                if len(self.arrivals["joint"]) == 100 and len(self.arrivals["image"]) == 20 and len(self.recorded) == 5:
                    break
            time.sleep(0.05)
        time.sleep(0.3)
        with self.lock:
            joint, image = list(self.arrivals["joint"]), list(self.arrivals["image"])
            self.assertEqual(len(joint), 100)
            self.assertEqual(len(image), 20)
            self.assertEqual(self.recorded, ["recorded %d" % k for k in range(5)])
            self.assertEqual(self.unrenamed, [], "a recorded output must go to /recorded/ only")
            self.assertAlmostEqual(self.clock, T0 + 0.99, places=6)
            for k, m in enumerate(self.images):
                self.assertEqual(bytes(m.data), bytes([k, 255 - k] * 12), "frame %d" % k)
        # Where each message was due in wall time: its stamp's offset over the rate. Against the
        # joint states' own offset, a frame must not come its recording lag (30 ms, over the rate)
        # late; the spread of both is the machine's.
        def offsets(arrivals):
            return [wall - (stamp - T0) / self.rate for wall, stamp in arrivals]
        joint_offset = statistics.median(offsets(joint))
        image_lag = statistics.median(offsets(image)) - joint_offset
        rospy.loginfo("frame player: frames %.1f ms after the joint states of their stamps (recorded %.1f ms after)",
                      1e3 * image_lag, 1e3 * FRAME_LAG_S / self.rate)
        self.assertLess(abs(image_lag), 0.5 * FRAME_LAG_S / self.rate,
                        "the frames come %.1f ms after the joint states of their stamps" % (1e3 * image_lag))
        # The pace: 0.99 s of stamps played over 0.99 / rate s of wall time.
        span = joint[-1][0] - joint[0][0]
        self.assertGreater(span, 0.8 * 0.99 / self.rate)
        self.assertLess(span, 1.5 * 0.99 / self.rate)


if __name__ == "__main__":
    rospy.init_node("test_frame_player")
    rostest.rosrun("cell_description", "frame_player", FramePlayer)
