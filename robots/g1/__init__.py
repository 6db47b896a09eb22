"""The Unitree G1 (29 DoF, Dex3 hands) as lfo-bt sees it: one place for its facts.

* :mod:`robots.g1.joints` — joint tables, frames, grasp points, planning caps, walking
  limits, actuator gains, hand closures;
* :mod:`robots.g1.collision` — collision primitives for the IK and for MuJoCo;
* :mod:`robots.g1.urdf` — the installed URDF and the mesh-free kinematics URDF (fixed or
  mobile mount);
* :mod:`robots.g1.mjcf` — the MuJoCo assembly (imports ``mujoco``; loaded on first use);
* ``NOTES.md`` — what was measured, cited by the code.

Registered as robot ``g1`` through the entry point ``g1 = "robots.g1"`` in the ``lfo_bt``
group; the engine finds it by that name and never imports this package.
"""

from __future__ import annotations

from pathlib import Path

from lfo_bt import hookimpl
from lfo_bt.robot import RobotDescription
from robots.g1 import joints as _j
from robots.g1.urdf import kinematics_urdf, urdf_joint_limits

__all__ = ["G1", "lfo_bt_register_robots", "build_g1_spec"]

NOTES = Path(__file__).with_name("NOTES.md")

#: The G1's description for the engine.
G1 = RobotDescription(
    name="g1",
    sides=_j.SIDES,
    waist_joints=_j.WAIST_JOINTS,
    arm_joints=_j.ARM_JOINTS,
    hand_joints=_j.HAND_JOINTS,
    base_joints=_j.BASE_JOINTS,
    palm_frame=_j.PALM_FRAME,
    body_frame=_j.BODY_FRAME,
    segment_point_frames=_j.SEGMENT_POINT_FRAMES,
    segment_task_frames=_j.SEGMENT_TASK_FRAMES,
    grasp_points=_j.GRASP_POINTS,
    palm_normal=_j.PALM_NORMAL,
    joint_caps=_j.JOINT_CAPS,
    joint_group=_j.joint_group,
    base_limits=_j.BASE_LIMITS,
    ik_restart_seeds=_j.IK_RESTART_SEEDS,
    kinematics_urdf=kinematics_urdf,
    urdf_joint_limits=urdf_joint_limits,
    notes=NOTES,
    extra={"hand_bodies": _j.HAND_BODIES, "standing_pelvis_height_m": _j.STANDING_PELVIS_HEIGHT_M},
)


def build_g1_spec(*args, **kwargs):
    """:func:`robots.g1.mjcf.build_g1_spec` (MuJoCo imported on first call, not at import)."""
    from robots.g1.mjcf import build_g1_spec as build

    return build(*args, **kwargs)


@hookimpl
def lfo_bt_register_robots(register) -> None:
    """Offer the G1 as robot ``g1``."""
    register(G1)
