"""A minimal client of the Stretch link for the self-test: requests over a DEALER, the state
stream recorded by a thread. (The learner's client is the C++ LinkClient, link/client.h.)"""

from __future__ import annotations

import json
import threading
import time
from typing import Any, Dict, List, Tuple

import zmq


class LinkError(Exception):
    """No reply, or a refusal where the self-test needed an answer."""


class LinkClient:
    """One session on a robot side: `request` sends a header (seq counted here) and returns the
    reply's header and frames; `states` is the state stream as (monotonic time, state)."""

    def __init__(self, endpoint: str, state_endpoint: str, session: str) -> None:
        self._context = zmq.Context()
        self._dealer = self._context.socket(zmq.DEALER)
        self._dealer.linger = 0
        self._dealer.connect(endpoint)
        self._sub = self._context.socket(zmq.SUB)
        self._sub.linger = 0
        self._sub.setsockopt(zmq.SUBSCRIBE, b"")
        self._sub.connect(state_endpoint)
        self.session = session
        self.seq = 0
        self.states: List[Tuple[float, Dict[str, Any]]] = []
        self._lock = threading.Lock()
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._read_states, name="self-test states", daemon=True)
        self._thread.start()

    def _read_states(self) -> None:
        while not self._quit.is_set():
            if self._sub.poll(20):
                state = json.loads(self._sub.recv())
                with self._lock:
                    self.states.append((time.monotonic(), state))

    def request(self, kind: str, timeout_s: float = 5.0, **fields: Any) -> Tuple[Dict[str, Any], List[bytes]]:
        self.seq += 1
        header = {"v": 1, "session": self.session, "seq": self.seq, "type": kind}
        header.update(fields)
        self._dealer.send(json.dumps(header).encode())
        deadline = time.monotonic() + timeout_s
        while self._dealer.poll(max(1, int((deadline - time.monotonic()) * 1000))):
            parts = self._dealer.recv_multipart()
            reply = json.loads(parts[0])
            if reply.get("seq") == self.seq:
                return reply, parts[1:]
            if time.monotonic() > deadline:
                break
        raise LinkError("no reply to %s in %.1f s" % (kind, timeout_s))

    def answer(self, kind: str, **fields: Any) -> Dict[str, Any]:
        """The reply of a request that must be accepted (LinkError with the refusal otherwise)."""
        reply, _ = self.request(kind, **fields)
        if not reply.get("ok"):
            raise LinkError("%s refused: %s: %s" % (kind, reply["error"]["code"], reply["error"]["message"]))
        return reply

    def states_after(self, t: float) -> List[Tuple[float, Dict[str, Any]]]:
        with self._lock:
            return [(ts, s) for ts, s in self.states if ts >= t]

    def latest(self, timeout_s: float = 5.0) -> Dict[str, Any]:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if self.states:
                    return self.states[-1][1]
            time.sleep(0.01)
        raise LinkError("no state message in %.1f s" % timeout_s)

    def close(self) -> None:
        self._quit.set()
        self._thread.join()
        self._dealer.close(0)
        self._sub.close(0)
        self._context.term()
