"""The placo model (lfo_bt.motion) and the MuJoCo robot (scenes/g1.py) agree on every frame.

Both load the same URDF, one without meshes and legs, one assembled for simulation; if they
ever disagree (a fused link, a moved base, a renamed joint) IK targets would miss in the
simulator by exactly that difference.  This test compares palm, elbow and torso poses for
random configurations.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("placo")

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays, load_kinematics, pose_matrix  # noqa: E402

g1 = pytest.importorskip("scenes.g1")

BASE_POS = (0.05, -0.02, 0.793)
BASE_QUAT = (np.cos(0.1), 0.0, 0.0, np.sin(0.1))  # 0.2 rad yaw: the base pose matters too


@pytest.fixture(scope="module")
def sim():
    model = g1.build_g1_spec(base_position=BASE_POS, base_quaternion=BASE_QUAT).compile()
    return model, mujoco.MjData(model)


def test_frames_agree_for_random_configurations(sim):
    model, data = sim
    kin = load_kinematics(with_collisions=False)
    kin.set_T_world_base(pose_matrix(BASE_POS, BASE_QUAT))
    lim = limits_arrays()
    rng = np.random.default_rng(4)
    bodies = ["right_hand_palm_link", "left_hand_palm_link", "right_elbow_link", "left_wrist_pitch_link", "torso_link"]
    for _ in range(10):
        q = rng.uniform(lim["lower"] * 0.8, lim["upper"] * 0.8)
        kin.set_q(q)
        for name, v in zip(CONTROLLED_JOINTS, q):
            data.qpos[model.joint(name).qposadr[0]] = v
        mujoco.mj_kinematics(model, data)
        for b in bodies:
            T = kin.T_world_frame(b)
            bid = model.body(b).id
            np.testing.assert_allclose(data.xpos[bid], T[:3, 3], atol=1e-6, err_msg=b)
            np.testing.assert_allclose(data.xmat[bid].reshape(3, 3), T[:3, :3], atol=1e-6, err_msg=b)
