"""The G1's collision primitives: one table for the IK (placo) and one for MuJoCo contact.

Why two tables and not one: they serve different ends.  MuJoCo needs each finger as its
own capsule so a grasp is made of real contacts; the IK needs a few coarse hulls whose
distances keep the arm off the torso (placo's self-collision constraint).  Both are sized
from the bounding boxes of the package's STL meshes (in link coordinates), and both live
here so a link's size is looked up in one file.

MuJoCo collision bits: robot geoms (contype 2, conaffinity 0) touch the world but never
each other; world geoms (contype 1, conaffinity 1|2) touch each other and the robot.  So
clearance between the arm and the torso has to come from the IK side (NOTES, "What it
took").
"""

from __future__ import annotations

import math

from robots.g1.joints import SIDES

__all__ = [
    "ROBOT_CONTYPE",
    "ROBOT_CONAFFINITY",
    "WORLD_CONTYPE",
    "WORLD_CONAFFINITY",
    "IK_PRIMITIVES",
    "ik_collision_pairs",
    "SIM_PRIMITIVES",
    "SIM_TRUNK_BOXES",
]

ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 0
WORLD_CONTYPE, WORLD_CONAFFINITY = 1, 3

_HALF_PI = math.pi / 2

# --- IK hulls -----------------------------------------------------------------------------
# (link, kind, size, xyz, rpy) in each link's own frame – box size = full extents; cylinder
# size = (radius, length).  Torso mesh: x −0.067…0.084, y ±0.107, z −0.009…0.312; arm links
# ~3 cm radius.  The torso box stops below the shoulder mounts and is narrower than the mesh
# there, so the hanging upper arm (inner edge at |y| ≈ 0.112 m) clears it by ~2 cm at rest.
IK_PRIMITIVES: list[tuple[str, str, tuple[float, ...], tuple[float, float, float], tuple[float, float, float]]] = [
    ("torso_link", "box", (0.14, 0.17, 0.22), (0.01, 0.0, 0.10), (0, 0, 0)),
    ("pelvis", "box", (0.11, 0.14, 0.16), (0.0, 0.0, -0.07), (0, 0, 0)),
    ("head_link", "box", (0.13, 0.14, 0.19), (0.004, 0.0, 0.43), (0, 0, 0)),
]
for _s in SIDES:
    IK_PRIMITIVES += [
        (f"{_s}_shoulder_yaw_link", "cylinder", (0.033, 0.08), (0.007, 0.0, -0.065), (0, 0, 0)),
        (f"{_s}_elbow_link", "cylinder", (0.032, 0.11), (0.04, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_roll_link", "cylinder", (0.03, 0.056), (0.028, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_pitch_link", "cylinder", (0.028, 0.09), (0.023, 0.0, 0.0), (0, _HALF_PI, 0)),
        (f"{_s}_wrist_yaw_link", "box", (0.06, 0.054, 0.06), (0.012, 0.0, 0.0), (0, 0, 0)),
        # palm + straight fingers.  12 cm long; the MuJoCo fingertips reach 17.5 cm (NOTES,
        # "A planar mobile base"): enough against the torso, short against furniture.
        (f"{_s}_hand_palm_link", "box", (0.12, 0.045, 0.09), (0.06, 0.0, 0.0), (0, 0, 0)),
    ]
_TRUNK = ("torso_link", "pelvis", "head_link")
_ARM_COLLIDERS = ("shoulder_yaw_link", "elbow_link", "wrist_roll_link", "wrist_pitch_link", "wrist_yaw_link", "hand_palm_link")
_FAR_COLLIDERS = ("elbow_link", "wrist_pitch_link", "wrist_yaw_link", "hand_palm_link")


def ik_collision_pairs() -> list[tuple[str, str]]:
    """Pairs checked for self-collision: trunk × every arm link, and arm × arm (distal parts).

    Neighbours along one chain are left out: they touch by construction.  The head's box is
    not paired with the upper arm, which passes beside it when the arm points up.
    """
    pairs = []
    for s in SIDES:
        for trunk in _TRUNK:
            for part in _ARM_COLLIDERS:
                if trunk == "head_link" and part == "shoulder_yaw_link":
                    continue
                pairs.append((trunk, f"{s}_{part}"))
    for a in _FAR_COLLIDERS:
        for b in _FAR_COLLIDERS:
            pairs.append((f"right_{a}", f"left_{b}"))
    return pairs


# --- MuJoCo contact shapes ------------------------------------------------------------------
# Replacing the URDF's collision meshes, in each link's own frame (right side; the left side
# mirrors y): mesh–box and mesh–cylinder contacts spent a third of the step in narrow phase
# during a grasp; capsules and boxes are exact, cheap and give smooth normals on the fingers.
# (link suffix, kind, half sizes or (radius, half length), centre, axis)
SIM_PRIMITIVES: tuple[tuple[str, str, tuple[float, ...], tuple[float, float, float], str], ...] = (
    ("shoulder_yaw_link", "capsule", (0.037, 0.036), (0.008, -0.004, -0.041), "z"),
    ("elbow_link", "capsule", (0.033, 0.032), (0.035, -0.002, -0.008), "x"),
    ("wrist_roll_link", "box", (0.028, 0.030, 0.030), (0.028, 0.0, 0.0), "x"),
    ("wrist_pitch_link", "capsule", (0.0285, 0.023), (0.023, 0.0, 0.0), "x"),
    ("wrist_yaw_link", "box", (0.030, 0.027, 0.030), (0.012, -0.003, 0.0), "x"),
    ("hand_palm_link", "box", (0.0435, 0.021, 0.044), (0.0435, -0.0005, 0.0), "x"),
    ("hand_thumb_0_link", "box", (0.0108, 0.0142, 0.0095), (-0.0007, 0.0142, 0.0), "x"),
    ("hand_thumb_2_link", "capsule", (0.011, 0.0185), (0.0, 0.0225, 0.0), "y"),
    ("hand_middle_0_link", "capsule", (0.013, 0.018), (0.024, 0.001, 0.0), "x"),
    ("hand_middle_1_link", "capsule", (0.011, 0.0185), (0.0225, 0.0, 0.0), "x"),
    ("hand_index_0_link", "capsule", (0.013, 0.018), (0.024, 0.001, 0.0), "x"),
    ("hand_index_1_link", "capsule", (0.011, 0.0185), (0.0225, 0.0, 0.0), "x"),
)
#: (link, half sizes, centre): the torso, pelvis and head only ever brush furniture.
SIM_TRUNK_BOXES: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float]], ...] = (
    ("torso_link", (0.075, 0.108, 0.16), (0.0085, 0.0, 0.151)),
    ("pelvis_contour_link", (0.060, 0.068, 0.0625), (0.0017, 0.0, -0.0899)),
    ("head_link", (0.070, 0.078, 0.103), (0.0038, 0.0, 0.4277)),
)
