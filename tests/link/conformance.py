#!/usr/bin/env python3
"""Conformance of a robot side of the Stretch link (docs/robot-link.md): every refusal code is
produced by sending the offending message, and after each the robot side goes on serving the next
client; `stop`, the runstop and homing act as the protocol says; with CURVE keys a client with a
wrong key cannot make the robot move and the right key can.

Usage: conformance.py [--keygen 'whirl link keygen'] -- ROBOT_SIDE_COMMAND...
e.g.   conformance.py --keygen "build/apps/whirl link keygen" -- build/apps/whirl sim serve --task assets/tasks/drawer_a.yaml
"""

import argparse
import json
import os
import shlex
import signal
import socket
import subprocess
import sys
import tempfile
import time

import zmq
import zmq.auth

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from linkpeer import Client, RobotSide, StateWatch, lift_trajectory  # noqa: E402

CHECKS = []


def check(fn):
    CHECKS.append(fn)
    return fn


def refused(reply, code, contains=""):
    assert reply.get("ok") is False, "expected a refusal %s, got %s" % (code, reply)
    assert reply["error"]["code"] == code, "expected %s, got %s" % (code, reply["error"])
    assert contains in reply["error"]["message"], "'%s' not in %s" % (contains, reply["error"]["message"])


def serves_next_client(robot):
    """After anything, a new client can open a session and is answered."""
    c = Client(robot.endpoint)
    try:
        r = c.hello()
        assert r["ok"] and "robot" in r and "state_port" in r, r
        assert c.request("heartbeat")["ok"]
    finally:
        c.close()


def session(robot):
    c = Client(robot.endpoint)
    c.hello()
    return c


def current_state(robot, predicate=lambda s: True):
    w = StateWatch(robot.state_endpoint)
    try:
        found = w.wait(predicate, timeout_s=10)
        assert found, "no state message matching in 10 s"
        return found[1]
    finally:
        w.close()


@check
def garbage_bytes(robot):
    c = Client(robot.endpoint)
    r = c.send_parts([os.urandom(300)])
    assert r is not None, "no reply to garbage"
    refused(r[0], "bad_message")
    c.close()


@check
def garbage_on_the_tcp_port(robot):
    # Not ZeroMQ at all: the connection is dropped, the robot side goes on.
    host, port = robot.endpoint[len("tcp://"):].rsplit(":", 1)
    with socket.create_connection((host, int(port)), timeout=2) as s:
        s.sendall(os.urandom(4096))
        time.sleep(0.2)


@check
def truncated_multipart(robot):
    c = Client(robot.endpoint)
    c.hello()
    h = c.header("execute", frames=2)
    r = c.send_parts([json.dumps(h).encode(), b"only one frame"])
    refused(r[0], "bad_message", "frames")
    c.close()


@check
def wrong_json_types(robot):
    c = Client(robot.endpoint)
    for bad in ({"v": 1, "session": c.session, "seq": "7", "type": "hello"},
                {"v": "1", "session": c.session, "seq": 7, "type": "hello"},
                {"v": 1, "session": 5, "seq": 7, "type": "hello"},
                {"v": 1, "session": c.session, "seq": 7, "type": ["hello"]},
                [1, 2, 3]):
        r = c.send_parts([json.dumps(bad).encode()])
        refused(r[0], "bad_message")
    c.hello()
    refused(c.request("execute", trajectory={"joints": "joint_lift", "points": []}), "bad_message", "trajectory.joints")
    c.close()


@check
def unknown_type(robot):
    c = session(robot)
    refused(c.request("dance"), "bad_message", "unknown type")
    c.close()


@check
def wrong_version(robot):
    c = Client(robot.endpoint)
    h = c.header("hello")
    h["v"] = 2
    refused(c.send_parts([json.dumps(h).encode()])[0], "bad_version")
    c.close()


@check
def no_session(robot):
    c = Client(robot.endpoint)
    refused(c.request("heartbeat"), "no_session")
    c.close()


@check
def replayed_seq(robot):
    c = session(robot)
    assert c.request("heartbeat", seq=10)["ok"]
    refused(c.request("heartbeat", seq=10), "stale_seq")
    refused(c.request("heartbeat", seq=9), "stale_seq")
    assert c.request("heartbeat", seq=11)["ok"]
    c.close()


@check
def expired(robot):
    c = session(robot)
    refused(c.request("heartbeat", t=c.robot_now() - 5.0, ttl_s=0.5), "expired")
    assert c.request("heartbeat", t=c.robot_now(), ttl_s=0.5)["ok"]
    c.close()


@check
def header_over_the_limit(robot):
    c = session(robot)
    h = c.header("heartbeat", padding="x" * (1 << 20))
    refused(c.send_parts([json.dumps(h).encode()])[0], "bad_message", "above the limit")
    c.close()


@check
def frame_over_the_limit(robot):
    # Above 64 MiB: ZeroMQ drops the connection while reading the frame's size, before allocating.
    c = session(robot)
    h = c.header("heartbeat", frames=1)
    assert c.send_parts([json.dumps(h).encode(), b"\0" * ((64 << 20) + 1)], timeout_s=3) is None
    c.close()


def lift_refused(robot, code, lift_off_m=0.0, **lift):
    """An execute of the lift's trajectory (from `lift_off_m` beside where the robot is) is refused with `code`."""
    c = session(robot)
    hello = c.hello()
    state = current_state(robot)
    state["joints"]["joint_lift"] += lift_off_m
    refused(c.request("execute", trajectory=lift_trajectory(hello, state, **lift)), code, "joint_lift")
    c.close()


@check
def out_of_range_point(robot):
    lift_refused(robot, "out_of_range", rise_m=2.0, duration_s=30.0)


@check
def too_fast_segment(robot):
    lift_refused(robot, "too_fast", rise_m=0.1, duration_s=0.1)


@check
def bad_start(robot):
    lift_refused(robot, "bad_start", lift_off_m=-0.1)


def start_episode(robot, c, duration_s=6.0):
    hello = c.hello()
    state = current_state(robot, lambda s: not s["moving"])
    r = c.request("execute", trajectory=lift_trajectory(hello, state, duration_s=duration_s))
    assert r["ok"] and r["accepted"], r
    return r["seq"]


@check
def execute_while_moving(robot):
    c = session(robot)
    seq = start_episode(robot, c)
    refused(c.request("execute", trajectory=lift_trajectory(c.hello(), current_state(robot))), "busy")
    refused(c.request("result", execute_seq=seq), "busy")
    assert c.request("stop")["ok"]
    c.close()


@check
def stop_and_result(robot):
    c = session(robot)
    seq = start_episode(robot, c)
    w = StateWatch(robot.state_endpoint)
    assert w.wait(lambda s: s["moving"] and s["episode_seq"] == seq, 10), "never moving"
    time.sleep(0.3)
    sent = time.monotonic()
    r = c.request("stop")
    assert r["ok"] and r["was_moving"], r
    found = w.wait(lambda s: not s["moving"], 2.0, after=sent)
    w.close()
    assert found, "still moving 2 s after stop"
    assert "stop" in (found[1]["stop_reason"] or ""), found[1]
    res = c.send_parts([json.dumps(c.header("result", execute_seq=seq)).encode()], 10)
    header, frames = res
    assert header["ok"] and header["stopped"] and "stop" in header["stop_reason"], header
    assert len(frames) == 2 * len(header["t"]) == 2 * len(header["q"]), (len(frames), len(header["t"]))
    if frames:
        assert frames[0][:8] == b"\x89PNG\r\n\x1a\n", "colour is not PNG"
    c.close()


@check
def execute_while_runstopped(robot):
    robot.proc.send_signal(signal.SIGUSR1)  # the runstop button
    assert current_state(robot, lambda s: s["runstopped"]), "SIGUSR1 did not press the runstop"
    c = session(robot)
    hello = c.hello()
    assert hello["runstopped"] is True
    refused(c.request("execute", trajectory=lift_trajectory(hello, current_state(robot))), "runstopped")
    robot.console("release")  # cleared on the robot, never over the link
    current_state(robot, lambda s: not s["runstopped"])
    seq = start_episode(robot, c, duration_s=1.0)
    assert seq > 0
    c.request("stop")
    c.close()


@check
def runstop_while_moving(robot):
    c = session(robot)
    seq = start_episode(robot, c)
    w = StateWatch(robot.state_endpoint)
    assert w.wait(lambda s: s["moving"] and s["episode_seq"] == seq, 10)
    pressed = time.monotonic()
    robot.console("runstop")
    found = w.wait(lambda s: not s["moving"], 2.0, after=pressed)
    w.close()
    assert found and found[1]["runstopped"] and "runstop" in (found[1]["stop_reason"] or ""), found
    robot.console("release")
    current_state(robot, lambda s: not s["runstopped"])
    c.close()


CHECKS_UNHOMED = []


def unhomed_check(fn):
    CHECKS_UNHOMED.append(fn)
    return fn


@unhomed_check
def execute_before_homing(robot):
    c = session(robot)
    hello = c.hello()
    assert hello["homed"] is False, hello
    refused(c.request("execute", trajectory=lift_trajectory(hello, current_state(robot))), "not_homed")
    robot.console("home")
    current_state(robot, lambda s: s["homed"])
    seq = start_episode(robot, c, duration_s=1.0)
    assert seq > 0
    c.request("stop")
    c.close()


def curve_checks(argv, keygen):
    """A client with a wrong key gets no access (and the robot's log says so); the right key moves it."""
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(shlex.split(keygen) + ["--out", d], check=True, stdout=subprocess.DEVNULL)
        robot = RobotSide(argv, ["--keys", d])
        try:
            server_public, _ = zmq.auth.load_certificate(os.path.join(d, "robot.key"))
            public, secret = zmq.auth.load_certificate(os.path.join(d, "learner.key_secret"))
            wrong_public, wrong_secret = zmq.curve_keypair()
            w = StateWatch(robot.state_endpoint, keys=(public, secret, server_public))
            wrong = Client(robot.endpoint, keys=(wrong_public, wrong_secret, server_public))
            r = wrong.send_parts([json.dumps(wrong.header("hello")).encode()], timeout_s=2)
            assert r is None, "a client with an unknown key was answered: %s" % (r,)
            wrong.close()
            assert robot.log_has("refused access"), "the robot's log does not say who was refused"
            assert not w.wait(lambda s: s["moving"], 0.5), "moving after the wrong key"
            right = Client(robot.endpoint, keys=(public, secret, server_public))
            hello = right.hello()
            state = w.latest()
            r = right.request("execute", trajectory=lift_trajectory(hello, state, duration_s=2.0))
            assert r["ok"], r
            assert w.wait(lambda s: s["moving"], 10), "the right key could not make the robot move"
            right.request("stop")
            right.close()
            w.close()
        finally:
            code = robot.stop()
        assert code == 0, "robot side exited %s on SIGTERM" % code


def loopback_only_without_keys(argv):
    """Without keys the robot side refuses to bind anywhere but loopback, and says why."""
    p = subprocess.run(list(argv) + ["--bind", "tcp://0.0.0.0:0", "--state-port", "0"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    assert p.returncode != 0, "bound to 0.0.0.0 without keys:\n" + p.stdout
    assert "loopback only" in p.stdout, p.stdout


def run(name, fn, robot):
    started = time.monotonic()
    try:
        fn(robot)
        serves_next_client(robot)
    except Exception as e:  # report every check, then fail
        print("FAIL %s: %s: %s" % (name, type(e).__name__, e))
        return False
    print("ok   %s (%.2f s)" % (name, time.monotonic() - started))
    return True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keygen", help="command that makes a keys folder with --out DIR")
    ap.add_argument("robot", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    argv = a.robot[1:] if a.robot and a.robot[0] == "--" else a.robot
    failures = 0
    for extra, checks in (([], CHECKS), (["--unhomed"], CHECKS_UNHOMED)):
        robot = RobotSide(argv, extra)
        try:
            for fn in checks:
                failures += not run(fn.__name__, fn, robot)
        finally:
            code = robot.stop()
        if code != 0:
            print("FAIL the robot side exited %s on SIGTERM (want 0)" % code)
            failures += 1
    try:
        loopback_only_without_keys(argv)
        print("ok   loopback_only_without_keys")
    except Exception as e:
        print("FAIL loopback_only_without_keys: %s: %s" % (type(e).__name__, e))
        failures += 1
    if a.keygen:
        try:
            curve_checks(argv, a.keygen)
            print("ok   curve_keys")
        except Exception as e:
            print("FAIL curve_keys: %s: %s" % (type(e).__name__, e))
            failures += 1
    print("conformance: %d check(s) failed" % failures if failures else "conformance: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
