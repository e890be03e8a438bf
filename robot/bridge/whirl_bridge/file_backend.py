"""The Stretch's joints and camera played from files, for tests of the bridge without a robot
(`--backend files --urdf URDF --files DATASET_DIR`): the joints, limits and maximum speeds of the
URDF (as `whirl sim serve` describes them), the start posture and the frames of a calibration
dataset folder (`whirl calibrate synth --out DIR` makes one).

The joints move kinematically along a trajectory, linearly by the wall clock; a halted move stays
where it is, as a real robot does. A frame is the PNG bytes of the dataset's sample nearest to the
joints now. `contact` makes a guarded stop where a joint crosses a value, as a real robot's
contact threshold would.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from .backend import Backend, BridgeError
from .dataset import Sample, read_camera_yaml, read_samples
from .messages import (GRIPPER_JOINT, RobotDescription, Trajectory, gripper_limits, positions_at)
from .urdf import read_urdf_joints


@dataclass
class Contact:
    """A guarded stop where `joint` crosses `value` (m or rad)."""
    joint: str
    value: float


def parse_contact(text: str) -> Contact:
    """JOINT=VALUE, as --contact-at takes it."""
    joint, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not joint or not math.isfinite(number):
        raise BridgeError("--contact-at %s: must be JOINT=VALUE (e.g. joint_lift=0.7)" % text)
    return Contact(joint, number)


def _clamp(v: float, lower: Optional[float], upper: Optional[float]) -> float:
    return min(max(v, -math.inf if lower is None else lower), math.inf if upper is None else upper)


class FileBackend(Backend):
    """A robot played from a URDF and a calibration dataset folder."""

    def __init__(self, urdf: str, dataset: str, homed: bool = True, start_sample: int = 0,
                 contact: Optional[Contact] = None) -> None:
        joints = read_urdf_joints(urdf) + [gripper_limits()]
        self._samples = read_samples(dataset)
        if not 0 <= start_sample < len(self._samples):
            raise BridgeError("--start-sample %d: %s has samples 0..%d"
                              % (start_sample, dataset, len(self._samples) - 1))
        name = "whirl-bridge file backend (%s) playing %s" % (os.path.basename(urdf), dataset)
        self._description = RobotDescription(name, joints, read_camera_yaml(os.path.join(dataset, "camera.yaml")))
        self._contact_index = self._contact_joint(contact)
        self._contact = contact
        self._q = self._posture(self._samples[start_sample])
        self._homed = homed
        self._runstopped = False
        self._trajectory: Optional[Trajectory] = None
        self._begin_s: Optional[float] = None
        self._q_begin: List[float] = []
        self._stop_reason: Optional[str] = None
        self._frames: Dict[int, Tuple[bytes, bytes]] = {}

    def _contact_joint(self, contact: Optional[Contact]) -> int:
        if contact is None:
            return -1
        i = self._description.index(contact.joint)
        if i < 0 or contact.joint == GRIPPER_JOINT:
            raise BridgeError("--contact-at %s: not a joint of this robot (%s)"
                              % (contact.joint, ", ".join(self._description.names()[:-1])))
        return i

    def _posture(self, sample: Sample) -> List[float]:
        """The sample's joints (a joint it does not name at 0 within its limits); the gripper open."""
        return [0.0 if j.name == GRIPPER_JOINT else _clamp(sample.joints.get(j.name, 0.0), j.lower, j.upper)
                for j in self._description.joints]

    def describe(self) -> RobotDescription:
        return self._description

    def joints(self) -> List[float]:
        return list(self._q)

    def homed(self) -> bool:
        return self._homed

    def runstopped(self) -> bool:
        return self._runstopped

    def begin(self, trajectory: Trajectory) -> None:
        self._trajectory = trajectory
        self._begin_s = None  # the next advance() starts the clock
        self._q_begin = list(self._q)
        self._stop_reason = None

    def advance(self, now_s: float) -> None:
        if self._trajectory is None:
            return
        if self._begin_s is None:
            self._begin_s = now_s
        elapsed = now_s - self._begin_s
        q = positions_at(self._trajectory, elapsed, self._q_begin)
        if self._crossed_contact(q):
            return
        self._q = q
        if elapsed >= self._trajectory.duration_s:
            self._trajectory = None

    def _crossed_contact(self, q: List[float]) -> bool:
        """A guarded stop at the contact's value when this step crosses it."""
        i = self._contact_index
        if i < 0:
            return False
        at = self._contact.value
        before, after = self._q[i] - at, q[i] - at
        crossed = before != 0 and (after == 0 or (before < 0) != (after < 0))
        if not crossed:
            return False
        self._q = list(q)
        self._q[i] = at
        self._trajectory = None
        self._stop_reason = "guarded contact: %s at %.6g (--contact-at)" % (self._contact.joint, at)
        return True

    def moving(self) -> bool:
        return self._trajectory is not None

    def halt(self, reason: str) -> None:
        self._trajectory = None

    def stop_reason(self) -> Optional[str]:
        return self._stop_reason

    def capture_frame(self) -> Tuple[bytes, bytes]:
        return self._frame(self._nearest_sample())

    def _nearest_sample(self) -> int:
        names = self._description.names()

        def distance(s: Sample) -> float:
            return sum((s.joints.get(n, 0.0) - q) ** 2 for n, q in zip(names, self._q) if n != GRIPPER_JOINT)
        return min(range(len(self._samples)), key=lambda i: distance(self._samples[i]))

    def _frame(self, i: int) -> Tuple[bytes, bytes]:
        if i not in self._frames:
            s = self._samples[i]
            self._frames[i] = (_read_bytes(s.image_path), _read_bytes(s.depth_path) if s.depth_path else b"")
        return self._frames[i]

    def press_runstop(self) -> None:
        self._runstopped = True

    def release_runstop(self) -> None:
        self._runstopped = False

    def home(self) -> None:
        self._homed = True


def _read_bytes(path: str) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise BridgeError("%s: cannot be read: %s" % (path, e)) from e
