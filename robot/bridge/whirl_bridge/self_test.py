"""`whirl-bridge --self-test`: the bridge's server in this process on loopback (free ports), a
client of its own, and the robot's joints and watchdog checked over the link.

Each joint but the gripper moves 1 cm (revolute joints 2 degrees) and back, each way in 1 s
(0.01 m/s, 2 degrees/s: slow, and stretch_body needs waypoints more than 0.8 s apart), and the
readings on the state stream are compared with the commands. Then the lift starts a slow move and
the client goes silent: the watchdog must stop the robot within 0.6 s of its last message; the
lift then goes back. Every check prints its figure; any failure makes the exit code 1. On the
real robot it refuses to start when the robot is not homed or its runstop is pressed.
"""

from __future__ import annotations

import math
import os
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

from .backend import Backend
from .link_client import LinkClient, LinkError
from .messages import GRIPPER_JOINT, JointLimits, RobotDescription
from .server import RobotServer, ServerOptions

STEP = {"m": 0.01, "rad": math.radians(2.0)}
LEG_S = 1.0
# How far a reading may be from the command: steppers and servos track within a millimetre or a
# tenth of a degree; the base's odometry less well; the state stream samples every 25 ms.
TOLERANCE = {"m": 0.003, "rad": math.radians(0.5)}
BASE_TOLERANCE = {"translate_mobile_base": 0.005, "rotate_mobile_base": math.radians(1.0)}
# The joints not commanded to move must stay put (m or rad).
OTHERS_TOLERANCE = 0.006
WATCHDOG_LIMIT_S = 0.6
HEARTBEAT_S = 0.05
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@dataclass
class Check:
    name: str
    ok: bool
    figure: str


def _tolerance(joint: JointLimits) -> float:
    return BASE_TOLERANCE.get(joint.name, TOLERANCE[joint.unit])


def _show(value: float, unit: str) -> str:
    return "%+.2f mm" % (value * 1000) if unit == "m" else "%+.3f deg" % math.degrees(value)


def _direction(joint: JointLimits, q0: float, step: float) -> float:
    """+step, or -step when +step would leave the joint's range."""
    return step if joint.upper is None or q0 + step <= joint.upper else -step


def _moves(names: List[str], q0: Dict[str, float], joint: str, legs: List[Tuple[float, float]]) -> Dict[str, Any]:
    """A trajectory of every joint held at q0 but `joint`, offset by each (t, offset) of `legs`."""
    points = []
    for t, offset in legs:
        q = [q0[n] + (offset if n == joint else 0.0) for n in names]
        points.append({"t": t, "q": q})
    return {"joints": names, "points": points}


class SelfTest:
    """The checks, in order, over one client session."""

    def __init__(self, client: LinkClient, robot: RobotDescription) -> None:
        self.client = client
        self.robot = robot
        self.names = robot.names()

    def _follow(self, seq: int, timeout_s: float) -> List[Dict[str, Any]]:
        """Heartbeats until episode `seq` has stopped; its states, the last one stopped."""
        sent = time.monotonic()
        deadline = sent + timeout_s
        while time.monotonic() < deadline:
            states = [s for _, s in self.client.states_after(sent) if s["episode_seq"] == seq]
            if states and not states[-1]["moving"]:
                return states
            self.client.answer("heartbeat")
            time.sleep(HEARTBEAT_S)
        raise LinkError("episode %d still moving after %.0f s" % (seq, timeout_s))

    def there_and_back(self, joint: JointLimits) -> Tuple[Check, int]:
        q0 = self.client.latest()["joints"]
        d = _direction(joint, q0[joint.name], STEP[joint.unit])
        trajectory = _moves(self.names, q0, joint.name, [(0.0, 0.0), (LEG_S, d), (2 * LEG_S, 0.0)])
        seq = self.client.answer("execute", trajectory=trajectory)["seq"]
        states = self._follow(seq, 2 * LEG_S + 10)
        offsets = [s["joints"][joint.name] - q0[joint.name] for s in states]
        peak = max(offsets, key=lambda v: v * math.copysign(1.0, d))
        final = states[-1]
        end = offsets[-1]
        others = max(abs(final["joints"][n] - q0[n]) for n in self.names if n not in (joint.name, GRIPPER_JOINT))
        tol = _tolerance(joint)
        ok = abs(peak - d) <= tol and abs(end) <= tol and others <= OTHERS_TOLERANCE and final["stop_reason"] is None
        stopped = "" if final["stop_reason"] is None else "; stopped: " + final["stop_reason"]
        figure = "%s and back: peak %s, end %s, other joints within %.4f (tolerance %s%s)" % (
            _show(d, joint.unit), _show(peak, joint.unit), _show(end, joint.unit), others,
            _show(tol, joint.unit).lstrip("+"), stopped)
        return Check(joint.name, ok, figure), seq

    def frames(self, seq: int) -> Check:
        reply, frames = self.client.request("result", timeout_s=30, execute_seq=seq)
        n = len(reply.get("t", []))
        ok = bool(reply.get("ok")) and reply.get("complete") is True and n >= 2 and len(frames) == 2 * n \
            and frames[0].startswith(PNG_SIGNATURE)
        return Check("frames", ok, "episode %d: %d frames recorded (colour %d bytes, depth %d bytes)"
                     % (seq, n, len(frames[0]) if frames else 0, len(frames[1]) if len(frames) > 1 else 0))

    def watchdog(self, joint: JointLimits) -> Tuple[Check, Dict[str, float]]:
        """The client goes silent 0.5 s into a 4 s move: stopped within WATCHDOG_LIMIT_S of its last message."""
        q0 = self.client.latest()["joints"]
        d = _direction(joint, q0[joint.name], STEP[joint.unit])
        trajectory = _moves(self.names, q0, joint.name, [(0.0, 0.0), (4.0, d)])
        self.client.answer("execute", trajectory=trajectory)
        until = time.monotonic() + 0.5
        while time.monotonic() < until:
            self.client.answer("heartbeat")
            last = time.monotonic()
            time.sleep(HEARTBEAT_S)
        deadline = last + 3.0
        while time.monotonic() < deadline:
            stopped = [(t, s) for t, s in self.client.states_after(last) if not s["moving"]]
            if stopped:
                latency, reason = stopped[0][0] - last, stopped[0][1]["stop_reason"] or ""
                ok = latency <= WATCHDOG_LIMIT_S and "watchdog" in reason
                return Check("watchdog", ok, "silent 0.5 s into a move of %s: stopped %.3f s after the last message "
                             "(limit %.1f s): %s" % (joint.name, latency, WATCHDOG_LIMIT_S, reason)), q0
            time.sleep(0.005)
        return Check("watchdog", False, "still moving 3 s after the last message"), q0

    def back_to(self, joint: JointLimits, q0: Dict[str, float]) -> Check:
        """From where the watchdog stopped it, the joint back to where it started."""
        now = self.client.latest()["joints"]
        offset = q0[joint.name] - now[joint.name]
        trajectory = _moves(self.names, now, joint.name, [(0.0, 0.0), (2 * LEG_S, offset)])
        seq = self.client.answer("execute", trajectory=trajectory)["seq"]
        end = self._follow(seq, 2 * LEG_S + 10)[-1]["joints"][joint.name] - q0[joint.name]
        tol = _tolerance(joint)
        return Check(joint.name + " back", abs(end) <= tol, "back by %s: %s from the start (tolerance %s)"
                     % (_show(offset, joint.unit), _show(end, joint.unit), _show(tol, joint.unit).lstrip("+")))

    def run(self, report: Callable[[Check], None]) -> List[Check]:
        checks: List[Check] = []
        last_seq = -1
        for joint in self.robot.joints:
            if joint.name != GRIPPER_JOINT:
                check, last_seq = self.there_and_back(joint)
                checks.append(check)
                report(check)
        if last_seq >= 0:
            checks.append(self.frames(last_seq))
            report(checks[-1])
        prismatic = [j for j in self.robot.joints if j.name == "joint_lift"] or [j for j in self.robot.joints if j.unit]
        for check in self._watchdog_and_back(prismatic[0]):
            checks.append(check)
            report(check)
        return checks

    def _watchdog_and_back(self, joint: JointLimits) -> List[Check]:
        check, q0 = self.watchdog(joint)
        return [check, self.back_to(joint, q0)]


def _refusal_to_start(hello: Dict[str, Any]) -> Optional[str]:
    if not hello.get("homed"):
        return "the robot is not homed: home it on the robot (stretch_robot_home.py) first"
    if hello.get("runstopped"):
        return "the runstop is pressed: release it on the robot first"
    return None


def run_self_test(backend: Backend, print_line: Callable[[str], None] = print) -> int:
    """0 when every check passed, 1 when one failed, 2 when the robot may not move now."""
    server = RobotServer(backend, ServerOptions(bind="tcp://127.0.0.1:0", state_port=0))
    quit_event = threading.Event()
    thread = threading.Thread(target=server.run, args=(quit_event,), name="bridge server")
    thread.start()
    client = LinkClient(server.command_endpoint, server.command_endpoint.rsplit(":", 1)[0] + ":%d" % server.state_port,
                        "self-test-%d" % os.getpid())
    try:
        return _run_checks(client, server.description, print_line)
    except LinkError as e:
        print_line("FAIL self-test: %s" % e)
        return 1
    finally:
        client.close()
        quit_event.set()
        thread.join()
        server.close()


def _run_checks(client: LinkClient, robot: RobotDescription, print_line: Callable[[str], None]) -> int:
    hello = client.answer("hello")
    refusal = _refusal_to_start(hello)
    if refusal:
        print_line("self-test refused: " + refusal)
        return 2
    started = time.monotonic()
    def report(c: Check) -> None:
        print_line("%s %s: %s" % ("ok  " if c.ok else "FAIL", c.name, c.figure))

    checks = SelfTest(client, robot).run(report)
    client.answer("bye")
    failed = [c for c in checks if not c.ok]
    print_line("self-test: %s (%.1f s)" % ("%d of %d checks failed" % (len(failed), len(checks)) if failed
                                           else "all %d checks passed" % len(checks), time.monotonic() - started))
    return 1 if failed else 0
