"""The G1 for scenes: re-exported from its description package :mod:`robots.g1`.

Kept so scene and backend code keeps one short import; every fact lives in ``robots/g1``.
"""

from __future__ import annotations

from robots.g1.collision import ROBOT_CONAFFINITY, ROBOT_CONTYPE, WORLD_CONAFFINITY, WORLD_CONTYPE
from robots.g1.joints import ARM_JOINTS, BASE_JOINTS, HAND_BODIES, HAND_JOINTS, PALM_BODY, URDF_NAME, WAIST_JOINTS, hand_closure_targets
from robots.g1.mjcf import build_g1_spec
from robots.g1.urdf import g1_description_dir

__all__ = [
    "G1_URDF_NAME",
    "g1_description_dir",
    "build_g1_spec",
    "WAIST_JOINTS",
    "ARM_JOINTS",
    "HAND_JOINTS",
    "BASE_JOINTS",
    "HAND_BODIES",
    "PALM_BODY",
    "ROBOT_CONTYPE",
    "ROBOT_CONAFFINITY",
    "WORLD_CONTYPE",
    "WORLD_CONAFFINITY",
    "hand_closure_targets",
]

G1_URDF_NAME = URDF_NAME
