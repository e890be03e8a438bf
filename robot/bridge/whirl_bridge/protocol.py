"""The Stretch link, protocol v1 (docs/robot-link.md): headers, replies and the session gate.

The same rules as the C++ robot side (link/src/protocol.cc): sizes are checked before anything is
parsed, the header is a JSON object with fields of the right types, a known type and version 1,
and the number of binary frames is the one the header lists. Nothing here raises on what arrives
from a network: every malformed message becomes a Refusal with the rule's code and a message that
names the field. The typed payloads (the robot's description, trajectories, the state stream) are
in messages.py, as in link/src/messages.cc.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

PROTOCOL_VERSION = 1
DEFAULT_COMMAND_PORT = 4710
DEFAULT_STATE_PORT = 4711
MAX_HEADER_BYTES = 1 << 20
MAX_FRAME_BYTES = 64 << 20
MAX_FRAMES = 4096
# A request's binary frames beyond this are read and dropped, never kept (the server's receive).
MAX_REQUEST_BYTES = MAX_HEADER_BYTES + (256 << 20)
WATCHDOG_S = 0.5
STATE_PERIOD_S = 0.025

MESSAGE_TYPES = ("hello", "heartbeat", "execute", "result", "capture", "stop", "bye")

# The protocol's refusal codes, as they go on the wire.
BAD_MESSAGE = "bad_message"
BAD_VERSION = "bad_version"
NO_SESSION = "no_session"
STALE_SEQ = "stale_seq"
EXPIRED = "expired"
NOT_HOMED = "not_homed"
RUNSTOPPED = "runstopped"
OUT_OF_RANGE = "out_of_range"
TOO_FAST = "too_fast"
BUSY = "busy"
BAD_START = "bad_start"
ERROR_CODES = (BAD_MESSAGE, BAD_VERSION, NO_SESSION, STALE_SEQ, EXPIRED, NOT_HOMED, RUNSTOPPED,
               OUT_OF_RANGE, TOO_FAST, BUSY, BAD_START)

_INT64_MIN, _INT64_MAX, _UINT64_MAX = -(1 << 63), (1 << 63) - 1, (1 << 64) - 1


@dataclass(frozen=True)
class Refusal:
    """Why a request was refused: one of ERROR_CODES and a message naming the field at fault."""
    code: str
    message: str


def bad(message: str) -> Refusal:
    return Refusal(BAD_MESSAGE, message)


@dataclass
class Header:
    """Frame 0 of every request; `fields` is the whole header object (type-specific fields)."""
    version: int
    session: str
    seq: int
    type: str
    t_s: Optional[float] = None
    ttl_s: Optional[float] = None
    frames: int = 0
    fields: Dict[str, Any] = field(default_factory=dict)


@dataclass
class Request:
    """A request: its header and the binary frames it listed (bytes-like, not copied)."""
    header: Header
    frames: List[Any]


# ---- strict JSON ------------------------------------------------------------------------------

class _NotJson(ValueError):
    """Raised inside the parser's hooks; never leaves parse_json."""


def _reject_constant(name: str) -> Any:
    raise _NotJson("%s is not JSON" % name)


def _parse_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _NotJson("number out of range: " + text[:32])
    return value


def _parse_int(text: str) -> Any:
    # As nlohmann::json: an integer beyond 64 bits is read as a double, and refused beyond its range.
    digits = text.lstrip("-")
    if len(digits) <= 20:
        value = int(text)
        if _INT64_MIN <= value <= _UINT64_MAX:
            return value
    return _parse_float(text)


def _strings_are_unicode(value: Any) -> bool:
    """False when a string holds a lone surrogate (JSON's \\ud800 escape): not text."""
    try:
        json.dumps(value, ensure_ascii=False).encode("utf-8")
        return True
    except (UnicodeEncodeError, RecursionError):
        return False


def parse_json(data: bytes) -> Tuple[bool, Any]:
    """(True, value) for strict JSON in UTF-8; (False, None) for anything else: bad syntax, NaN
    or Infinity, a number outside double's range (1e400), invalid UTF-8, nesting too deep."""
    try:
        text = bytes(data).decode("utf-8")
        value = json.loads(text, parse_float=_parse_float, parse_int=_parse_int,
                           parse_constant=_reject_constant)
    except (ValueError, RecursionError, MemoryError):
        return False, None
    return (True, value) if _strings_are_unicode(value) else (False, None)


def is_integer(value: Any) -> bool:
    """A JSON integer (bool is not one, although Python says so)."""
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# ---- the header -------------------------------------------------------------------------------

def _read_integer(j: Dict[str, Any], key: str) -> Tuple[Optional[int], Optional[Refusal]]:
    if key not in j:
        return None, bad(key + ": missing")
    if not is_integer(j[key]):
        return None, bad(key + ": must be an integer")
    return j[key], None


def _read_optional_number(j: Dict[str, Any], key: str) -> Tuple[Optional[float], Optional[Refusal]]:
    if key not in j:
        return None, None
    if not is_number(j[key]):
        return None, bad(key + ": must be a number")
    value = float(j[key])
    if not math.isfinite(value):
        return None, bad(key + ": must be finite")
    return value, None


def _read_version_type_session(j: Dict[str, Any]) -> Tuple[Optional[tuple], Optional[Refusal]]:
    v, r = _read_integer(j, "v")
    if r:
        return None, r
    if v != PROTOCOL_VERSION:
        return None, Refusal(BAD_VERSION, "v: %d, this robot speaks version %d" % (v, PROTOCOL_VERSION))
    kind = j.get("type")
    if not isinstance(kind, str):
        return None, bad("type: missing or not a string")
    if kind not in MESSAGE_TYPES:
        return None, bad("type: unknown type '%s'" % kind)
    session = j.get("session")
    if not isinstance(session, str) or not session:
        return None, bad("session: missing or not a non-empty string")
    return (v, kind, session), None


def _read_order(j: Dict[str, Any]) -> Tuple[Optional[tuple], Optional[Refusal]]:
    """seq, t, ttl_s and frames."""
    seq, r = _read_integer(j, "seq")
    if r:
        return None, r
    if seq < 0:
        return None, bad("seq: must be >= 0")
    if seq > _INT64_MAX:
        return None, bad("seq: must be below 2^63")
    t_s, r = _read_optional_number(j, "t")
    if r:
        return None, r
    ttl_s, r = _read_optional_number(j, "ttl_s")
    if r:
        return None, r
    if ttl_s is not None and ttl_s <= 0:
        return None, bad("ttl_s: must be > 0")
    frames = 0
    if "frames" in j:
        frames, r = _read_integer(j, "frames")
        if r:
            return None, r
        if not 0 <= frames <= MAX_FRAMES:
            return None, bad("frames: must be in 0..%d" % MAX_FRAMES)
    return (seq, t_s, ttl_s, frames), None


def read_header(j: Any) -> Tuple[Optional[Header], Optional[Refusal]]:
    """The header of a parsed frame 0, or the refusal naming the first field at fault."""
    if not isinstance(j, dict):
        return None, bad("header: must be a JSON object")
    ident, r = _read_version_type_session(j)
    if r:
        return None, r
    order, r = _read_order(j)
    if r:
        return None, r
    v, kind, session = ident
    seq, t_s, ttl_s, frames = order
    return Header(v, session, seq, kind, t_s, ttl_s, frames, j), None


def _check_sizes(parts: Sequence[bytes]) -> Optional[Refusal]:
    if not parts:
        return bad("empty message")
    if len(parts) > MAX_FRAMES + 1:
        return bad("too many frames")
    if len(parts[0]) > MAX_HEADER_BYTES:
        return bad("header: %d bytes, above the limit of %d" % (len(parts[0]), MAX_HEADER_BYTES))
    for i, part in enumerate(parts[1:], start=1):
        if len(part) > MAX_FRAME_BYTES:
            return bad("frame %d: %d bytes, above the limit of %d" % (i, len(part), MAX_FRAME_BYTES))
    return None


def parse_request(parts: Sequence[bytes]) -> Tuple[Optional[Request], Optional[Refusal]]:
    """One request from its multipart message (without the ROUTER's identity frame): sizes first,
    then the header, then the frames the header lists. Returns (request, None) or (None, refusal)."""
    r = _check_sizes(parts)
    if r:
        return None, r
    ok, j = parse_json(parts[0])
    if not ok:
        return None, bad("header: not valid JSON")
    header, r = read_header(j)
    if r:
        return None, r
    if header.frames != len(parts) - 1:
        return None, bad("frames: the header lists %d binary frames, the message has %d"
                         % (header.frames, len(parts) - 1))
    return Request(header, list(parts[1:])), None


def seq_of(header_bytes: bytes) -> int:
    """The seq of a header the parser refused, when it can be read at all (-1 otherwise), so the
    refusal still names the request it answers."""
    if len(header_bytes) > MAX_HEADER_BYTES:
        return -1
    ok, j = parse_json(header_bytes)
    if not ok or not isinstance(j, dict) or not is_integer(j.get("seq")):
        return -1
    return j["seq"] if _INT64_MIN <= j["seq"] <= _INT64_MAX else -1


# ---- replies ----------------------------------------------------------------------------------

def reply_ok(seq: int, fields: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """{"v": 1, "seq": n, "ok": true, ...fields}."""
    reply = {"v": PROTOCOL_VERSION, "seq": seq, "ok": True}
    reply.update(fields or {})
    return reply


def reply_refused(seq: int, refusal: Refusal) -> Dict[str, Any]:
    """{"v": 1, "seq": n, "ok": false, "error": {"code": C, "message": text}}."""
    return {"v": PROTOCOL_VERSION, "seq": seq, "ok": False,
            "error": {"code": refusal.code, "message": refusal.message}}


def encode(message: Dict[str, Any]) -> bytes:
    """A reply or state as compact JSON; NaN or infinity would not be JSON, so it is refused
    (ValueError): the robot side never sends a value it could not read itself."""
    return json.dumps(message, allow_nan=False, separators=(",", ":")).encode("utf-8")


# ---- the session gate -------------------------------------------------------------------------

class SessionGate:
    """A session's order and freshness: `hello` opens (or reopens) a session and ends any other;
    every other request must name it, carry a seq above the last one admitted, and, when it has
    t and ttl_s, be no older than ttl_s on the robot's clock. A refused request changes nothing."""

    def __init__(self) -> None:
        self.open = False
        self.session = ""
        self.last_seq = -1

    def admit(self, header: Header, now_s: float) -> Optional[Refusal]:
        new_session = header.type == "hello" and (not self.open or header.session != self.session)
        if header.type != "hello" and (not self.open or header.session != self.session):
            return Refusal(NO_SESSION, "session '%s' is not the open one" % header.session
                           if self.open else "no session: send hello first")
        if not new_session and header.seq <= self.last_seq:
            return Refusal(STALE_SEQ, "seq %d is not above the last, %d" % (header.seq, self.last_seq))
        if header.t_s is not None and header.ttl_s is not None and now_s - header.t_s > header.ttl_s:
            return Refusal(EXPIRED, "sent at t %.3f s with ttl %.3f s, received at %.3f s"
                           % (header.t_s, header.ttl_s, now_s))
        self.open = True
        self.session = header.session
        self.last_seq = header.seq
        return None

    def close(self) -> None:
        self.open = False
