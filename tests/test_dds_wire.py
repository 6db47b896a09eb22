"""The G1's DDS messages without a robot: our codecs, the CRC, the limits.

The CRC is checked against the specification's own bit-by-bit routine (``crc32_words_reference``,
written from Unitree's published description); the fast codecs against Cyclone's generic
serializer, byte for byte.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

pytest.importorskip("cyclonedds")

from plugins.g1_dds.crc import crc32_words_reference, crc_of_c_layout  # noqa: E402
from plugins.g1_dds.idl import (  # noqa: E402
    HandCmd_, HandState_, LowCmd_, LowState_, MotorCmd_, PressSensorState_, new_hand_cmd, new_hand_state, new_low_cmd, new_low_state,
)
from plugins.g1_dds.safety import CommandLimiter  # noqa: E402


def random_cmd(rng: random.Random) -> LowCmd_:
    m = new_low_cmd()
    m.mode_pr, m.mode_machine = rng.randrange(256), rng.randrange(256)
    for c in m.motor_cmd:
        c.mode, c.q, c.dq, c.tau, c.kp, c.kd, c.reserve = rng.randrange(256), rng.uniform(-3, 3), rng.uniform(-9, 9), rng.uniform(-20, 20), rng.uniform(0, 300), rng.uniform(0, 9), rng.getrandbits(32)
    m.reserve = [rng.getrandbits(32) for _ in range(4)]
    return m


def random_state(rng: random.Random) -> LowState_:
    s = new_low_state()
    s.version, s.tick, s.mode_machine = [rng.getrandbits(32), 7], rng.getrandbits(32), 5
    s.imu_state.quaternion = [rng.uniform(-1, 1) for _ in range(4)]
    s.imu_state.temperature = rng.randrange(-300, 300)
    for m in s.motor_state:
        m.mode, m.q, m.dq, m.tau_est, m.temperature, m.motorstate = 1, rng.uniform(-3, 3), rng.uniform(-9, 9), rng.uniform(-20, 20), [rng.randrange(-99, 99), 40], rng.getrandbits(32)
    s.wireless_remote = [rng.randrange(256) for _ in range(40)]
    return s


@pytest.mark.parametrize("make", [random_cmd, random_state])
def test_fast_codec_writes_cyclones_bytes_and_reads_them_back(make):
    rng = random.Random(7)
    for _ in range(5):
        m = make(rng)
        fast = m.serialize()
        assert fast == m.__idl__.serialize(m)
        back = type(m).deserialize(fast)
        assert back.serialize() == fast  # float32 on the wire: equal after one trip
        a = back.motor_cmd if hasattr(back, "motor_cmd") else back.motor_state
        b = m.motor_cmd if hasattr(m, "motor_cmd") else m.motor_state
        assert np.allclose([x.q for x in a], [x.q for x in b], atol=1e-6) and [x.mode for x in a] == [x.mode for x in b]


def test_dex3_messages_round_trip_like_cyclone():
    h = new_hand_cmd()
    h.motor_cmd[3] = MotorCmd_(17, 0.5, 0.1, 0.2, 3.0, 0.05, 0)
    s = new_hand_state()
    s.press_sensor_state = [PressSensorState_(pressure=[float(i) for i in range(12)], lost=2)]
    s.power_v = 24.5
    for m in (h, s):
        assert m.serialize() == m.__idl__.serialize(m)
        assert type(m).deserialize(m.serialize()).serialize() == m.serialize()
    assert HandState_.deserialize(s.serialize()).press_sensor_state[0].pressure[11] == 11.0
    assert HandCmd_.deserialize(h.serialize()).motor_cmd[3].mode == 17


def test_c_layouts_have_the_sizes_of_the_robots_structs():
    assert len(new_low_cmd().c_struct()) == 1004
    assert len(new_low_state().c_struct()) == 2092


@pytest.mark.parametrize("make", [random_cmd, random_state])
def test_crc_matches_the_specifications_bitwise_routine(make):
    m = make(random.Random(11))
    raw = m.c_struct()
    words = np.frombuffer(raw, dtype="<u4")[:-1].tolist()
    assert crc_of_c_layout(raw) == crc32_words_reference(words)


def test_crc_changes_with_any_field_and_ignores_its_own():
    m = random_cmd(random.Random(3))
    c0 = crc_of_c_layout(m.c_struct())
    m.crc = 12345
    assert crc_of_c_layout(m.c_struct()) == c0  # the crc word is not covered
    m.motor_cmd[22].q += 1e-3
    assert crc_of_c_layout(m.c_struct()) != c0


def test_limits_clip_position_velocity_and_torque_and_count_it():
    names = ("left_elbow_joint", "right_hand_index_0_joint")
    lim = CommandLimiter(names)
    q = lim.clip_position(np.array([9.0, 0.5]))
    assert q[0] == pytest.approx(lim.upper[0]) and q[1] == 0.5
    assert lim.report()["position_clipped"]["left_elbow_joint"]["commands"] == 1
    # a 1 rad jump in 8 ms on the elbow is slowed to its velocity cap; the finger may jump
    sent, tau = lim.limit(np.array([1.0, 1.5]), np.zeros(2), 0.008, np.zeros(2), np.zeros(2))
    assert sent[0] == pytest.approx(lim.velocity[0] * 0.008) and sent[1] < 1.5  # the finger: torque-limited
    assert abs(lim.kp[1] * sent[1]) == pytest.approx(lim.tau_max[1])
    rep = lim.report()
    assert "left_elbow_joint" in rep["velocity_limited"] and "right_hand_index_0_joint" in rep["torque_limited"]
    assert not np.any(tau)


def test_commands_are_rate_limited():
    from plugins.g1_dds.safety import RateLimiter

    r = RateLimiter(500.0)
    sent = [r.allow(t) for t in (0.0, 0.001, 0.0019, 0.002, 0.0021, 0.0041)]
    assert sent == [True, False, False, True, False, True] and r.refused == 3
