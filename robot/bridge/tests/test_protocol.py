"""Unit tests of the bridge's message checks (no sockets): the header, the session gate and the
trajectory checks, with the codes and messages the C++ robot side gives for the same input
(tests/link/protocol_test.cc)."""

import json
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from whirl_bridge import protocol as p  # noqa: E402
from whirl_bridge.messages import (JointLimits, RobotDescription, check_start, gripper_limits,  # noqa: E402
                                   parse_trajectory, positions_at)


def header(**fields):
    h = {"v": 1, "session": "s1", "seq": 3, "type": "heartbeat"}
    h.update(fields)
    return json.dumps(h).encode()


def robot():
    return RobotDescription("test", [JointLimits("joint_lift", 0.0, 1.1, 0.1, "m"),
                                     JointLimits("joint_wrist_yaw", -1.75, 4.0, 0.5),
                                     JointLimits("rotate_mobile_base", None, None, 1.0),
                                     gripper_limits()])


def trajectory(joints, *points):
    return {"joints": joints, "points": [{"t": t, "q": q} for t, q in points]}


class Refuses:
    def assertRefused(self, refusal, code, contains):
        self.assertIsNotNone(refusal, "not refused; wanted %s" % code)
        self.assertEqual(refusal.code, code, refusal.message)
        self.assertIn(contains, refusal.message)


class HeaderTest(unittest.TestCase, Refuses):
    def parse(self, *parts):
        return p.parse_request(list(parts))

    def test_a_well_formed_request_parses(self):
        request, refusal = self.parse(header(type="execute", frames=2, ttl_s=0.5, t=12.0), b"\x89PNG", b"\0" * 10)
        self.assertIsNone(refusal)
        h = request.header
        self.assertEqual((h.type, h.session, h.seq, h.ttl_s, h.t_s, h.frames), ("execute", "s1", 3, 0.5, 12.0, 2))
        self.assertEqual(len(request.frames[1]), 10)

    def test_malformed_headers_are_bad_messages(self):
        self.assertRefused(p.parse_request([])[1], p.BAD_MESSAGE, "empty")
        self.assertRefused(self.parse(b"\xff\xfe garbage")[1], p.BAD_MESSAGE, "not valid JSON")
        self.assertRefused(self.parse(b"[1, 2]")[1], p.BAD_MESSAGE, "JSON object")
        self.assertRefused(self.parse(header(type="dance"))[1], p.BAD_MESSAGE, "unknown type 'dance'")
        self.assertRefused(self.parse(header(seq="1"))[1], p.BAD_MESSAGE, "seq: must be an integer")
        self.assertRefused(self.parse(header(seq=-1))[1], p.BAD_MESSAGE, "seq: must be >= 0")
        self.assertRefused(self.parse(header(session=5))[1], p.BAD_MESSAGE, "session")
        self.assertRefused(self.parse(header(session=""))[1], p.BAD_MESSAGE, "non-empty string")
        self.assertRefused(self.parse(header(ttl_s=-1))[1], p.BAD_MESSAGE, "ttl_s: must be > 0")
        self.assertRefused(self.parse(header(t="now"))[1], p.BAD_MESSAGE, "t: must be a number")

    def test_booleans_are_not_numbers(self):
        # Python's bool is an int; JSON's true is not a number.
        self.assertRefused(self.parse(header(seq=True))[1], p.BAD_MESSAGE, "seq: must be an integer")
        self.assertRefused(self.parse(header(v=True))[1], p.BAD_MESSAGE, "v: must be an integer")
        self.assertRefused(self.parse(header(ttl_s=True))[1], p.BAD_MESSAGE, "ttl_s: must be a number")
        self.assertRefused(self.parse(header(frames=False))[1], p.BAD_MESSAGE, "frames: must be an integer")

    def test_numbers_beyond_double_and_non_json_literals(self):
        for text in (b'{"v": 1, "session": "s", "seq": 1, "type": "stop", "ttl_s": 1e400}',
                     b'{"v": 1, "session": "s", "seq": 1, "type": "stop", "ttl_s": -1e400}',
                     b'{"v": 1, "session": "s", "seq": 1, "type": "stop", "ttl_s": NaN}',
                     b'{"v": 1, "session": "s", "seq": 1, "type": "stop", "t": Infinity}',
                     b'{"v": 1, "session": "s", "seq": 1' + b"0" * 400 + b', "type": "stop"}'):
            self.assertRefused(self.parse(text)[1], p.BAD_MESSAGE, "not valid JSON")
        # Beyond 64 bits but within double: a number, and not an integer.
        big = b'{"v": 1, "session": "s", "seq": 1' + b"0" * 300 + b', "type": "stop"}'
        self.assertRefused(self.parse(big)[1], p.BAD_MESSAGE, "seq: must be an integer")
        self.assertRefused(self.parse(header(seq=2 ** 63))[1], p.BAD_MESSAGE, "seq: must be below 2^63")

    def test_text_that_is_not_unicode_or_too_deep(self):
        self.assertRefused(self.parse(b'{"v": 1, "session": "\\ud800", "seq": 1, "type": "stop"}')[1],
                           p.BAD_MESSAGE, "not valid JSON")
        self.assertRefused(self.parse(b'{"v": 1, "session": "\xc3\x28", "seq": 1, "type": "stop"}')[1],
                           p.BAD_MESSAGE, "not valid JSON")
        self.assertRefused(self.parse(b"[" * 100000)[1], p.BAD_MESSAGE, "not valid JSON")
        request, refusal = self.parse('{"v": 1, "session": "café", "seq": 1, "type": "stop"}'.encode())
        self.assertIsNone(refusal)
        self.assertEqual(request.header.session, "café")

    def test_another_version_is_refused_as_such(self):
        self.assertRefused(self.parse(header(v=2, type="hello"))[1], p.BAD_VERSION, "v: 2, this robot speaks version 1")
        self.assertRefused(self.parse(b'{"session": "s", "seq": 1, "type": "hello"}')[1], p.BAD_MESSAGE, "v: missing")

    def test_frames_must_be_the_ones_the_header_lists(self):
        self.assertRefused(self.parse(header(frames=2), b"a")[1], p.BAD_MESSAGE,
                           "frames: the header lists 2 binary frames, the message has 1")
        self.assertRefused(self.parse(header(), b"stray")[1], p.BAD_MESSAGE, "lists 0")
        self.assertRefused(self.parse(header(frames=100000))[1], p.BAD_MESSAGE, "frames: must be in 0..4096")
        self.assertRefused(p.parse_request([header()] * (p.MAX_FRAMES + 2))[1], p.BAD_MESSAGE, "too many frames")

    def test_oversized_parts_are_refused_before_parsing(self):
        self.assertRefused(self.parse(header(pad="x" * p.MAX_HEADER_BYTES))[1], p.BAD_MESSAGE,
                           "above the limit of 1048576")
        big = memoryview(bytearray(p.MAX_FRAME_BYTES + 1))
        self.assertRefused(self.parse(header(frames=1), big)[1], p.BAD_MESSAGE, "frame 1: 67108865 bytes")

    def test_the_seq_of_a_refused_header(self):
        self.assertEqual(p.seq_of(header(seq=7, type="dance")), 7)
        self.assertEqual(p.seq_of(b"garbage"), -1)
        self.assertEqual(p.seq_of(header(seq=True)), -1)
        self.assertEqual(p.seq_of(header(pad="x" * p.MAX_HEADER_BYTES, seq=7)), -1)

    def test_replies(self):
        self.assertEqual(p.reply_ok(4, {"accepted": True}), {"v": 1, "seq": 4, "ok": True, "accepted": True})
        refused = p.reply_refused(4, p.Refusal(p.BUSY, "a trajectory is running"))
        self.assertEqual(refused["error"], {"code": "busy", "message": "a trajectory is running"})
        self.assertFalse(refused["ok"])
        with self.assertRaises(ValueError):
            p.encode({"t": math.nan})


class SessionGateTest(unittest.TestCase, Refuses):
    def test_order_freshness_and_sessions(self):
        gate = p.SessionGate()
        h = p.Header(1, "a", 1, "heartbeat")
        self.assertRefused(gate.admit(h, 0.0), p.NO_SESSION, "send hello first")
        h.type = "hello"
        self.assertIsNone(gate.admit(h, 0.0))
        h.type = "heartbeat"
        self.assertRefused(gate.admit(h, 0.0), p.STALE_SEQ, "seq 1 is not above the last, 1")
        h.seq = 2
        self.assertIsNone(gate.admit(h, 0.0))
        h.seq, h.t_s, h.ttl_s = 3, 10.0, 0.2
        self.assertRefused(gate.admit(h, 10.5), p.EXPIRED, "sent at t 10.000 s with ttl 0.200 s, received at 10.500 s")
        self.assertEqual(gate.last_seq, 2)  # a refused request changes nothing
        self.assertIsNone(gate.admit(h, 10.1))
        h.session, h.seq = "b", 4
        self.assertRefused(gate.admit(h, 10.1), p.NO_SESSION, "session 'b' is not the open one")
        h.type, h.seq = "hello", 0  # a new hello opens a new session with its own order
        self.assertIsNone(gate.admit(h, 10.1))
        self.assertEqual((gate.session, gate.last_seq), ("b", 0))
        gate.close()
        self.assertRefused(gate.admit(p.Header(1, "b", 5, "heartbeat"), 11.0), p.NO_SESSION, "send hello first")

    def test_an_expired_hello_opens_nothing(self):
        gate = p.SessionGate()
        self.assertRefused(gate.admit(p.Header(1, "a", 1, "hello", t_s=0.0, ttl_s=1.0), 5.0), p.EXPIRED, "ttl 1.000")
        self.assertFalse(gate.open)


class TrajectoryTest(unittest.TestCase, Refuses):
    def parse(self, j):
        return parse_trajectory(j, robot())

    def test_a_valid_trajectory(self):
        t, refusal = self.parse(trajectory(["joint_wrist_yaw", "joint_lift"], (0.0, [0.0, 0.5]), (1.0, [0.4, 0.55])))
        self.assertIsNone(refusal)
        self.assertEqual(t.index, [1, 0])
        self.assertEqual(t.duration_s, 1.0)
        self.assertEqual(t.points[1].q, [0.4, 0.55])

    def test_limits_are_refused_never_clipped(self):
        self.assertRefused(self.parse(trajectory(["joint_lift"], (0.0, [0.5]), (20.0, [1.2])))[1], p.OUT_OF_RANGE,
                           "points[1] joint_lift: 1.2 outside [0, 1.1]")
        self.assertRefused(self.parse(trajectory(["joint_lift"], (0.0, [-1e-8])))[1], p.OUT_OF_RANGE, "outside [0, 1.1]")
        self.assertIsNone(self.parse(trajectory(["joint_lift"], (0.0, [1.1 + 5e-10])))[1])  # the sender's rounding
        self.assertRefused(self.parse(trajectory(["joint_lift"], (0.0, [0.5]), (0.5, [0.6])))[1], p.TOO_FAST,
                           "points[1] joint_lift: 0.2 per s from the point before, above the maximum 0.1")
        self.assertIsNone(self.parse(trajectory(["joint_lift"], (0.0, [0.5]), (1.0, [0.6 + 1e-11])))[1])
        self.assertIsNone(self.parse(trajectory(["rotate_mobile_base"], (0.0, [1e6]), (1.0, [1e6 + 1])))[1])
        self.assertRefused(self.parse(trajectory(["gripper"], (0.0, [0.0]), (0.05, [1.0])))[1], p.TOO_FAST, "gripper")
        self.assertRefused(self.parse(trajectory(["gripper"], (0.0, [1.5])))[1], p.OUT_OF_RANGE, "gripper")

    def test_malformed_trajectories(self):
        cases = [
            ({"joints": "joint_lift", "points": []}, "trajectory.joints: must be a non-empty list"),
            (trajectory(["joint_arm"], (0.0, [0.5])), "this robot has no joint 'joint_arm'"),
            (trajectory(["joint_lift"], (1.0, [0.5]), (1.0, [0.5])), "trajectory.points[1].t: must be above"),
            (trajectory(["joint_lift"], (-1.0, [0.5])), "trajectory.points[0].t: must be finite and >= 0"),
            (trajectory(["joint_lift"], (0.0, [0.5, 0.1])), "trajectory.points[0].q: 2 positions for 1 joints"),
            (trajectory(["joint_lift", "joint_lift"], (0.0, [0.5, 0.5])), "'joint_lift' named twice"),
            (trajectory(["joint_lift"], (0.0, ["high"])), "every position must be a finite number"),
            (trajectory(["joint_lift"], (0.0, [True])), "every position must be a finite number"),
            (trajectory(["joint_lift"], (True, [0.5])), 'must be {"t": s, "q": [positions]}'),
            ({"joints": ["joint_lift"]}, "trajectory.points: missing"),
            ({"joints": ["joint_lift"], "points": []}, "trajectory.points: must be a non-empty list"),
            ([1], "trajectory: must be an object"),
        ]
        for j, message in cases:
            with self.subTest(message=message):
                self.assertRefused(self.parse(j)[1], p.BAD_MESSAGE, message)

    def test_the_start_must_be_where_the_robot_is(self):
        t, _ = self.parse(trajectory(["joint_lift", "gripper"], (0.0, [0.5, 1.0]), (2.0, [0.6, 1.0])))
        self.assertIsNone(check_start(t, [0.49, 0.0, 0.0, 0.0]))  # the gripper is not checked
        self.assertRefused(check_start(t, [0.525, 0.0, 0.0, 0.0]), p.BAD_START,
                           "points[0] joint_lift: 0.5, but the robot is at 0.525 (tolerance 0.02)")

    def test_positions_along_the_trajectory(self):
        t, _ = self.parse(trajectory(["joint_lift", "gripper"], (0.0, [0.5, 0.0]), (2.0, [0.6, 1.0]), (4.0, [0.4, 0.0])))
        hold = [9.0, 9.0, 9.0, 9.0]
        q = positions_at(t, 1.0, hold)
        self.assertAlmostEqual(q[0], 0.55)
        self.assertEqual(q[1:], [9.0, 9.0, 0.0])  # unnamed joints held; the gripper steps
        self.assertEqual(positions_at(t, 2.0, hold)[3], 1.0)
        self.assertAlmostEqual(positions_at(t, 3.0, hold)[0], 0.5)
        self.assertEqual(positions_at(t, 99.0, hold)[0], 0.4)


if __name__ == "__main__":
    unittest.main()
