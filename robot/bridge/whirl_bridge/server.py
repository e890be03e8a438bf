"""The robot side's loop (docs/robot-link.md, "What the robot side enforces"): a ROUTER for requests
and a PUB for the state stream in front of a Backend; every ~5 ms the robot moves on, the runstop
and the silence watchdog act and the state goes out (40 Hz on a fixed schedule, and at once when
the robot stops). What each request does is in handlers.py.
"""

from __future__ import annotations

import queue
import re
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence

import zmq

from . import curve
from .backend import Backend, BridgeError
from .handlers import RequestHandler
from .messages import START_TOLERANCE, RobotState
from .protocol import (DEFAULT_STATE_PORT, MAX_FRAME_BYTES, STATE_PERIOD_S, WATCHDOG_S, SessionGate,
                       encode)
from .recorder import EpisodeRecorder

LOOP_PERIOD_MS = 5
CONSOLE_COMMANDS = ("runstop", "release", "home")


@dataclass
class ServerOptions:
    """The command endpoint (port 0: a free one), the state stream's port on the same host (0: a
    free one), a keys folder (empty: no CURVE, loopback only) and the robot side's rules."""
    bind: str = "tcp://127.0.0.1:4710"
    state_port: int = DEFAULT_STATE_PORT
    keys: str = ""
    watchdog_s: float = WATCHDOG_S
    state_period_s: float = STATE_PERIOD_S
    start_tolerance: float = START_TOLERANCE
    frame_rate_hz: float = 2.0
    log: Callable[[str], None] = lambda line: None

    def validate(self) -> None:
        if not 0 <= self.state_port <= 65535:
            raise BridgeError("--state-port must be in 0..65535, not %d" % self.state_port)
        if not self.frame_rate_hz > 0:
            raise BridgeError("--frame-rate must be > 0, not %g" % self.frame_rate_hz)
        curve.check_bind_allowed(self.bind, self.keys)
        if self.keys:  # read now, before a backend starts the robot; the server reads them again
            curve.read_robot_secret(self.keys)
            curve.read_authorized_keys(self.keys)


def _zmq_endpoint(endpoint: str) -> str:
    """tcp://HOST:PORT with port 0 meaning any free one (ZeroMQ's `*`)."""
    return re.sub(r"^(tcp://.+):0$", r"\1:*", endpoint)


def _host_of(endpoint: str) -> str:
    colon = endpoint.rfind(":")
    if not endpoint.startswith("tcp://") or colon < 6:
        raise BridgeError("bind %s: not tcp://HOST:PORT" % endpoint)
    return endpoint[:colon]


class RobotServer:
    """Binds both sockets in its constructor (BridgeError naming the endpoint or keys file at
    fault), then serves in run() until `quit` is set."""

    def __init__(self, backend: Backend, options: ServerOptions) -> None:
        options.validate()
        self.backend = backend
        self.options = options
        self.description = backend.describe()
        self.gate = SessionGate()
        self.recorder = EpisodeRecorder(options.frame_rate_hz)
        self.episode_seq = -1
        self.last_heard_s = 0.0
        self._next_state_s = 0.0
        self._was_moving = False
        self._start = time.monotonic()
        self._commands: "queue.SimpleQueue[str]" = queue.SimpleQueue()
        self._context = zmq.Context()
        self._zap: Optional[curve.ZapHandler] = None
        try:
            self._bind()
        except BaseException:
            self._close_sockets()
            raise
        self.handler = RequestHandler(self)

    # ---- sockets --------------------------------------------------------------------------------

    def _bind(self) -> None:
        self.router = self._context.socket(zmq.ROUTER)
        self.pub = self._context.socket(zmq.PUB)
        for s in (self.router, self.pub):
            s.linger = 0
        # A frame above the limit closes its connection while ZeroMQ reads its size: never allocated.
        self.router.maxmsgsize = MAX_FRAME_BYTES
        self.router.router_mandatory = 0
        self._set_up_curve()
        self.command_endpoint = self._bind_one(self.router, _zmq_endpoint(self.options.bind), self.options.bind)
        host = _host_of(self.command_endpoint)
        port = "*" if self.options.state_port == 0 else str(self.options.state_port)
        state = self._bind_one(self.pub, host + ":" + port, host + ":" + port + " (the state stream)")
        self.state_port = int(state.rsplit(":", 1)[1])

    @staticmethod
    def _bind_one(sock: zmq.Socket, endpoint: str, what: str) -> str:
        try:
            sock.bind(endpoint)
        except zmq.ZMQError as e:
            raise BridgeError("bind %s: %s" % (what, e)) from e
        return sock.last_endpoint.decode()

    def _set_up_curve(self) -> None:
        if not self.options.keys:
            self.log("no keys: accepting any client on loopback only (%s)" % self.options.bind)
            return
        secret = curve.read_robot_secret(self.options.keys)
        authorized = curve.read_authorized_keys(self.options.keys)
        self._zap = curve.ZapHandler(self._context, authorized, self.log)
        for s in (self.router, self.pub):
            curve.make_curve_server(s, secret)
        self.log("CURVE on: %d client key(s) from %s/authorized_clients" % (len(authorized), self.options.keys))

    def _close_sockets(self) -> None:
        for name in ("router", "pub"):
            if hasattr(self, name):
                getattr(self, name).close(0)
        if self._zap is not None:
            self._zap.close()
        self._context.term()

    # ---- what the handlers use ------------------------------------------------------------------

    def now(self) -> float:
        """The robot's clock: seconds since the server started (monotonic)."""
        return time.monotonic() - self._start

    def log(self, line: str) -> None:
        self.options.log(line)

    def reply(self, identity: bytes, message: Dict[str, Any], frames: Sequence[bytes] = ()) -> None:
        """Exactly one reply per request; a full or gone peer drops it (never blocks the loop)."""
        if frames:
            message = dict(message, frames=len(frames))
        try:
            self.router.send_multipart([identity, encode(message)] + list(frames), zmq.NOBLOCK)
        except zmq.Again:
            self.log("reply to seq %s dropped: the client is not reading" % message.get("seq"))

    def halt(self, reason: str) -> None:
        """Every joint stops where it is; the episode ends stopped with `reason`."""
        self.backend.halt(reason)
        self.recorder.finish(self.now(), self.backend, reason)
        self.log("stopped: " + reason)

    # ---- the loop -------------------------------------------------------------------------------

    def submit(self, command: str) -> None:
        """A person at the robot (the console thread, a signal handler): runstop, release, home.
        Safe from any thread and from a signal handler; acted on in the loop's thread."""
        self._commands.put(command)

    def run(self, quit_event: threading.Event) -> None:
        """Serves until `quit_event` is set, then halts a moving robot and publishes a last state."""
        poller = zmq.Poller()
        poller.register(self.router, zmq.POLLIN)
        if self._zap is not None:
            poller.register(self._zap.socket, zmq.POLLIN)
        while not quit_event.is_set():
            events = dict(poller.poll(LOOP_PERIOD_MS))
            if self._zap is not None and self._zap.socket in events:
                self._zap.answer()
            if self.router in events:
                self.handler.receive()
            self._run_commands()
            self.tick()
        if self.backend.moving():
            self.halt("the server is shutting down")
        self.publish_state(self.now())

    def close(self) -> None:
        self._close_sockets()

    def tick(self) -> None:
        """One loop turn: the robot moves on, the runstop and the watchdog act, the episode
        records, the state goes out when due or at once when the robot has stopped."""
        now = self.now()
        self.backend.advance(now)
        if self.backend.moving():
            self._enforce(now)
        if self.recorder.recording:
            if self.backend.moving():
                self.recorder.record_due(now, self.backend)
            else:
                self._episode_ended(now)
        moving = self.backend.moving()
        stopped = self._was_moving and not moving
        self._was_moving = moving
        if now >= self._next_state_s or stopped:
            self.publish_state(now)
            # On a fixed schedule (no drift from the loop's turns); after a pause, from now.
            self._next_state_s = max(self._next_state_s + self.options.state_period_s, now)

    def _enforce(self, now: float) -> None:
        if self.backend.runstopped():
            self.halt("runstop: pressed on the robot")
        elif now - self.last_heard_s > self.options.watchdog_s:
            self.halt("watchdog: session '%s' silent for %.3f s while moving"
                      % (self.gate.session, now - self.last_heard_s))

    def _episode_ended(self, now: float) -> None:
        reason = self.backend.stop_reason()
        self.recorder.finish(now, self.backend, reason)
        self.log("episode %d: %s" % (self.episode_seq, "stopped: " + reason if reason else "done"))

    def publish_state(self, now: float) -> None:
        moving = self.backend.moving()
        e = self.recorder.episode
        mine = e is not None and self.episode_seq >= 0 and e.execute_seq == self.episode_seq
        state = RobotState(now, dict(zip(self.description.names(), self.backend.joints())), moving,
                           self.backend.homed(), self.backend.runstopped(),
                           e.stop_reason if mine and e.ended and e.stopped else None,
                           self.gate.last_seq, self.episode_seq, e.frames if mine else 0)
        try:
            self.pub.send(encode(state.to_json()), zmq.NOBLOCK)
        except zmq.Again:
            pass  # a PUB never blocks; a slow subscriber loses states, never the robot's loop

    def _run_commands(self) -> None:
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            self._run_command(command)

    def _run_command(self, command: str) -> None:
        word, _, source = command.partition(" ")
        source = source or "console"
        try:
            if word == "runstop":
                self.backend.press_runstop()
                self.log("runstop pressed (%s)" % source)
            elif word == "release":
                self.backend.release_runstop()
                self.log("runstop released (%s)" % source)
            elif word == "home":
                self.backend.home()
                self.log("homed (%s)" % source)
        except BridgeError as e:
            self.log("%s (%s): %s" % (word, source, e))
