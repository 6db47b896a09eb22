"""The locomotion service's velocity requests (plugins/g1_dds/loco.py), without the DDS link:
their wire layout, the walking limits, the rate limit, and the duration that stops a robot
whose client went silent — the last one on the MuJoCo mobile mount the emulator drives."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

pytest.importorskip("cyclonedds")

from plugins.g1_dds.idl_api import (  # noqa: E402
    API_LOCO_SET_VELOCITY,
    STATUS_API_NOT_IMPLEMENTED,
    STATUS_BAD_PARAMETER,
    STATUS_OK,
    Request_,
    Response_,
)
from plugins.g1_dds.loco import WALK_LIMITS, LocoClient, LocoService, response_to, velocity_request  # noqa: E402


def cdr_string(s: str, at: int) -> tuple[bytes, int]:
    """XCDR1 string at offset ``at``: aligned to 4, length with the NUL, the bytes, the NUL."""
    pad = -at % 4
    b = s.encode() + b"\0"
    out = b"\0" * pad + struct.pack("<I", len(b)) + b
    return out, at + len(out)


def test_a_velocity_request_has_the_sdks_layout_and_parameter():
    req = velocity_request(0.2, -0.1, 0.3, duration_s=0.3, request_id=123456789)
    assert json.loads(req.parameter) == {"velocity": [0.2, -0.1, 0.3], "duration": 0.3}
    # RequestHeader_ (identity id, api id: int64; lease id: int64; priority int32, noreply bool),
    # parameter string, binary sequence<uint8> — XCDR1 little-endian, as Cyclone writes it
    body = struct.pack("<qqqi?", 123456789, API_LOCO_SET_VELOCITY, 0, 0, False)
    s, at = cdr_string(req.parameter, len(body))
    body += s + b"\0" * (-at % 4) + struct.pack("<I", 0)
    assert req.serialize() == b"\x00\x01\x00\x00" + body
    back = Request_.deserialize(req.serialize())
    assert back == req and back.header.identity.api_id == 7105
    ans = response_to(req, STATUS_OK)
    assert Response_.deserialize(ans.serialize()) == ans
    assert ans.header.identity.id == 123456789 and ans.header.identity.api_id == API_LOCO_SET_VELOCITY


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_the_client_clips_to_the_walking_limits_rate_limits_and_stops_for_good():
    sent: list[Request_] = []
    clock = Clock()
    c = LocoClient(sent.append, min_interval_s=0.02, refresh_s=0.1, duration_s=0.3, now=clock)
    assert np.allclose(c.set_velocity(1.0, -0.5, 2.0), [0.3, -0.3, 0.6]) and np.allclose(WALK_LIMITS, [0.3, 0.3, 0.6])
    assert c.tick() and len(sent) == 1
    assert json.loads(sent[0].parameter) == {"velocity": [0.3, -0.3, 0.6], "duration": 0.3}
    r = c.report()["velocity_clipped"]
    assert r["forward"] == {"commands": 1, "max_excess": 0.7} and r["left"]["commands"] == 1 and r["turn"]["commands"] == 1
    # a new command 5 ms later waits for the rate limit; the newest one then goes
    clock.t = 0.005
    c.set_velocity(0.1, 0.0, 0.0)
    assert not c.tick()
    c.set_velocity(0.2, 0.0, 0.0)
    clock.t = 0.021
    assert c.tick() and json.loads(sent[-1].parameter)["velocity"] == [0.2, 0.0, 0.0]
    # held: nothing until the refresh is due, then the same command again
    clock.t = 0.1
    assert not c.tick()
    clock.t = 0.122
    assert c.tick() and len(sent) == 3
    # answers are matched by request id; a refusal is reported
    assert c.on_response(response_to(sent[0], STATUS_OK)) is None
    assert c.on_response(response_to(sent[1], STATUS_BAD_PARAMETER)) == (sent[1].header.identity.id, STATUS_BAD_PARAMETER)
    assert c.on_response(response_to(velocity_request(0, 0, 0, 0.3, request_id=1), STATUS_OK)) is None  # someone else's
    # the stop: one zero request at once (no rate limit), then nothing ever
    clock.t = 0.123
    assert c.stop() and json.loads(sent[-1].parameter)["velocity"] == [0.0, 0.0, 0.0]
    n = len(sent)
    c.set_velocity(0.3, 0.0, 0.0)
    clock.t = 1.0
    assert not c.tick() and not c.stop() and len(sent) == n
    with pytest.raises(ValueError):
        c.set_velocity(float("nan"), 0.0, 0.0)


def test_the_service_refuses_bad_requests_and_answers_each():
    drives: list[np.ndarray] = []
    answers: list[Response_] = []
    svc = LocoService(drives.append, answers.append)
    bad = velocity_request(0.1, 0, 0, 0.3)
    bad.parameter = '{"velocity": [0.1, NaN, 0], "duration": 0.3}'
    assert svc.handle(bad, 0.0) == STATUS_BAD_PARAMETER
    bad.parameter = "not json"
    assert svc.handle(bad, 0.0) == STATUS_BAD_PARAMETER
    other = velocity_request(0.1, 0, 0, 0.3)
    other.header.identity.api_id = 7101
    assert svc.handle(other, 0.0) == STATUS_API_NOT_IMPLEMENTED
    assert drives == [] and svc.refused == 3
    assert [a.header.status.code for a in answers] == [STATUS_BAD_PARAMETER] * 2 + [STATUS_API_NOT_IMPLEMENTED]
    quiet = velocity_request(0.5, 0, 0, 0.3, reply=False)
    assert svc.handle(quiet, 0.0) == STATUS_OK and len(answers) == 3  # noreply: no answer
    assert np.allclose(drives[-1], [0.3, 0, 0])  # the service clips as well


@pytest.mark.sim
def test_a_client_gone_silent_is_stopped_by_the_requests_duration_on_the_mobile_mount():
    """The emulator's service on the MuJoCo mobile base at 500 Hz: one request, then nothing.
    The base walks for the request's duration, then ramps down to rest by itself."""
    from plugins.mujoco_backend import MujocoBackend

    sim = MujocoBackend("kitchen", mount="mobile", timestep=0.002, control_rate=500.0)
    try:
        svc = LocoService(lambda v: sim.set_base_velocity(*v), lambda r: None)
        x0 = sim.base_state().pose.copy()
        svc.handle(velocity_request(-0.3, 0.0, 0.0, duration_s=0.8), float(sim.data.time))  # backwards: clear of the counter
        speeds = []
        for _ in range(int(2.0 / 0.002)):
            svc.expire(float(sim.data.time))
            sim.advance(1)
            speeds.append(float(np.linalg.norm(sim.base_state().velocity[:2])))
        assert svc.expired == 1
        assert max(speeds[: int(0.8 / 0.002)]) > 0.25  # it walked (ramped to ~0.3 m/s) ...
        assert max(speeds[int(1.6 / 0.002):]) < 0.01  # ... and stands 0.8 s after the request ran out (0.6 s ramp)
        travelled = float(np.linalg.norm(sim.base_state().pose[:2] - x0[:2]))
        assert 0.12 < travelled < 0.3  # 0.3 m/s for 0.8 s with 0.5 m/s² ramps: ~0.24 m, then no further
    finally:
        sim.close()
