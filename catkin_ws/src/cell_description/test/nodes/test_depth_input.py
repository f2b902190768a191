#!/usr/bin/env python3
"""rostest: the depth input adapter on the drivers' layout (test/depth_input.test). The left
camera's adapter (rectified) passes every driver frame on: the same pixels, the stamp moved back
by exactly the offset, the frame name as the driver gave it, K = P's and D zero; the right
camera's (not rectified) passes none of the same driver's frames on, and its diagnostics name
the distorted image."""
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import CameraInfo, Image

DRIVER_FRAMES = 40  # about 1.3 s of a 30 Hz camera


class DepthInput(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.offset = rospy.get_param("~stamp_offset_s")
        self.driver = {"kinect_inner_left": {}, "kinect_inner_right": {}}
        self.driver_info = {}
        self.out = {"kinect_inner_left": {}, "kinect_inner_right": {}}
        self.out_info = {}
        self.diagnostics = {}
        for cam in self.driver:
            rospy.Subscriber("/%s/sd/image_depth_rect" % cam, Image, self.on_image, callback_args=(self.driver, cam), queue_size=50)
            rospy.Subscriber("/%s/sd/camera_info" % cam, CameraInfo, self.on_info, callback_args=(self.driver_info, cam), queue_size=50)
            rospy.Subscriber("/%s/depth/image_raw" % cam, Image, self.on_image, callback_args=(self.out, cam), queue_size=50)
            rospy.Subscriber("/%s/depth/camera_info" % cam, CameraInfo, self.on_info, callback_args=(self.out_info, cam), queue_size=50)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=50)

    def on_image(self, m, args):
        store, cam = args
        with self.lock:
            store[cam][m.header.stamp.to_nsec()] = m

    def on_info(self, m, args):
        store, cam = args
        with self.lock:
            store[cam] = m

    def on_diagnostics(self, m):
        with self.lock:
            for s in m.status:
                self.diagnostics[s.name] = s

    def test_a_rectified_input_is_passed_on_restamped_and_a_distorted_one_refused(self):
        deadline = time.time() + 60.0
        while not rospy.is_shutdown() and time.time() < deadline:
            with self.lock:
                if min(len(v) for v in self.driver.values()) >= DRIVER_FRAMES:
                    break
            time.sleep(0.1)
        time.sleep(0.5)  # the adapters' answers to the last frames
        offset_ns = int(round(self.offset * 1e9))
        with self.lock:
            left_in, left_out = dict(self.driver["kinect_inner_left"]), dict(self.out["kinect_inner_left"])
            right_in, right_out = dict(self.driver["kinect_inner_right"]), dict(self.out["kinect_inner_right"])
            driver_info, out_info = self.driver_info.get("kinect_inner_left"), self.out_info.get("kinect_inner_left")
            right_diag = [s for n, s in self.diagnostics.items() if "kinect_inner_right depth input" in n]
        self.assertGreaterEqual(len(left_in), DRIVER_FRAMES)
        self.assertGreaterEqual(len(right_in), DRIVER_FRAMES)
        # Left: from the adapter's first answer on (its subscription may connect after this node's),
        # every driver frame but the newest few (still on their way) comes out, moved back by the offset.
        self.assertTrue(left_out, "the rectified input passed nothing on")
        first = min(left_out) + offset_ns
        stamps = [s for s in sorted(left_in)[:-3] if s >= first]
        self.assertGreaterEqual(len(stamps), DRIVER_FRAMES // 2)
        matched = 0
        for s in stamps:
            out = left_out.get(s - offset_ns)
            self.assertIsNotNone(out, "driver frame %.3f not passed on at %.3f" % (s * 1e-9, (s - offset_ns) * 1e-9))
            self.assertEqual(out.data, left_in[s].data)
            self.assertEqual(out.header.frame_id, "kinect_inner_left_ir_optical_frame")
            matched += 1
        print("left: %d of %d driver frames passed on, each %.3f s earlier" % (matched, len(left_in), self.offset))
        self.assertIsNotNone(driver_info)
        self.assertIsNotNone(out_info)
        self.assertTrue(any(d != 0.0 for d in driver_info.D), "the drivers' layout sends the raw lens' D")
        self.assertEqual(list(out_info.D), [0.0] * len(driver_info.D))
        p = driver_info.P
        self.assertEqual(list(out_info.K), [p[0], 0.0, p[2], 0.0, p[5], p[6], 0.0, 0.0, 1.0])
        # Right: the same layout not declared rectified: nothing passed on, the reason in the diagnostics.
        self.assertEqual(len(right_out), 0, "%d frames of a distorted image passed on" % len(right_out))
        self.assertTrue(right_diag, "no diagnostics of the right camera's depth input")
        self.assertIn("distorted image", right_diag[-1].message)
        print("right: 0 of %d driver frames passed on; diagnostics: %s" % (len(right_in), right_diag[-1].message[:120]))


if __name__ == "__main__":
    rospy.init_node("depth_input_test")
    rostest.rosrun("cell_description", "depth_input", DepthInput)
