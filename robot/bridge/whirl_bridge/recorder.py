"""The frames of an episode, recorded at a fixed rate while the robot executes a trajectory, as the
`result` request returns them (docs/robot-link.md, "Results, as the frames come"), at the size of
the hello's `episode_camera` (Backend.episode_frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

from .backend import Backend


@dataclass
class Episode:
    """An episode as the robot recorded it. Per frame: the time since the episode's start (the
    robot's clock), the joints (the description's order), colour PNG and depth PNG (b"": none)."""
    execute_seq: int
    t_s: List[float] = field(default_factory=list)
    q: List[List[float]] = field(default_factory=list)
    colour_png: List[bytes] = field(default_factory=list)
    depth_png: List[bytes] = field(default_factory=list)
    ended: bool = False
    stopped: bool = False
    stop_reason: Optional[str] = None

    @property
    def frames(self) -> int:
        return len(self.t_s)


class EpisodeRecorder:
    """Records a frame when an episode begins, then every 1 / frame_rate_hz on a fixed schedule,
    and a last one where the robot ended; keeps the last episode for `result`."""

    def __init__(self, frame_rate_hz: float) -> None:
        if not frame_rate_hz > 0:
            raise ValueError("frame rate must be > 0, not %r" % frame_rate_hz)
        self.period_s = 1.0 / frame_rate_hz
        self.episode: Optional[Episode] = None
        self._start_s = 0.0
        self._next_s = 0.0

    @property
    def recording(self) -> bool:
        return self.episode is not None and not self.episode.ended

    def start(self, execute_seq: int, now_s: float, backend: Backend) -> None:
        self.episode = Episode(execute_seq)
        self._start_s = now_s
        self._next_s = now_s
        self.record_due(now_s, backend)

    def record_due(self, now_s: float, backend: Backend) -> None:
        """The frame whose time has come, if any (one per call; after a pause, from now)."""
        if not self.recording or now_s < self._next_s:
            return
        self._record(now_s, backend)
        self._next_s = max(self._next_s + self.period_s, now_s)

    def finish(self, now_s: float, backend: Backend, stop_reason: Optional[str]) -> None:
        """The episode ends, stopped when `stop_reason` says why; the robot's last posture is its
        last frame (unless a frame was taken in the last millisecond)."""
        e = self.episode
        if e is None or e.ended:
            return
        if not e.t_s or now_s - self._start_s - e.t_s[-1] > 1e-3:
            self._record(now_s, backend)
        e.ended = True
        e.stopped = stop_reason is not None
        e.stop_reason = stop_reason

    def _record(self, now_s: float, backend: Backend) -> None:
        colour, depth = backend.episode_frame()
        e = self.episode
        e.t_s.append(now_s - self._start_s)
        e.q.append(backend.joints())
        e.colour_png.append(colour)
        e.depth_png.append(depth)
