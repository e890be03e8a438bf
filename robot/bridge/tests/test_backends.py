"""Unit tests of the backends' pieces that run without a robot or sockets: the URDF's joints, the
dataset's checks, the file backend's motion and guarded stop, the PNG writer, and the Stretch
backend's pure helpers (waypoint thinning, base poses, odometry)."""

import json
import math
import os
import shutil
import struct
import sys
import tempfile
import unittest
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

from whirl_bridge import png  # noqa: E402
from whirl_bridge.backend import BridgeError  # noqa: E402
from whirl_bridge.dataset import read_camera_yaml, read_samples  # noqa: E402
from whirl_bridge.file_backend import FileBackend, parse_contact  # noqa: E402
from whirl_bridge.messages import RobotDescription, gripper_limits, parse_trajectory  # noqa: E402
from whirl_bridge.stretch_backend import (BaseOdometry, base_poses, choose_waypoints, gripper_changes,  # noqa: E402
                                          waypoint_times, warp_time)  # noqa: E402
from whirl_bridge.urdf import read_urdf_joints  # noqa: E402

STRETCH_URDF = os.path.join(HERE, "..", "..", "..", "assets", "stretch", "stretch.urdf")
CAMERA_YAML = """image_width: 4
image_height: 2
camera_matrix: {rows: 3, cols: 3, data: [600, 0, 2, 0, 601, 1, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.1, -0.2, 0, 0, 0.05]}
"""


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


class UrdfTest(unittest.TestCase):
    def test_the_stretch_urdf_as_whirl_sim_serve_describes_it(self):
        joints = read_urdf_joints(STRETCH_URDF)
        self.assertEqual([j.name for j in joints], ["translate_mobile_base", "rotate_mobile_base", "joint_lift",
                                                    "joint_arm", "joint_wrist_yaw", "joint_wrist_pitch",
                                                    "joint_wrist_roll"])
        lift = joints[2]
        self.assertEqual((lift.lower, lift.upper, lift.max_speed, lift.unit), (0.0, 1.1, 0.15, "m"))
        self.assertEqual((joints[1].lower, joints[1].upper), (None, None))  # continuous

    def test_depth_first_order_and_refusals(self):
        with tempfile.TemporaryDirectory() as d:
            urdf = os.path.join(d, "r.urdf")
            write(urdf, """<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="e"/>
              <joint name="j_ab" type="revolute"><parent link="a"/><child link="b"/>
                <limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
              <joint name="j_ae" type="prismatic"><parent link="a"/><child link="e"/>
                <limit lower="0" upper="1" velocity="1" effort="1"/></joint>
              <joint name="j_bc" type="continuous"><parent link="b"/><child link="c"/>
                <limit velocity="3" effort="1"/></joint></robot>""")
            self.assertEqual([j.name for j in read_urdf_joints(urdf)], ["j_ab", "j_bc", "j_ae"])
            write(urdf, """<robot name="r"><link name="a"/><link name="b"/>
              <joint name="p" type="planar"><parent link="a"/><child link="b"/></joint></robot>""")
            with self.assertRaisesRegex(BridgeError, "joint 'p' is planar"):
                read_urdf_joints(urdf)
            write(urdf, """<robot name="r"><link name="a"/><link name="b"/>
              <joint name="s" type="revolute"><parent link="a"/><child link="b"/>
                <limit lower="0" upper="1" velocity="0" effort="1"/></joint></robot>""")
            with self.assertRaisesRegex(BridgeError, "joint 's': no finite maximum speed"):
                read_urdf_joints(urdf)


class DatasetAndFileBackendTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        os.makedirs(os.path.join(self.dir, "frames"))
        write(os.path.join(self.dir, "camera.yaml"), CAMERA_YAML)
        lines = []
        for i, lift in enumerate((0.5, 0.9)):
            write(os.path.join(self.dir, "frames", "%d.png" % i), "colour %d" % i)
            lines.append(json.dumps({"image": "frames/%d.png" % i, "depth": None,
                                     "joints": {"joint_lift": lift, "joint_arm": 0.1}}))
        write(os.path.join(self.dir, "samples.jsonl"), "\n".join(lines) + "\n\n")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def backend(self, **kwargs):
        return FileBackend(STRETCH_URDF, self.dir, **kwargs)

    def test_camera_yaml_becomes_camera_info(self):
        camera = read_camera_yaml(os.path.join(self.dir, "camera.yaml"))
        self.assertEqual(camera["camera_matrix"]["data"][4], 601.0)
        self.assertEqual(camera["distortion_coefficients"], {"rows": 1, "cols": 5, "data": [0.1, -0.2, 0, 0, 0.05]})
        write(os.path.join(self.dir, "camera.yaml"), CAMERA_YAML.replace("plumb_bob", "equidistant"))
        with self.assertRaisesRegex(BridgeError, "distortion_model' is 'equidistant'"):
            read_camera_yaml(os.path.join(self.dir, "camera.yaml"))

    def test_samples_are_checked_by_line(self):
        self.assertEqual(len(read_samples(self.dir)), 2)
        with open(os.path.join(self.dir, "samples.jsonl"), "a") as f:
            f.write('{"image": "frames/9.png", "joints": {"joint_lift": 0.5}}\n')
        with self.assertRaisesRegex(BridgeError, r"samples.jsonl:4: no such image file"):
            read_samples(self.dir)

    def test_the_start_posture_and_the_nearest_frame(self):
        b = self.backend(start_sample=1)
        names = b.describe().names()
        q = dict(zip(names, b.joints()))
        self.assertEqual((q["joint_lift"], q["joint_arm"], q["translate_mobile_base"], q["gripper"]),
                         (0.9, 0.1, 0.0, 0.0))
        self.assertEqual(b.capture_frame(), (b"colour 1", b""))
        with self.assertRaisesRegex(BridgeError, "--start-sample 2: .* has samples 0..1"):
            self.backend(start_sample=2)

    def lift_to(self, b, lift, duration_s):
        q0 = b.joints()
        description: RobotDescription = b.describe()
        names = description.names()
        q1 = list(q0)
        q1[names.index("joint_lift")] = lift
        t, refusal = parse_trajectory({"joints": names, "points": [{"t": 0.0, "q": q0}, {"t": duration_s, "q": q1}]},
                                      description)
        self.assertIsNone(refusal)
        b.begin(t)
        return names.index("joint_lift")

    def test_moves_along_the_trajectory_by_the_clock(self):
        b = self.backend()
        lift = self.lift_to(b, 0.6, 2.0)
        b.advance(10.0)
        self.assertTrue(b.moving())
        b.advance(11.0)
        self.assertAlmostEqual(b.joints()[lift], 0.55)
        self.assertEqual(b.capture_frame()[0], b"colour 0")
        b.advance(12.5)
        self.assertFalse(b.moving())
        self.assertAlmostEqual(b.joints()[lift], 0.6)
        self.assertIsNone(b.stop_reason())

    def test_a_halt_stays_where_it_is(self):
        b = self.backend()
        lift = self.lift_to(b, 0.6, 2.0)
        b.advance(0.0)
        b.advance(0.5)
        b.halt("stop")
        b.advance(5.0)
        self.assertFalse(b.moving())
        self.assertAlmostEqual(b.joints()[lift], 0.525)

    def test_a_guarded_stop_where_the_joint_crosses_the_contact(self):
        b = self.backend(contact=parse_contact("joint_lift=0.53"))
        lift = self.lift_to(b, 0.6, 2.0)
        b.advance(0.0)
        b.advance(1.0)
        self.assertFalse(b.moving())
        self.assertEqual(b.joints()[lift], 0.53)
        self.assertEqual(b.stop_reason(), "guarded contact: joint_lift at 0.53 (--contact-at)")
        with self.assertRaisesRegex(BridgeError, "must be JOINT=VALUE"):
            parse_contact("joint_lift")
        with self.assertRaisesRegex(BridgeError, "not a joint of this robot"):
            self.backend(contact=parse_contact("joint_elbow=1"))


class PngTest(unittest.TestCase):
    def decode(self, data):
        """IHDR fields and the rows, read back by hand."""
        self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n")
        pos, chunks = 8, {}
        while pos < len(data):
            (n,) = struct.unpack(">I", data[pos:pos + 4])
            kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
            self.assertEqual(struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0], zlib.crc32(kind + body))
            chunks[kind] = body
            pos += 12 + n
        return struct.unpack(">IIBBBBB", chunks[b"IHDR"]), zlib.decompress(chunks[b"IDAT"])

    def test_depth_and_colour_round_trip(self):
        header, raw = self.decode(png.encode_grey16(2, 2, struct.pack(">4H", 1, 500, 65535, 0)))
        self.assertEqual(header, (2, 2, 16, 0, 0, 0, 0))
        self.assertEqual(raw, b"\0" + struct.pack(">2H", 1, 500) + b"\0" + struct.pack(">2H", 65535, 0))
        header, raw = self.decode(png.encode_rgb8(1, 2, b"\x01\x02\x03\x04\x05\x06"))
        self.assertEqual(header[:4], (1, 2, 8, 2))
        self.assertEqual(raw, b"\0\x01\x02\x03\0\x04\x05\x06")
        with self.assertRaises(ValueError):
            png.encode_rgb8(2, 2, b"\0" * 3)


class StretchHelpersTest(unittest.TestCase):
    def test_a_straight_line_is_sent_as_one_segment(self):
        times = [0.1 * i for i in range(31)]  # 3 s in 0.1 s steps along a straight line
        qs = [[0.01 * i, 0.0] for i in range(31)]
        self.assertEqual(choose_waypoints(times, qs, [0.005, 0.01]), [0, 30])

    def test_the_corners_are_kept(self):
        # Out and back in 2 s: the corner at 1 s must be kept, or the path is cut by 10 cm.
        times = [0.1 * i for i in range(21)]
        qs = [[0.01 * min(i, 20 - i)] for i in range(21)]
        self.assertEqual(choose_waypoints(times, qs, [0.005]), [0, 10, 20])

    def test_close_corners_are_kept_and_their_intervals_stretched(self):
        # A 4 cm zig-zag every 0.3 s: every corner is sent, each interval stretched to 0.85 s.
        times = [0.1 * i for i in range(31)]
        qs = [[0.04 * (min(i % 6, 6 - i % 6) / 3.0)] for i in range(31)]
        keep = choose_waypoints(times, qs, [0.005])
        self.assertEqual(keep, [0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30])
        at = waypoint_times(times, keep, 0.85)
        self.assertEqual(len(at), len(keep))
        self.assertTrue(all(b - a >= 0.85 - 1e-12 for a, b in zip(at, at[1:])))
        self.assertAlmostEqual(at[-1], 10 * 0.85)
        # Intervals already longer than the spacing keep their own length.
        self.assertEqual(waypoint_times([0.0, 2.0, 2.1], [0, 1, 2], 0.85), [0.0, 2.0, 2.85])

    def test_times_between_the_points_sent_are_stretched_with_them(self):
        before, after = [0.0, 0.3, 2.0], [0.0, 0.85, 2.55]
        self.assertAlmostEqual(warp_time(0.15, before, after), 0.425)  # half way through the first
        self.assertAlmostEqual(warp_time(1.15, before, after), 1.7)
        self.assertAlmostEqual(warp_time(2.5, before, after), 3.05)  # after the end: as long again

    def test_the_gripper_is_not_a_corner(self):
        times = [0.0, 0.5, 1.0, 1.5, 2.0]
        qs = [[0.0, 0.0], [0.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
        self.assertEqual(choose_waypoints(times, qs, [0.005, 0.0]), [0, 4])

    def test_base_poses_follow_the_heading(self):
        poses = base_poses([0.0, 0.0, 1.0], [0.0, math.pi / 2, math.pi / 2])
        self.assertEqual(poses[0], (0.0, 0.0, 0.0))
        x, y, theta = poses[2]
        self.assertAlmostEqual(x, 0.0)
        self.assertAlmostEqual(y, 1.0)
        self.assertAlmostEqual(theta, math.pi / 2)

    def test_odometry_unwraps_the_heading_and_signs_the_travel(self):
        o = BaseOdometry()
        o.update(1.0, 1.0, 6.2)
        o.update(1.0, 1.0, 0.1)  # theta wrapped past 2 pi
        self.assertAlmostEqual(o.heading_rad, 0.1 + 2 * math.pi - 6.2)
        o.update(1.0 - 0.2 * math.cos(0.1), 1.0 - 0.2 * math.sin(0.1), 0.1)  # backwards
        self.assertAlmostEqual(o.travel_m, -0.2)

    def test_gripper_changes(self):
        robot = RobotDescription("r", read_urdf_joints(STRETCH_URDF) + [gripper_limits()])
        points = [{"t": float(t), "q": [q]} for t, q in enumerate((0.0, 0.7, 1.0, 0.2))]
        t, _ = parse_trajectory({"joints": ["gripper"], "points": points}, robot)
        self.assertEqual(gripper_changes(t, closed_now=False), [(1.0, True), (3.0, False)])
        self.assertEqual(gripper_changes(t, closed_now=True), [(0.0, False), (1.0, True), (3.0, False)])


if __name__ == "__main__":
    unittest.main()
