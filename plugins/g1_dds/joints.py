"""Where each URDF joint sits in the G1's DDS messages, and the gains we command it with.

Motor slots of ``LowCmd_``/``LowState_`` for the 29-DoF G1 (Unitree's joint index):
0–5 left leg, 6–11 right leg, 12–14 waist yaw/roll/pitch, 15–21 left arm, 22–28 right arm
(shoulder pitch, roll, yaw, elbow, wrist roll, pitch, yaw), 29 unused on the robot — the
arm-SDK topic reads its ``q`` as the blend weight — and 30–34 spare.  A Dex3 hand has 7
motors in its own messages: thumb 0–2, middle 0–1, index 0–1 (our ``HAND_JOINTS`` order).

Gains are the ones the MuJoCo scene's position actuators use (``robots.g1.joints``), so a run over
DDS and a run in MuJoCo command the same stiffness; one place reads them.
"""

from __future__ import annotations

from dataclasses import dataclass

from lfo_bt.motion.kinematics import ARM_JOINTS, CONTROLLED_JOINTS, HAND_JOINTS, WAIST_JOINTS, joint_limits

__all__ = ["BODY_SLOTS", "SLOT_OF", "HAND_ORDER", "Gains", "gains", "torque_limit", "dex3_mode", "ALL_COMMANDED"]

_LEGS = tuple(f"{s}_{j}_joint" for s in ("left", "right") for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll"))
#: URDF joint name of each body motor slot 0–28.
BODY_SLOTS: tuple[str, ...] = _LEGS + WAIST_JOINTS + ARM_JOINTS["left"] + ARM_JOINTS["right"]
SLOT_OF: dict[str, int] = {n: i for i, n in enumerate(BODY_SLOTS)}
#: Dex3 motor order per hand (index in HandCmd_.motor_cmd) = our HAND_JOINTS order.
HAND_ORDER: dict[str, tuple[str, ...]] = {s: HAND_JOINTS[s] for s in ("left", "right")}
#: Every joint the backend commands: waist + arms (body slots) and both hands.
ALL_COMMANDED: tuple[str, ...] = CONTROLLED_JOINTS + HAND_JOINTS["left"] + HAND_JOINTS["right"]


@dataclass(frozen=True)
class Gains:
    kp: float  # [N m/rad]
    kd: float  # [N m s/rad]
    tau_max: float  # [N m] motor torque limit (symmetric)


def gains(joint: str) -> Gains:
    """Command gains and torque limit of ``joint`` — the scene's actuator values (G1-NOTES)."""
    from robots.g1.joints import actuator_gains as _gains  # the one table of G1 gains (robots/g1)

    g = _gains(joint)
    if g is None:
        raise KeyError(f"no gains for joint {joint!r}")
    return Gains(g.kp, g.kv, g.force)


def torque_limit(joint: str) -> float:
    """The smaller of the URDF effort limit and the actuator's torque limit [N m]."""
    return min(gains(joint).tau_max, joint_limits([joint])[joint].effort)


def dex3_mode(motor_index: int, enable: bool = True) -> int:
    """Dex3 motor ``mode`` byte: id in bits 0–3, status in bits 4–6 (1 = servo), timeout bit 7 (0)."""
    return (motor_index & 0x0F) | ((0x01 if enable else 0x00) << 4)
