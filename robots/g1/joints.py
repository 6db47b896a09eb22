"""The G1's joints, frames, grasp points and actuator gains: the facts written once.

Every name is the URDF's (``g1_29dof_with_hand_rev_1_0.urdf`` of ``example-robot-data``):
the MuJoCo assembly (:mod:`robots.g1.mjcf`) and the kinematics (placo, through
:class:`lfo_bt.robot.RobotDescription`) meet on those names alone.  Numbers cite
``robots/g1/NOTES.md``, where they were measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_bt.robot import BaseLimits, JointCaps

__all__ = [
    "URDF_NAME",
    "SIDES",
    "WAIST_JOINTS",
    "ARM_JOINTS",
    "HAND_JOINTS",
    "BASE_JOINTS",
    "CONTROLLED_JOINTS",
    "PALM_FRAME",
    "PALM_BODY",
    "BODY_FRAME",
    "SEGMENT_POINT_FRAMES",
    "SEGMENT_TASK_FRAMES",
    "HAND_BODIES",
    "GRASP_POINTS",
    "PALM_NORMAL",
    "JOINT_CAPS",
    "BASE_LIMITS",
    "IK_RESTART_SEEDS",
    "STANDING_PELVIS_HEIGHT_M",
    "Gains",
    "joint_group",
    "actuator_gains",
    "BASE_GAINS",
    "hand_closure_targets",
]

URDF_NAME = "g1_29dof_with_hand_rev_1_0.urdf"
SIDES: tuple[str, str] = ("right", "left")
#: Pelvis origin above the floor when standing [m] (NOTES: "put it at z ≈ 0.793 m").
STANDING_PELVIS_HEIGHT_M = 0.793

WAIST_JOINTS: tuple[str, ...] = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")
#: The 7 arm joints of each side, shoulder to wrist.
ARM_JOINTS: dict[str, tuple[str, ...]] = {s: tuple(f"{s}_{j}_joint" for j in _ARM) for s in SIDES}
_HAND = ("thumb_0", "thumb_1", "thumb_2", "middle_0", "middle_1", "index_0", "index_1")
#: The 7 Dex3 finger joints of each side: commanded by grasp leaves, never by the IK.
HAND_JOINTS: dict[str, tuple[str, ...]] = {s: tuple(f"{s}_hand_{j}_joint" for j in _HAND) for s in SIDES}
#: The planar base of the mobile mount (not in the URDF: added under the pelvis), in the
#: mount's frame: forward slide [m], sideways slide [m], turn about the vertical [rad].
BASE_JOINTS: tuple[str, str, str] = ("base_x", "base_y", "base_yaw")
#: Waist + left arm + right arm: what the IK and the timing layer drive on a fixed mount.
CONTROLLED_JOINTS: tuple[str, ...] = WAIST_JOINTS + ARM_JOINTS["left"] + ARM_JOINTS["right"]

#: Palm frame: x along the fingers, y the palm normal (fingers curl toward +y on the right
#: hand, −y on the left), z the spread axis (index on top).  At the zero pose it has the
#: world's orientation (NOTES, "Palm frame").
PALM_FRAME: dict[str, str] = {s: f"{s}_hand_palm_link" for s in SIDES}
PALM_BODY = PALM_FRAME  # MuJoCo keeps the fixed-joint palm as a body (fusestatic off)
#: The posture frame: x forward, y the robot's left, z up; moves with the 3 waist joints.
BODY_FRAME = "torso_link"
#: Shoulder, elbow and wrist points: upper arm = shoulder → elbow, forearm = elbow → wrist,
#: exactly like the Kinect segments.
SEGMENT_POINT_FRAMES: dict[str, tuple[str, str, str]] = {
    s: (f"{s}_shoulder_roll_link", f"{s}_elbow_link", f"{s}_wrist_pitch_link") for s in SIDES
}
#: The link that carries each segment's distal end (where a posture task acts).
SEGMENT_TASK_FRAMES: dict[str, tuple[str, str]] = {s: (f"{s}_shoulder_yaw_link", f"{s}_elbow_link") for s in SIDES}
#: Bodies whose contacts count as "the hand touches something" (palm, fingers, and the
#: wrist-yaw link the palm is bolted to).
HAND_BODIES: dict[str, tuple[str, ...]] = {
    s: (f"{s}_wrist_yaw_link", PALM_BODY[s]) + tuple(j.replace("_joint", "_link") for j in HAND_JOINTS[s]) for s in SIDES
}

#: Grasp points that worked in MuJoCo, in each palm frame [m] (NOTES, "Grasp points"): the
#: left palm is mirrored (its fingers curl toward −y).
GRASP_POINTS: dict[str, dict[str, tuple[float, float, float]]] = {
    "cup": {"right": (0.085, 0.052, 0.0), "left": (0.085, -0.052, 0.0)},
    "bar": {"right": (0.08, 0.035, 0.0), "left": (0.08, -0.035, 0.0)},
}
PALM_NORMAL: dict[str, tuple[float, float, float]] = {"right": (0.0, 1.0, 0.0), "left": (0.0, -1.0, 0.0)}

# --- planning caps ----------------------------------------------------------------------
# The URDF's velocities (20–37 rad/s) are motor no-load speeds, far beyond what a position-
# controlled arm near a cup should do, and the URDF has no accelerations at all.  We plan
# with conservative caps per joint group; they are the numbers toppra and ruckig enforce.
# Accelerations: an arm link of ~1.5 kg at 0.25 m needs ~0.4 N·m extra at 4 rad/s² – far
# below the 25 N·m actuators – so tracking, not torque, is what limits; jerk ≈ 10× accel.
JOINT_CAPS: dict[str, JointCaps] = {
    "waist": JointCaps(1.0, 2.0, 20.0),
    "arm": JointCaps(2.0, 4.0, 40.0),
    "wrist": JointCaps(3.0, 6.0, 60.0),
    "hand": JointCaps(3.0, 10.0, 100.0),
}

#: The G1's walking limits as its locomotion controller takes them (NOTES, "A planar mobile
#: base"): ≤ 0.3 m/s forward and sideways, ≤ 0.6 rad/s turning; accelerations a person's
#: gentle step start (0.5 m/s², 1 rad/s²); force limits of the base actuators, so that a
#: door pull (20 N at the palm) moves the base millimetres and contact can push it back.
BASE_LIMITS = BaseLimits(
    velocity=(0.3, 0.3, 0.6),
    acceleration=(0.5, 0.5, 1.0),
    jerk=(5.0, 5.0, 10.0),
    force=(150.0, 150.0, 40.0),
    position=((-1.5, 1.5), (-1.5, 1.5), (-math.pi, math.pi)),
)


def joint_group(joint: str) -> str:
    """The planning-cap group of a joint (a key of :data:`JOINT_CAPS`)."""
    if joint.startswith("waist"):
        return "waist"
    if "_hand_" in joint:
        return "hand"
    if "wrist" in joint:
        return "wrist"
    return "arm"


#: Canonical right-arm IK restart seeds [rad] (shoulder pitch, roll, yaw, elbow); the left
#: arm uses the mirror image (roll and yaw negated).
IK_RESTART_SEEDS: tuple[tuple[float, float, float, float], ...] = (
    (-0.6, -0.3, 0.0, 0.4),  # forward and a little out
    (-1.2, -0.1, 0.3, 1.2),  # raised forward, elbow bent
    (0.2, -0.7, 0.6, 1.5),  # out to the side, forearm across
)


# --- actuators (MuJoCo) ---------------------------------------------------------------------
@dataclass(frozen=True)
class Gains:
    """A position actuator: stiffness, damping, symmetric force limit, joint armature."""

    kp: float  # [N·m/rad] or [N/m]
    kv: float  # [N·m·s/rad] or [N·s/m]
    force: float  # [N·m] or [N]
    armature: float  # [kg·m²] or [kg]


def actuator_gains(joint: str) -> Gains | None:
    """Position-actuator gains per joint (NOTES, "What it took": measured to hold a cup and pull a door)."""
    if joint.startswith("waist"):
        return Gains(400.0, 20.0, 88.0 if "yaw" in joint else 35.0, 0.05)
    if any(k in joint for k in ("shoulder", "elbow")):
        return Gains(200.0, 8.0, 25.0, 0.03)
    if "wrist_roll" in joint:
        return Gains(60.0, 1.5, 5.0, 0.01)
    if "wrist" in joint:
        return Gains(40.0, 1.5, 5.0, 0.01)
    if "thumb_0" in joint:
        return Gains(4.0, 0.05, 2.45, 0.002)
    if "_hand_" in joint:
        return Gains(3.0, 0.05, 1.4, 0.002)
    return None


#: The planar base's position actuators, force-limited so contact beyond the limit pushes
#: the robot back.  Stiffer than the prototype's 3000 N/m, 300 N·m/rad (NOTES, "A planar
#: mobile base"): with those the reaction of the arm's own swings moved the base 9 mm and
#: 2.6° during a sponge grasp, and the fingers never stalled (NOTES, "Base gains kept").
#: Damping near critical for the 20 kg upper body (kv ≈ 2·√(kp·m)) and ~0.7 kg·m² about z.
BASE_GAINS: dict[str, Gains] = {
    "base_x": Gains(20000.0, 1200.0, BASE_LIMITS.force[0], 0.0),
    "base_y": Gains(20000.0, 1200.0, BASE_LIMITS.force[1], 0.0),
    "base_yaw": Gains(2000.0, 80.0, BASE_LIMITS.force[2], 0.0),
}

#: Closed-hand finger angles [rad] for the right hand; the left hand is mirrored (sign flip).
#: thumb_0 stays at 0: it only tilts the thumb's plane (NOTES, "Right hand closing
#: directions").  Targets past the point where fingers meet the object are fine: the
#: torque limit caps the squeeze.
_RIGHT_CLOSED = {
    "thumb_0": 0.0,
    "thumb_1": -0.9,
    "thumb_2": -1.6,
    "middle_0": 1.45,
    "middle_1": 1.6,
    "index_0": 1.45,
    "index_1": 1.6,
}


def hand_closure_targets(side: str, closure: float) -> dict[str, float]:
    """Finger joint targets [rad] for a hand closure in 0 (open) .. 1 (closed).

    The left hand's joint ranges are the mirror image of the right's, so its targets are the
    right's with the sign flipped.
    """
    if side not in SIDES:
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    c = min(max(float(closure), 0.0), 1.0)
    sign = 1.0 if side == "right" else -1.0
    return {f"{side}_hand_{k}_joint": sign * c * v for k, v in _RIGHT_CLOSED.items()}
