"""The robot under the bridge's server: what a backend does, and nothing of the link's rules.

The server (server.py, handlers.py) enforces every rule of the robot side — the refusals, the
watchdog, `stop`, the runstop, homing — above the backend: a backend is only ever given a
trajectory the server checked (limits, speeds, the start). Every method is called from the
server's thread only; a person at the robot (the console, SIGUSR1) reaches it through the
server's queue, in the same thread.
"""

from __future__ import annotations

import abc
from typing import Any, Dict, List, Optional, Tuple

from .messages import RobotDescription, Trajectory
from .protocol import Refusal


class BridgeError(Exception):
    """Bad user input, a file or the hardware: the message names the file, field or device at
    fault. The command line prints it and exits 2."""


class Backend(abc.ABC):
    """A robot the server can drive: the real Stretch (stretch_backend.py) or a playback of its
    joints and camera from files (file_backend.py)."""

    @abc.abstractmethod
    def describe(self) -> RobotDescription:
        """The robot's name, its joints (the gripper last) with limits and maximum speeds, its
        camera's camera_info fields and, when episode_frame() is smaller than capture_frame(),
        the camera_info of its frames (episode_camera). Called once, when the server starts."""

    def hello_extra(self) -> Dict[str, Any]:
        """Fields a particular robot adds to the hello reply; a real robot none."""
        return {}

    @abc.abstractmethod
    def joints(self) -> List[float]:
        """The joints now, in describe()'s order (m or rad; the gripper 0 open, 1 closed)."""

    @abc.abstractmethod
    def homed(self) -> bool:
        ...

    @abc.abstractmethod
    def runstopped(self) -> bool:
        ...

    def accept(self, trajectory: Trajectory) -> Optional[Refusal]:
        """A robot's own checks of a trajectory the server's rules passed (what its controller
        cannot do); a refusal here is sent as the reply. Default: none."""
        return None

    @abc.abstractmethod
    def begin(self, trajectory: Trajectory) -> None:
        """Starts a checked trajectory from where the robot is. A start the hardware refuses ends
        the move at once, with stop_reason() saying why."""

    @abc.abstractmethod
    def advance(self, now_s: float) -> None:
        """Called every loop turn (about 5 ms) with the robot's clock (s since the server started)."""

    @abc.abstractmethod
    def moving(self) -> bool:
        ...

    @abc.abstractmethod
    def halt(self, reason: str) -> None:
        """Stops every joint where it is now (the base's velocity 0); `reason` is for the log."""

    @abc.abstractmethod
    def stop_reason(self) -> Optional[str]:
        """Why the last move ended before its end by itself (a guarded contact, the hardware
        refusing it), or None when it ran to its end or was halted."""

    @abc.abstractmethod
    def capture_frame(self) -> Tuple[bytes, bytes]:
        """One frame now: the colour image as PNG and the depth aligned to it as a 16-bit PNG in
        millimetres (b"": no depth), at the size of describe().camera."""

    def episode_frame(self) -> Tuple[bytes, bytes]:
        """One frame of an episode, as capture_frame() but at the size of describe()'s
        episode_camera when it has one. Default: capture_frame()."""
        return self.capture_frame()

    # A person at the robot (the console's runstop, release and home).
    @abc.abstractmethod
    def press_runstop(self) -> None:
        ...

    @abc.abstractmethod
    def release_runstop(self) -> None:
        ...

    @abc.abstractmethod
    def home(self) -> None:
        """Homes the robot (raises BridgeError when it cannot now, e.g. while moving)."""

    def close(self) -> None:
        """Releases the hardware; the server has halted any move before."""
