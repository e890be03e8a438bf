"""Unit tests of the bridge's cameras without a camera: the episodes' camera_info at a smaller
scale (the C++ ScaledCamera rule, against figures computed by hand), the choice of the external
RealSense by serial number, the resizing of the episodes' frames, and where the hello, the
recorder and the command line use them."""

import contextlib
import io
import math
import os
import sys
import unittest
from types import SimpleNamespace

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

from whirl_bridge.backend import BridgeError  # noqa: E402
from whirl_bridge.camera import check_episode_scale, scaled_camera_info, scaled_size  # noqa: E402
from whirl_bridge.cli import parse_args  # noqa: E402
from whirl_bridge.handlers import RequestHandler  # noqa: E402
from whirl_bridge.messages import RobotDescription, gripper_limits  # noqa: E402
from whirl_bridge.recorder import EpisodeRecorder  # noqa: E402
from whirl_bridge.stretch_backend import choose_device, describe_devices, opencv_for, resize_images  # noqa: E402

DISTORTION = [0.12, -0.25, 0.001, -0.002, 0.1]


def camera(width=640, height=480, fx=615.2, fy=615.9, cx=321.3, cy=241.7):
    return {"image_width": width, "image_height": height,
            "camera_matrix": {"rows": 3, "cols": 3, "data": [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]},
            "distortion_model": "plumb_bob",
            "distortion_coefficients": {"rows": 1, "cols": 5, "data": list(DISTORTION)}}


class ScaledCameraTest(unittest.TestCase):
    def test_a_quarter_of_640x480(self):
        full = camera()
        s = scaled_camera_info(full, 0.25)
        k = s["camera_matrix"]["data"]
        self.assertEqual((s["image_width"], s["image_height"]), (160, 120))
        self.assertAlmostEqual(k[0], 153.8, places=9)      # 615.2 * 160/640
        self.assertAlmostEqual(k[4], 153.975, places=9)    # 615.9 * 120/480
        self.assertAlmostEqual(k[2], 79.95, places=9)      # (321.3 + 0.5) * 0.25 - 0.5 = 80.45 - 0.5
        self.assertAlmostEqual(k[5], 60.05, places=9)      # (241.7 + 0.5) * 0.25 - 0.5 = 60.55 - 0.5
        self.assertEqual([k[1], k[3], k[6], k[7], k[8]], [0.0, 0.0, 0.0, 0.0, 1.0])
        self.assertEqual(s["distortion_coefficients"]["data"], DISTORTION)
        self.assertEqual(s["distortion_model"], "plumb_bob")
        self.assertEqual(full, camera())  # the camera's own camera_info is not changed

    def test_the_actual_ratio_of_the_rounded_sizes(self):
        # 645 x 0.5 = 322.5 rounds to 323 (std::lround: halves away from zero; Python's round: 322),
        # 481 x 0.5 = 240.5 to 241; then sx = 323/645 and sy = 241/481, not 0.5.
        s = scaled_camera_info(camera(width=645, height=481, fx=645.0, fy=481.0, cx=0.0, cy=0.0), 0.5)
        k = s["camera_matrix"]["data"]
        self.assertEqual((s["image_width"], s["image_height"]), (323, 241))
        self.assertAlmostEqual(k[0], 323.0, places=9)  # 645 * 323/645
        self.assertAlmostEqual(k[4], 241.0, places=9)  # 481 * 241/481
        self.assertAlmostEqual(k[2], 0.5 * 323 / 645 - 0.5, places=12)
        self.assertAlmostEqual(k[5], 0.5 * 241 / 481 - 0.5, places=12)
        self.assertEqual(scaled_size(640, 480, 1.0), (640, 480))

    def test_scales_refused(self):
        for scale in (0.0, -0.25, 1.5, math.nan, math.inf):
            with self.assertRaisesRegex(BridgeError, "must be > 0 and <= 1"):
                check_episode_scale(scale)
        with self.assertRaisesRegex(BridgeError, r"leaves 6x5 px of the camera's 640x480 \(at least 8x8"):
            scaled_camera_info(camera(), 0.01)


SERIALS = [("Intel RealSense D435I", "146322070001"), ("Intel RealSense D405", "218622270002"),
           ("Intel RealSense D415", "827112070003")]


class ChooseDeviceTest(unittest.TestCase):
    def test_the_serial_given(self):
        self.assertEqual(choose_device(SERIALS, "827112070003"), "827112070003")

    def test_no_serial_lists_the_devices(self):
        with self.assertRaises(BridgeError) as e:
            choose_device(SERIALS, "")
        message = str(e.exception)
        self.assertIn("no --camera-serial", message)
        self.assertIn("Intel RealSense D435I (serial 146322070001), Intel RealSense D405 (serial 218622270002), "
                      "Intel RealSense D415 (serial 827112070003)", message)
        self.assertIn("Pass --camera-serial with the external camera's serial", message)

    def test_a_serial_not_connected_is_named(self):
        with self.assertRaisesRegex(BridgeError, r"--camera-serial 999: no RealSense device with that serial is "
                                                 r"connected; connected RealSense devices: Intel RealSense D435I"):
            choose_device(SERIALS, "999")
        with self.assertRaisesRegex(BridgeError, "connected RealSense devices: none"):
            choose_device([], "999")
        self.assertEqual(describe_devices([]), "none")


class OlderCv2:
    """cv2.resize recorded, not done (an OpenCV without INTER_NEAREST_EXACT)."""
    INTER_AREA, INTER_NEAREST = 3, 0

    def __init__(self):
        self.calls = []

    def resize(self, image, size, interpolation):
        self.calls.append((image, size, interpolation))
        return "%s at %dx%d" % (image, size[0], size[1])


class FakeCv2(OlderCv2):
    """As OpenCV >= 4.5."""
    INTER_NEAREST_EXACT = 6


class ResizeTest(unittest.TestCase):
    def test_colour_by_area_depth_by_the_nearest_pixel(self):
        cv2 = FakeCv2()
        self.assertEqual(resize_images(cv2, "bgr", "depth", (160, 120)), ("bgr at 160x120", "depth at 160x120"))
        self.assertEqual(cv2.calls, [("bgr", (160, 120), FakeCv2.INTER_AREA),
                                     ("depth", (160, 120), FakeCv2.INTER_NEAREST_EXACT)])

    def test_plain_nearest_on_an_older_opencv(self):
        cv2 = OlderCv2()
        resize_images(cv2, "bgr", "depth", (160, 120))
        self.assertEqual(cv2.calls[1][2], OlderCv2.INTER_NEAREST)

    def test_opencv_is_needed_below_scale_1(self):
        def missing(name):
            raise ImportError("No module named '%s'" % name)
        with self.assertRaisesRegex(BridgeError, r"--episode-scale 0.25 needs OpenCV \(cv2\).*--episode-scale 1"):
            opencv_for(0.25, missing)
        self.assertIsNone(opencv_for(1.0, missing))
        self.assertEqual(opencv_for(0.25, lambda name: "the module " + name), "the module cv2")


def description(episode_camera=None):
    return RobotDescription("r", [gripper_limits()], camera(), episode_camera)


class HelloAndRecorderTest(unittest.TestCase):
    def hello(self, robot):
        backend = SimpleNamespace(homed=lambda: True, runstopped=lambda: False, hello_extra=dict)
        server = SimpleNamespace(description=robot, backend=backend, state_port=4711, now=lambda: 1.5)
        return RequestHandler(server).hello()

    def test_the_hello_gives_the_episodes_camera(self):
        small = scaled_camera_info(camera(), 0.25)
        hello = self.hello(description(small))
        self.assertEqual(hello["camera"]["image_width"], 640)
        self.assertEqual(hello["episode_camera"], small)
        self.assertEqual(hello["robot"]["episode_camera"], small)  # as the C++ side's ToJson
        hello = self.hello(description())
        self.assertEqual(hello["episode_camera"], camera())
        self.assertNotIn("episode_camera", hello["robot"])

    def test_the_recorder_records_episode_frames(self):
        backend = SimpleNamespace(episode_frame=lambda: (b"small colour", b"small depth"),
                                  capture_frame=lambda: (b"full colour", b"full depth"), joints=lambda: [0.0])
        recorder = EpisodeRecorder(2.0)
        recorder.start(7, 10.0, backend)
        recorder.finish(10.2, backend, None)
        self.assertEqual(recorder.episode.colour_png, [b"small colour", b"small colour"])
        self.assertEqual(recorder.episode.depth_png, [b"small depth", b"small depth"])


class CommandLineTest(unittest.TestCase):
    FILES = ["--backend", "files", "--urdf", "u.urdf", "--files", "ds"]

    def refused(self, argv, message):
        err = io.StringIO()
        with contextlib.redirect_stderr(err), self.assertRaises(SystemExit) as e:
            parse_args(argv)
        self.assertEqual(e.exception.code, 2)
        self.assertIn(message, err.getvalue())

    def test_defaults_by_backend(self):
        self.assertEqual(parse_args([]).episode_scale, 0.25)
        self.assertEqual(parse_args([]).camera_serial, "")
        self.assertEqual(parse_args(["--camera-serial", "827112070003", "--episode-scale", "0.5"]).episode_scale, 0.5)
        self.assertEqual(parse_args(self.FILES).episode_scale, 1.0)
        self.assertEqual(parse_args(self.FILES + ["--episode-scale", "1"]).episode_scale, 1.0)

    def test_refusals(self):
        self.refused(self.FILES + ["--episode-scale", "0.25"], "the files backend sends the dataset's PNG files")
        self.refused(["--episode-scale", "0"], "--episode-scale 0.0: must be > 0 and <= 1")
        self.refused(["--episode-scale", "2"], "must be > 0 and <= 1")
        self.refused(self.FILES + ["--camera-serial", "1"], "--camera-serial: only with --backend stretch")


if __name__ == "__main__":
    unittest.main()
