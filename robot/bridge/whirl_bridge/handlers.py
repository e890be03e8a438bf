"""What the robot side does with each request (docs/robot-link.md, "Requests"): read it within the
size limits, admit it through the session gate, act, and send exactly one reply — as the C++
robot side's link/src/server_requests.cc.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple

import zmq

from .messages import check_start, parse_trajectory
from .protocol import (BUSY, MAX_FRAMES, MAX_REQUEST_BYTES, NOT_HOMED, RUNSTOPPED, Refusal,
                       Request, bad, is_integer, parse_request, reply_ok, reply_refused, seq_of)

if TYPE_CHECKING:
    from .server import RobotServer


class RequestHandler:
    """The requests of one server; every method runs in the server's loop."""

    def __init__(self, server: "RobotServer") -> None:
        self.s = server

    # ---- reading and admitting ------------------------------------------------------------------

    def _read_message(self) -> Tuple[List[Any], bool]:
        """The parts of one message (identity first) and whether some were dropped: frames beyond
        the limits are read and dropped, never kept."""
        parts: List[Any] = []
        size = 0
        dropped = False
        while True:
            try:
                frame = self.s.router.recv(zmq.NOBLOCK, copy=False)
            except zmq.Again:
                break
            size += len(frame.buffer)
            if len(parts) > MAX_FRAMES + 1 or size > MAX_REQUEST_BYTES:
                dropped = True
            else:
                parts.append(frame)
            if not frame.more:
                break
        return parts, dropped

    def receive(self) -> None:
        """One request from the ROUTER, answered."""
        parts, dropped = self._read_message()
        if not parts:
            return
        identity = parts[0].bytes
        if dropped or len(parts) < 2:
            self.refuse(identity, -1, None, bad("message too large (frames or bytes)" if dropped else "empty message"))
            return
        body = [p.buffer for p in parts[1:]]  # nothing copied before the sizes are checked
        request, refusal = parse_request(body)
        if refusal:
            self.refuse(identity, seq_of(body[0]), None, refusal)
            return
        if self._admit(identity, request):
            self.handle(identity, request)

    def _admit(self, identity: bytes, request: Request) -> bool:
        s, h = self.s, request.header
        previous = s.gate.session if s.gate.open else ""
        refusal = s.gate.admit(h, s.now())
        if refusal:
            self.refuse(identity, h.seq, h.type, refusal)
            return False
        if s.gate.session != previous:
            if s.backend.moving():
                s.halt("a new session '%s' opened while '%s' was moving" % (s.gate.session, previous))
            s.episode_seq = -1
            s.log("session '%s' opened" % s.gate.session)
        s.last_heard_s = s.now()
        return True

    def refuse(self, identity: bytes, seq: int, kind: Optional[str], refusal: Refusal) -> None:
        self.s.log("refused seq %d%s: %s: %s" % (seq, " (%s)" % kind if kind else "", refusal.code, refusal.message))
        self.s.reply(identity, reply_refused(seq, refusal))

    # ---- acting ---------------------------------------------------------------------------------

    def handle(self, identity: bytes, request: Request) -> None:
        s, h = self.s, request.header
        if h.type == "hello":
            s.reply(identity, reply_ok(h.seq, self.hello()))
        elif h.type == "heartbeat":
            s.reply(identity, reply_ok(h.seq, {"t": s.now()}))
        elif h.type == "execute":
            refusal = self.execute(request)
            if refusal:
                self.refuse(identity, h.seq, h.type, refusal)
            else:
                s.reply(identity, reply_ok(h.seq, {"accepted": True}))
        elif h.type == "result":
            self.result(identity, request)
        elif h.type == "capture":
            self.capture(identity, request)
        elif h.type == "stop":
            moving = s.backend.moving()
            if moving:
                s.halt("stop: requested by session '%s'" % s.gate.session)
            s.reply(identity, reply_ok(h.seq, {"was_moving": moving}))
        elif h.type == "bye":
            if s.backend.moving():
                s.halt("bye: session '%s' closed while moving" % s.gate.session)
            s.log("session '%s' closed" % s.gate.session)
            s.gate.close()
            s.reply(identity, reply_ok(h.seq))

    def hello(self) -> Dict[str, Any]:
        s = self.s
        # camera: what `capture` returns; episode_camera: the frames of `result` (smaller with
        # --episode-scale below 1).
        reply = {"robot": s.description.to_json(), "camera": s.description.camera,
                 "episode_camera": s.description.episodes_camera(),
                 "homed": s.backend.homed(), "runstopped": s.backend.runstopped(),
                 "state_port": s.state_port, "t": s.now()}
        reply.update(s.backend.hello_extra())
        return reply

    def execute(self, request: Request) -> Optional[Refusal]:
        """The robot's state first (homed, runstop, busy), then the trajectory's checks, the start,
        the backend's own checks; only then does the robot move."""
        s = self.s
        if not s.backend.homed():
            return Refusal(NOT_HOMED, "the robot is not homed: home it on the robot first")
        if s.backend.runstopped():
            return Refusal(RUNSTOPPED, "the runstop is pressed: release it on the robot (never over the link)")
        if s.backend.moving():
            return Refusal(BUSY, "episode %d is still running" % s.episode_seq)
        fields = request.header.fields
        if "trajectory" not in fields:
            return bad("trajectory: missing")
        trajectory, refusal = parse_trajectory(fields["trajectory"], s.description)
        refusal = refusal or check_start(trajectory, s.backend.joints(), s.options.start_tolerance)
        refusal = refusal or s.backend.accept(trajectory)
        if refusal:
            return refusal
        s.backend.begin(trajectory)
        s.episode_seq = request.header.seq
        s.last_heard_s = s.now()
        s.recorder.start(s.episode_seq, s.now(), s.backend)
        s.log("episode %d: %d points, %.1f s" % (s.episode_seq, len(trajectory.points), trajectory.duration_s))
        return None

    def _frames_from(self, fields: Dict[str, Any], n: int) -> Tuple[int, Optional[Refusal]]:
        if "from_frame" not in fields:
            return 0, None
        f = fields["from_frame"]
        if not is_integer(f) or not 0 <= f <= n:
            return 0, bad("from_frame: must be a whole number in 0..%d" % n)
        return f, None

    def result(self, identity: bytes, request: Request) -> None:
        """The episode's frames from `from_frame` on: those recorded so far while it runs (with
        "partial": true; without it a running episode is busy), all that remain once it has ended."""
        s, h = self.s, request.header
        f = h.fields
        moving = s.backend.moving()
        if moving and f.get("partial") is not True:
            self.refuse(identity, h.seq, h.type, Refusal(BUSY, "episode %d is still running" % s.episode_seq))
            return
        want = f["execute_seq"] if is_integer(f.get("execute_seq")) else s.episode_seq
        e = s.recorder.episode
        if e is None or s.episode_seq < 0 or e.execute_seq != want:
            self.refuse(identity, h.seq, h.type, bad("no episode with execute_seq %d in this session" % want))
            return
        start, refusal = self._frames_from(f, e.frames)
        if refusal:
            self.refuse(identity, h.seq, h.type, refusal)
            return
        reply = reply_ok(h.seq, {"execute_seq": e.execute_seq, "complete": not moving, "from_frame": start,
                                 "joints": s.description.names(), "t": e.t_s[start:], "q": e.q[start:],
                                 "frame_layout": "colour_png,depth_png per frame"})
        if not moving:
            reply["stopped"] = e.stopped
            reply["stop_reason"] = e.stop_reason if e.stopped else None
        frames: List[bytes] = []
        for i in range(start, e.frames):
            frames += [e.colour_png[i], e.depth_png[i]]
        s.reply(identity, reply, frames)

    def capture(self, identity: bytes, request: Request) -> None:
        s = self.s
        colour, depth = s.backend.capture_frame()
        s.reply(identity, reply_ok(request.header.seq, {"joints": s.description.names(), "q": s.backend.joints(),
                                                        "t": s.now(), "frame_layout": "colour_png,depth_png"}),
                [colour, depth])
