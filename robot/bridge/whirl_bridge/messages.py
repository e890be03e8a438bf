"""The protocol's typed payloads (docs/robot-link.md): the robot's description, an execute's
trajectory with the robot side's checks, and the state stream's message — the same rules and
messages as the C++ robot side (link/src/messages.cc, link/src/server_requests.cc).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

from .protocol import (BAD_START, OUT_OF_RANGE, TOO_FAST, Refusal, bad, is_number)

GRIPPER_JOINT = "gripper"
GRIPPER_MAX_SPEED = 10.0
# 1e-9 (m or rad) of slack for the sender's rounding, as the twin's screen allows; nothing more.
LIMIT_SLACK = 1e-9
# A relative tolerance for the rounding of the sender's timing.
SPEED_SLACK = 1e-9
# How far an execute's first point may be from the robot (m for prismatic, rad for revolute).
START_TOLERANCE = 0.02


@dataclass
class JointLimits:
    """A joint as the robot describes it: limits (m or rad; None when unbounded) and its maximum
    speed (m/s or rad/s). `unit` ("m", "rad", or "" for the gripper) is the bridge's own, not on
    the wire."""
    name: str
    lower: Optional[float]
    upper: Optional[float]
    max_speed: float
    unit: str = "rad"

    def to_json(self) -> Dict[str, Any]:
        return {"name": self.name, "lower": self.lower, "upper": self.upper, "max_speed": self.max_speed}


def gripper_limits() -> JointLimits:
    """The gripper on the wire: 0 open, 1 closed (a command; closed when >= 0.5), 10 per s."""
    return JointLimits(GRIPPER_JOINT, 0.0, 1.0, GRIPPER_MAX_SPEED, "")


@dataclass
class RobotDescription:
    """What the hello reply says about the robot: its joints (the gripper among them), the
    camera's camera_info fields (docs/file-formats.md, camera.yaml) and, when the robot records
    episodes smaller than it captures, the camera of the episodes' frames (None: `camera`)."""
    name: str
    joints: List[JointLimits]
    camera: Dict[str, Any] = field(default_factory=dict)
    episode_camera: Optional[Dict[str, Any]] = None

    def index(self, joint: str) -> int:
        """The joint's index, or -1."""
        for i, j in enumerate(self.joints):
            if j.name == joint:
                return i
        return -1

    def names(self) -> List[str]:
        return [j.name for j in self.joints]

    def episodes_camera(self) -> Dict[str, Any]:
        """The camera_info of the episodes' frames: episode_camera, else the camera's."""
        return self.camera if self.episode_camera is None else self.episode_camera

    def to_json(self) -> Dict[str, Any]:
        """As the C++ side's ToJson(RobotDescription): episode_camera only when it is set."""
        j = {"name": self.name, "joints": [j.to_json() for j in self.joints], "camera": self.camera}
        if self.episode_camera is not None:
            j["episode_camera"] = self.episode_camera
        return j


@dataclass
class Point:
    t_s: float
    q: List[float]


@dataclass
class Trajectory:
    """A checked trajectory: `joints` are the robot's (each once), `index[k]` is joints[k]'s index
    in the description, t from 0 strictly increasing, every point within the limits and every
    segment within the maximum speeds."""
    joints: List[str]
    index: List[int]
    points: List[Point]

    @property
    def duration_s(self) -> float:
        return self.points[-1].t_s


# ---- reading and checking a trajectory ---------------------------------------------------------

def _read_joints(names: Any, robot: RobotDescription) -> Tuple[Optional[List[int]], Optional[Refusal]]:
    if not isinstance(names, list) or not names:
        return None, bad("trajectory.joints: must be a non-empty list of joint names")
    index: List[int] = []
    for name in names:
        if not isinstance(name, str):
            return None, bad("trajectory.joints: every name must be a string")
        i = robot.index(name)
        if i < 0:
            return None, bad("trajectory.joints: this robot has no joint '%s'" % name)
        if i in index:
            return None, bad("trajectory.joints: '%s' named twice" % name)
        index.append(i)
    return index, None


def _read_point(p: Any, i: int, n_joints: int, t_before: Optional[float]) -> Tuple[Optional[Point], Optional[Refusal]]:
    where = "trajectory.points[%d]" % i
    if not isinstance(p, dict) or not is_number(p.get("t")) or not isinstance(p.get("q"), list):
        return None, bad(where + ': must be {"t": s, "q": [positions]}')
    t_s = float(p["t"])
    if not math.isfinite(t_s) or t_s < 0:
        return None, bad(where + ".t: must be finite and >= 0")
    if t_before is not None and not t_s > t_before:
        return None, bad(where + ".t: must be above the point before")
    q = p["q"]
    if len(q) != n_joints:
        return None, bad(where + ".q: %d positions for %d joints" % (len(q), n_joints))
    if not all(is_number(x) and math.isfinite(float(x)) for x in q):
        return None, bad(where + ".q: every position must be a finite number")
    return Point(t_s, [float(x) for x in q]), None


def _read_points(points: Any, n_joints: int) -> Tuple[Optional[List[Point]], Optional[Refusal]]:
    if not isinstance(points, list) or not points:
        return None, bad("trajectory.points: must be a non-empty list")
    out: List[Point] = []
    for i, p in enumerate(points):
        point, r = _read_point(p, i, n_joints, out[-1].t_s if out else None)
        if r:
            return None, r
        out.append(point)
    return out, None


def _outside(q: float, limits: JointLimits) -> bool:
    lower = -math.inf if limits.lower is None else limits.lower
    upper = math.inf if limits.upper is None else limits.upper
    return q < lower - LIMIT_SLACK or q > upper + LIMIT_SLACK


def _bound(v: Optional[float], unbounded: float) -> float:
    return unbounded if v is None else v


def check_limits(points: Sequence[Point], limits: Sequence[JointLimits]) -> Optional[Refusal]:
    """Each point within the joints' limits, each segment within their speeds (refused, never clipped)."""
    for i, point in enumerate(points):
        for k, lim in enumerate(limits):
            q = point.q[k]
            if _outside(q, lim):
                return Refusal(OUT_OF_RANGE, "points[%d] %s: %.6g outside [%.6g, %.6g]" % (
                    i, lim.name, q, _bound(lim.lower, -math.inf), _bound(lim.upper, math.inf)))
            if i == 0:
                continue
            speed = abs(q - points[i - 1].q[k]) / (point.t_s - points[i - 1].t_s)
            if speed > lim.max_speed * (1 + SPEED_SLACK):
                return Refusal(TOO_FAST, "points[%d] %s: %.6g per s from the point before, above the maximum %.6g"
                               % (i, lim.name, speed, lim.max_speed))
    return None


def parse_trajectory(j: Any, robot: RobotDescription) -> Tuple[Optional[Trajectory], Optional[Refusal]]:
    """Reads and checks a trajectory against the robot: bad_message for a malformed one or a joint
    the robot does not have, out_of_range for a point outside a joint's limits, too_fast for a
    segment above a joint's maximum speed, each naming the point and the joint."""
    if not isinstance(j, dict):
        return None, bad("trajectory: must be an object")
    index, r = _read_joints(j.get("joints"), robot)
    if r:
        return None, r
    if "points" not in j:
        return None, bad("trajectory.points: missing")
    points, r = _read_points(j["points"], len(index))
    if r:
        return None, r
    r = check_limits(points, [robot.joints[i] for i in index])
    if r:
        return None, r
    return Trajectory([robot.joints[i].name for i in index], index, points), None


def check_start(trajectory: Trajectory, q_now: Sequence[float],
                tolerance: float = START_TOLERANCE) -> Optional[Refusal]:
    """The first point must be where the robot is (the gripper is not checked): a robot never
    jumps to a start it was not at."""
    first = trajectory.points[0].q
    for k, name in enumerate(trajectory.joints):
        if name == GRIPPER_JOINT:
            continue
        at = q_now[trajectory.index[k]]
        if abs(first[k] - at) > tolerance:
            return Refusal(BAD_START, "points[0] %s: %.6g, but the robot is at %.6g (tolerance %.3g)"
                           % (name, first[k], at, tolerance))
    return None


def positions_at(trajectory: Trajectory, elapsed_s: float, q_hold: Sequence[float]) -> List[float]:
    """The trajectory's joints interpolated linearly at `elapsed_s` (the gripper steps: the value of
    the last point reached); joints it does not name keep `q_hold`."""
    points = trajectory.points
    i = 0
    while i + 1 < len(points) and points[i + 1].t_s <= elapsed_s:
        i += 1
    q = list(q_hold)
    if i + 1 >= len(points):
        f = 0.0
        a = b = points[-1].q
    else:
        f = min(max((elapsed_s - points[i].t_s) / (points[i + 1].t_s - points[i].t_s), 0.0), 1.0)
        a, b = points[i].q, points[i + 1].q
    for k, name in enumerate(trajectory.joints):
        q[trajectory.index[k]] = a[k] if name == GRIPPER_JOINT else a[k] + f * (b[k] - a[k])
    return q


# ---- the state stream -------------------------------------------------------------------------

@dataclass
class RobotState:
    """The state stream's message (docs/robot-link.md, "The state stream")."""
    t_s: float
    joints: Dict[str, float]
    moving: bool
    homed: bool
    runstopped: bool
    stop_reason: Optional[str]
    last_seq: int
    episode_seq: int
    frames: int

    def to_json(self) -> Dict[str, Any]:
        return {"type": "state", "t": self.t_s, "joints": self.joints, "moving": self.moving,
                "homed": self.homed, "runstopped": self.runstopped, "stop_reason": self.stop_reason,
                "last_seq": self.last_seq, "episode_seq": self.episode_seq, "frames": self.frames}
