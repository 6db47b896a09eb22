"""Base motion on the G1: velocity requests to the locomotion service, both sides of them.

A real G1 walks under Unitree's own locomotion controller; a client moves the robot by
asking that service, over the RPC topics of :mod:`.idl_api`, to walk at a planar velocity
for a while: api ``SetVelocity`` (7105) with the JSON parameter
``{"velocity": [vx, vy, omega], "duration": seconds}`` — forward and left [m/s] in the
robot's heading frame, turn rate [rad/s], and how long to keep walking if nothing else
comes.  The service answers each request with a status code.

:class:`LocoClient` is our side (used by the ``g1-dds`` backend's ``set_base_velocity``):

* commands are clipped to the G1 walking limits (``robots.g1.joints.BASE_LIMITS``, the same
  ones the MuJoCo mobile mount enforces) and every clip is counted;
* requests are rate-limited (at most one per ``min_interval_s``; a newer command replaces an
  unsent one) and a held non-zero command is repeated every ``refresh_s``;
* every request carries a short ``duration_s``: if the link dies, the robot stops walking by
  itself within that time (the service ramps down at its acceleration limits) — nothing
  depends on a last "stop" getting through;
* :meth:`LocoClient.stop` sends one zero-velocity request and nothing after it (the safe stop).

:class:`LocoService` is the robot's side, run by ``lfo-bt emulate g1 --mount mobile``: it
checks each request (api id, JSON, finite numbers), answers with a ``Response_`` carrying the
request's identity and a status code, and drives the emulated planar base with the clipped
velocity until the request's duration runs out, then commands zero.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from plugins.g1_dds.idl_api import (
    API_LOCO_SET_VELOCITY,
    STATUS_API_NOT_IMPLEMENTED,
    STATUS_BAD_PARAMETER,
    STATUS_OK,
    Request_,
    RequestHeader_,
    RequestIdentity_,
    RequestLease_,
    RequestPolicy_,
    Response_,
    ResponseHeader_,
    ResponseStatus_,
)
from robots.g1.joints import BASE_LIMITS

__all__ = [
    "WALK_LIMITS",
    "LocoRequestError",
    "velocity_request",
    "parse_velocity_request",
    "clip_velocity",
    "LocoClient",
    "LocoService",
]

#: (forward [m/s], left [m/s], turn [rad/s]) magnitude limits of the G1's walking
WALK_LIMITS = np.asarray(BASE_LIMITS.velocity, float)
_AXES = ("forward", "left", "turn")
_request_ids = itertools.count(time.monotonic_ns())  # unique per process, increasing (as Unitree's client's)


class LocoRequestError(ValueError):
    """A request the locomotion service refuses; ``code`` is the status it answers with."""

    def __init__(self, code: int, why: str):
        super().__init__(why)
        self.code = code


def clip_velocity(v: np.ndarray) -> np.ndarray:
    """The command within the walking limits (each axis on its own, as the service does)."""
    return np.clip(v, -WALK_LIMITS, WALK_LIMITS)


def velocity_request(forward: float, left: float, turn: float, duration_s: float, request_id: int | None = None,
                     reply: bool = True) -> Request_:
    """A ``SetVelocity`` request (the JSON parameter exactly as the SDK's loco client sends it)."""
    parameter = json.dumps({"velocity": [float(forward), float(left), float(turn)], "duration": float(duration_s)})
    rid = next(_request_ids) if request_id is None else int(request_id)
    header = RequestHeader_(RequestIdentity_(rid, API_LOCO_SET_VELOCITY), RequestLease_(0), RequestPolicy_(0, not reply))
    return Request_(header, parameter, [])


def parse_velocity_request(msg: Request_) -> tuple[np.ndarray, float]:
    """(velocity (forward, left, turn), duration [s]) of a request; :class:`LocoRequestError` if bad."""
    api = msg.header.identity.api_id
    if api != API_LOCO_SET_VELOCITY:
        raise LocoRequestError(STATUS_API_NOT_IMPLEMENTED, f"api {api} is not implemented (only SetVelocity {API_LOCO_SET_VELOCITY})")
    try:
        p = json.loads(msg.parameter)
        v = np.array([float(x) for x in p["velocity"]], float)
        d = float(p["duration"])
    except (ValueError, TypeError, KeyError) as exc:
        raise LocoRequestError(STATUS_BAD_PARAMETER, f"bad SetVelocity parameter {msg.parameter[:80]!r}: {exc}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)) or not math.isfinite(d) or d < 0:
        raise LocoRequestError(STATUS_BAD_PARAMETER, f"SetVelocity needs 3 finite velocities and a duration >= 0, got {msg.parameter[:80]!r}")
    return v, d


def response_to(msg: Request_, code: int, data: str = "") -> Response_:
    """The answer to ``msg``: its identity back, with a status code."""
    ident = msg.header.identity
    return Response_(ResponseHeader_(RequestIdentity_(ident.id, ident.api_id), ResponseStatus_(int(code))), data, [])


class LocoClient:
    """Our side of the velocity requests (see the module docstring).

    ``send(request)`` writes one request; ``now`` is the clock [s].  Not thread-safe: the
    backend calls it under its lock."""

    def __init__(self, send: Callable[[Request_], None], min_interval_s: float = 0.02, refresh_s: float = 0.1,
                 duration_s: float = 0.3, now: Callable[[], float] = time.monotonic):
        if not (0 < min_interval_s <= refresh_s < duration_s):
            raise ValueError(f"need 0 < min_interval_s <= refresh_s < duration_s, got {min_interval_s}, {refresh_s}, {duration_s}")
        self._send, self._now = send, now
        self.min_interval_s, self.refresh_s, self.duration_s = min_interval_s, refresh_s, duration_s
        self.command = np.zeros(3)  #: the command after the walking limits (what the robot is asked for)
        self._sent: np.ndarray | None = None  # the last command sent
        self._sent_s = -math.inf
        self._stopped = False
        self._pending: dict[int, tuple[float, np.ndarray]] = {}  # request id -> (sent at, command)
        self.requests_sent = 0
        self.requests_suppressed = 0  # asked for after the stop
        self.replies_ok = 0
        self.replies_refused: list[tuple[int, int]] = []  # (request id, status code)
        self.reply_ms: list[float] = []
        self.clipped = {a: 0 for a in _AXES}
        self.max_excess = {a: 0.0 for a in _AXES}

    # --- commanding ---------------------------------------------------------------------------
    def set_velocity(self, forward: float, left: float, turn: float) -> np.ndarray:
        """Ask for a velocity (held until changed); returns it after the walking limits."""
        v = np.array([forward, left, turn], float)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"base velocity must be finite, got {v.tolist()!r}")
        c = clip_velocity(v)
        for k in np.flatnonzero(c != v):
            a = _AXES[k]
            self.clipped[a] += 1
            self.max_excess[a] = max(self.max_excess[a], float(abs(v[k]) - WALK_LIMITS[k]))
        self.command = c
        return c

    def tick(self) -> bool:
        """Send the held command if it is new (rate permitting) or due for a refresh."""
        if self._stopped:
            return False
        now = self._now()
        since = now - self._sent_s
        if since < self.min_interval_s:
            return False
        changed = self._sent is None or not np.array_equal(self._sent, self.command)
        moving = bool(np.any(self.command != 0.0))
        if not changed and not (moving and since >= self.refresh_s):
            return False
        self._write(self.command, now)
        return True

    def stop(self) -> bool:
        """The safe stop: one zero-velocity request at once (no rate limit), then nothing."""
        if self._stopped:
            return False
        self.command = np.zeros(3)
        self._write(self.command, self._now())
        self._stopped = True
        return True

    def _write(self, v: np.ndarray, now: float) -> None:
        req = velocity_request(*v, duration_s=self.duration_s)
        self._send(req)
        self._pending[req.header.identity.id] = (now, v.copy())
        if len(self._pending) > 256:  # unanswered for long: forget the oldest
            self._pending.pop(next(iter(self._pending)))
        self._sent, self._sent_s = v.copy(), now
        self.requests_sent += 1

    # --- answers ------------------------------------------------------------------------------
    def on_response(self, msg: Response_) -> tuple[int, int] | None:
        """Book an answer; returns (request id, code) when the service refused one of ours."""
        ident = msg.header.identity
        sent = self._pending.pop(ident.id, None)
        if sent is None or ident.api_id != API_LOCO_SET_VELOCITY:
            return None  # another client's, or not ours any more
        self.reply_ms.append((self._now() - sent[0]) * 1000.0)
        code = int(msg.header.status.code)
        if code == STATUS_OK:
            self.replies_ok += 1
            return None
        self.replies_refused.append((int(ident.id), code))
        return int(ident.id), code

    def report(self) -> dict[str, Any]:
        r = np.asarray(self.reply_ms or [math.nan])
        return {
            "requests_sent": self.requests_sent,
            "requests_suppressed_after_stop": self.requests_suppressed,
            "replies_ok": self.replies_ok,
            "replies_refused": [{"request": i, "code": c} for i, c in self.replies_refused[:10]],
            "unanswered": len(self._pending),
            "reply_ms": {"p50": float(np.nanpercentile(r, 50)) if self.reply_ms else None,
                         "p99": float(np.nanpercentile(r, 99)) if self.reply_ms else None},
            "duration_s": self.duration_s,
            "min_interval_s": self.min_interval_s,
            "velocity_clipped": {a: {"commands": n, "max_excess": round(self.max_excess[a], 6)} for a, n in self.clipped.items() if n},
            "command": self.command.tolist(),
        }


class LocoService:
    """The robot's side, for the emulator: answer requests and drive the base.

    ``drive(velocity)`` commands the planar base (the MuJoCo mobile mount clips and ramps it
    with the same walking limits); ``reply(response)`` writes an answer."""

    def __init__(self, drive: Callable[[np.ndarray], None], reply: Callable[[Response_], None]):
        self._drive, self._reply = drive, reply
        self.velocity = np.zeros(3)  #: being executed (after the limits)
        self.until_s = -math.inf  #: robot time [s] the current request runs out
        self.accepted = 0
        self.refused = 0
        self.expired = 0  #: requests that ran out before the next one came (the robot stopped by itself)

    def handle(self, msg: Request_, now_s: float) -> int:
        """Apply one request at robot time ``now_s``; returns the status answered."""
        try:
            v, d = parse_velocity_request(msg)
        except LocoRequestError as exc:
            self.refused += 1
            code = exc.code
        else:
            self.accepted += 1
            self.velocity = clip_velocity(v)
            self.until_s = now_s + d
            self._drive(self.velocity)
            code = STATUS_OK
        if not msg.header.policy.noreply:
            self._reply(response_to(msg, code))
        return code

    def expire(self, now_s: float) -> bool:
        """Stop walking when the current request's duration has run out; True if it just did."""
        if now_s >= self.until_s and np.any(self.velocity != 0.0):
            self.velocity = np.zeros(3)
            self._drive(self.velocity)
            self.expired += 1
            return True
        return False
