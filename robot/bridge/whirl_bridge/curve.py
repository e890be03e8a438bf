"""Who may command the robot (docs/robot-link.md, "Keys"): CURVE on both sockets with the keys
folder of `whirl link keygen` (zmq.auth's certificate files), a ZAP handler that accepts only the
listed client keys, and, without keys, loopback only.
"""

from __future__ import annotations

import os
import re
from typing import Callable, List, Set, Tuple

import zmq
import zmq.auth
from zmq.utils import z85

from .backend import BridgeError

ZAP_ENDPOINT = "inproc://zeromq.zap.01"
ZAP_DOMAIN = "whirl"
_ENDPOINT = re.compile(r"^tcp://(\[?[^\]]*\]?):([0-9]+|\*)$")


def is_loopback_endpoint(endpoint: str) -> bool:
    """Whether tcp://HOST:PORT names a loopback address (127.0.0.0/8, ::1, localhost)."""
    m = _ENDPOINT.match(endpoint)
    if not m:
        return False
    host = m.group(1)
    return host in ("localhost", "[::1]", "::1") or host.startswith("127.")


def check_bind_allowed(endpoint: str, keys_dir: str) -> None:
    """Without keys the robot binds to loopback only; raises BridgeError saying so."""
    if not keys_dir and not is_loopback_endpoint(endpoint):
        raise BridgeError("bind %s: without keys the robot binds to loopback only (127.0.0.1); give keys "
                          "(`whirl link keygen`, --keys DIR) to accept clients from the network" % endpoint)


def _load(path: str) -> Tuple[bytes, bytes]:
    try:
        return zmq.auth.load_certificate(path)
    except (OSError, ValueError) as e:
        raise BridgeError("%s: cannot be read as a CURVE certificate (make keys with `whirl link keygen`): %s"
                          % (path, e)) from e


def read_robot_secret(keys_dir: str) -> bytes:
    """The robot's secret key from DIR/robot.key_secret."""
    path = os.path.join(keys_dir, "robot.key_secret")
    _, secret = _load(path)
    if not secret or len(secret) != 40:
        raise BridgeError(path + ": no valid secret-key (40 Z85 characters): is it a .key_secret file?")
    return secret


def read_authorized_keys(keys_dir: str) -> Set[str]:
    """The Z85 public keys of every DIR/authorized_clients/*.key."""
    folder = os.path.join(keys_dir, "authorized_clients")
    if not os.path.isdir(folder):
        raise BridgeError(folder + ": not a folder of client keys (*.key)")
    files = sorted(f for f in os.listdir(folder)
                   if f.endswith(".key") and os.path.isfile(os.path.join(folder, f)))
    if not files:
        raise BridgeError(folder + ": holds no client key (*.key): no one could command the robot")
    keys = set()
    for f in files:
        public, _ = _load(os.path.join(folder, f))
        if not public or len(public) != 40:
            raise BridgeError(os.path.join(folder, f) + ": no valid public-key (40 Z85 characters)")
        keys.add(public.decode("ascii"))
    return keys


class ZapHandler:
    """Answers ZeroMQ's authentication requests (ZAP, RFC 27) for the server's context: a CURVE
    client whose key is listed is accepted, any other refused and logged. Polled by the server's
    loop like its other sockets."""

    def __init__(self, context: zmq.Context, authorized: Set[str], log: Callable[[str], None]) -> None:
        self.authorized = authorized
        self._log = log
        self.socket = context.socket(zmq.REP)
        self.socket.linger = 0
        self.socket.bind(ZAP_ENDPOINT)

    def answer(self) -> None:
        """One request, if one is waiting; a REP socket always replies, so even a malformed one is answered."""
        try:
            parts = self.socket.recv_multipart(zmq.NOBLOCK)
        except zmq.Again:
            return
        ok, client = self._verdict(parts)
        address = parts[3].decode("utf-8", "replace") if len(parts) > 3 else "?"
        mechanism = parts[5].decode("utf-8", "replace") if len(parts) > 5 else "?"
        if not ok:
            self._log("refused access: client key %s from %s (%s) is not listed" % (client, address, mechanism))
        version = parts[0] if parts else b"1.0"
        request_id = parts[1] if len(parts) > 1 else b""
        reply: List[bytes] = [version, request_id, b"200" if ok else b"400",
                              b"OK" if ok else b"client key not authorized",
                              client.encode("ascii") if ok else b"", b""]
        self.socket.send_multipart(reply)

    def _verdict(self, parts: List[bytes]) -> Tuple[bool, str]:
        if len(parts) >= 7 and parts[5] == b"CURVE" and len(parts[6]) == 32:
            client = z85.encode(parts[6]).decode("ascii")
            return client in self.authorized, client
        return False, "(no key)"

    def close(self) -> None:
        self.socket.close(0)


def make_curve_server(sock: zmq.Socket, secret: bytes) -> None:
    sock.curve_server = True
    sock.curve_secretkey = secret
    sock.zap_domain = ZAP_DOMAIN.encode()
