"""The planar mobile base: walks like the G1's locomotion takes commands, and can be pushed."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from lfo_bt.backend import MobileBase  # noqa: E402
from lfo_bt.errors import TaskFailure  # noqa: E402

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def mobile():
    from plugins.mujoco_backend import MujocoBackend

    b = MujocoBackend("kitchen", mount="mobile")
    yield b
    b.close()


def test_stands_still_walks_within_the_walking_limits_and_stops(mobile):
    b = mobile
    b.reset()
    assert isinstance(b, MobileBase)
    w = b.wait(1.0)
    assert np.abs(w.base.pose).max() < 1e-4  # no drift standing
    b.set_base_velocity(-1.0, 0.0, 0.0)  # asks for more than the G1 walks
    w = b.wait(1.0)
    assert w.base.command[0] == pytest.approx(-0.3)
    assert abs(w.base.velocity[0]) <= 0.3 + 1e-3
    # ramped at 0.5 m/s², then 0.4 s at 0.3 m/s: 0.09 + 0.12 m
    assert w.base.pose[0] == pytest.approx(-0.21, abs=0.01)
    b.set_base_velocity(0.0, 0.0, 0.6)
    w = b.wait(1.5)
    b.set_base_velocity(0.0, 0.0, 0.0)
    w = b.wait(1.5)
    assert np.abs(w.base.velocity).max() < 1e-3
    assert w.base.pose[2] == pytest.approx(0.18 + 0.54 + 0.18, abs=0.03)  # ramp 0.6 s up, 0.9 s at 0.6 rad/s, 0.6 s down
    # the hand moved with the base: the palm is measured in the world
    assert np.linalg.norm(w.palms["right"][:2, 3] - b.reset().palms["right"][:2, 3]) > 0.1


def test_a_pull_beyond_the_force_limit_pushes_the_robot_back(mobile):
    b = mobile
    b.reset()
    palm = b.model.body("right_hand_palm_link").id
    b.data.xfrc_applied[palm, :3] = [-20.0, 0.0, 0.0]  # a door's pull
    small = b.wait(1.0).base.pose[0]
    b.data.xfrc_applied[palm, :3] = [-300.0, 0.0, 0.0]  # more than the base's 150 N
    big = b.wait(0.5).base.pose[0]
    b.data.xfrc_applied[palm, :3] = 0.0
    assert -0.003 < small < 0.0  # it yields a millimetre
    assert big < -0.1  # it is pushed back


def test_fixed_mount_refuses_to_walk():
    from plugins.mujoco_backend import MujocoBackend

    b = MujocoBackend("kitchen", mount="fixed")
    try:
        assert b.world().base.mount == "fixed"
        with pytest.raises(TaskFailure, match="fixed mount"):
            b.set_base_velocity(0.1, 0.0, 0.0)
    finally:
        b.close()
