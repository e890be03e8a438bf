"""A robot side of the Stretch link in a child process, and a plain protocol client, for the
conformance and fault tests (tests/link/conformance.py, tests/link/faults.py). Written with
pyzmq so the same suite runs against `whirl sim serve` and the bridge on the robot (issue 19):
the robot side is any command that takes --bind/--state-port, prints its command endpoint and
state port in a line "... on tcp://HOST:PORT (state on port N ...", and reads `runstop`,
`release`, `home` and `quit` on its stdin.
"""

import json
import os
import re
import signal
import subprocess
import threading
import time

import zmq

READY = re.compile(r" on (tcp://[0-9.]+:[0-9]+) \(state on port ([0-9]+)")


class RobotSide:
    """The robot side as a child process on loopback, started and stopped by PID."""

    def __init__(self, argv, extra=(), ready_timeout_s=120, replace_bind=False):
        """`extra` follows the command; with `replace_bind` it gives --bind and --state-port itself
        (a robot side restarted on the same ports), otherwise both are free ports on loopback."""
        bind = [] if replace_bind else ["--bind", "tcp://127.0.0.1:0", "--state-port", "0"]
        self.argv = list(argv) + bind + list(extra)
        self.proc = subprocess.Popen(self.argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.lines = []
        self._lock = threading.Lock()
        self.endpoint = None
        self.state_port = None
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        deadline = time.monotonic() + ready_timeout_s
        while self.endpoint is None:
            if self.proc.poll() is not None:
                raise RuntimeError("robot side exited with %s before it was ready:\n%s" %
                                   (self.proc.returncode, "\n".join(self.lines)))
            if time.monotonic() > deadline:
                self.kill()
                raise RuntimeError("robot side not ready in %d s:\n%s" % (ready_timeout_s, "\n".join(self.lines)))
            time.sleep(0.02)

    def _read(self):
        for line in self.proc.stdout:
            line = line.rstrip("\n")
            with self._lock:
                self.lines.append(line)
            m = READY.search(line)
            if m and self.endpoint is None:
                self.state_port = int(m.group(2))
                self.endpoint = m.group(1)

    @property
    def state_endpoint(self):
        return self.endpoint.rsplit(":", 1)[0] + ":" + str(self.state_port)

    def console(self, command):
        """A person at the robot types a command."""
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def log_has(self, text, timeout_s=5.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if any(text in line for line in self.lines):
                    return True
            time.sleep(0.02)
        return False

    def stop(self, timeout_s=20):
        """SIGTERM; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            return None

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def curve_socket(context, kind, keys):
    """A socket that closes at once; with keys = (public, secret, server public), a CURVE client."""
    sock = (context or zmq.Context.instance()).socket(kind)
    sock.linger = 0
    if keys is not None:
        sock.curve_publickey, sock.curve_secretkey, sock.curve_serverkey = keys
    return sock


class Client:
    """A protocol client with a DEALER socket; no heartbeat unless asked."""

    def __init__(self, endpoint, session=None, keys=None, context=None):
        self.sock = curve_socket(context, zmq.DEALER, keys)
        self.sock.connect(endpoint)
        self.session = session or "conformance-%d-%d" % (os.getpid(), int(time.monotonic() * 1e6) % 10**9)
        self.seq = 0
        self.offset = 0.0  # robot clock - monotonic

    def close(self):
        self.sock.close(0)

    def send_parts(self, parts, timeout_s=5.0):
        """Sends raw frames; returns (reply header dict, frames) or None when no reply comes."""
        self.sock.send_multipart(parts)
        return self.receive(timeout_s)

    def receive(self, timeout_s=5.0):
        if not self.sock.poll(int(timeout_s * 1000)):
            return None
        parts = self.sock.recv_multipart()
        return json.loads(parts[0]), parts[1:]

    def header(self, type_, seq=None, **fields):
        if seq is None:
            self.seq += 1
            seq = self.seq
        h = {"v": 1, "session": self.session, "seq": seq, "type": type_}
        h.update(fields)
        return h

    def request(self, type_, timeout_s=5.0, **fields):
        reply = self.send_parts([json.dumps(self.header(type_, **fields)).encode()], timeout_s)
        if reply is None:
            raise AssertionError("no reply to %s in %.1f s" % (type_, timeout_s))
        return reply[0]

    def hello(self):
        sent = time.monotonic()
        r = self.request("hello")
        assert r.get("ok"), r
        self.offset = r["t"] - 0.5 * (sent + time.monotonic())
        return r

    def robot_now(self):
        return time.monotonic() + self.offset


class StateWatch:
    """The state stream, recorded with our clock in a thread."""

    def __init__(self, endpoint, keys=None, context=None):
        self.sock = curve_socket(context, zmq.SUB, keys)
        self.sock.setsockopt(zmq.SUBSCRIBE, b"")
        self.sock.connect(endpoint)
        self.states = []  # (monotonic, state)
        self._lock = threading.Lock()
        self._quit = False
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._quit:
            if self.sock.poll(20):
                msg = self.sock.recv()
                with self._lock:
                    self.states.append((time.monotonic(), json.loads(msg)))

    def close(self):
        self._quit = True
        self._thread.join()
        self.sock.close(0)

    def latest(self, timeout_s=5.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if self.states:
                    return self.states[-1][1]
            time.sleep(0.01)
        raise AssertionError("no state message in %.1f s" % timeout_s)

    def wait(self, predicate, timeout_s=10.0, after=0.0):
        """The first (time, state) after `after` (monotonic) with predicate(state), or None."""
        deadline = time.monotonic() + timeout_s
        seen = 0
        while time.monotonic() < deadline:
            with self._lock:
                batch = self.states[seen:]
                seen = len(self.states)
            for t, s in batch:
                if t >= after and predicate(s):
                    return t, s
            time.sleep(0.005)
        return None


def lift_trajectory(hello_reply, state, duration_s=4.0, rise_m=0.04, points=9):
    """From where the robot is, the lift up by `rise_m` over `duration_s`: the robot's joints
    in its hello's order, every other joint held."""
    names = [j["name"] for j in hello_reply["robot"]["joints"]]
    q0 = [state["joints"][n] for n in names]
    lift = names.index("joint_lift")
    pts = []
    for i in range(points):
        f = i / (points - 1)
        q = list(q0)
        q[lift] = q0[lift] + f * rise_m
        pts.append({"t": f * duration_s, "q": q})
    return {"joints": names, "points": pts}
