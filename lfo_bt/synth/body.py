"""A person's upper body for the synthetic demonstrator: segment lengths, stance and arm IK.

Segment lengths are fractions of stature after Winter (*Biomechanics and Motor Control of
Human Movement*, Fig. 4.1): shoulder height 0.818 H, upper arm 0.186 H, forearm 0.146 H,
hand 0.108 H, shoulder width 0.259 H, hip width 0.191 H.  The arm is a 2-link chain solved
analytically: the elbow lies on the circle of points at upper-arm length from the shoulder
and forearm length from the wrist, and the *swivel* angle picks the point on it — measured
from straight down, turned outward, as people hold their elbows (20–40°).

Everything is in the world frame [m], z up; joint names are the Azure Kinect ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Anthropometry", "Stance", "arm_ik", "skeleton", "rest_hand"]

#: Azure Kinect joints the synthesizer writes, in SDK order (see ``AZURE_KINECT_JOINTS``).
_UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Anthropometry:
    """Segment lengths of one person [m], from stature ``height`` [m] (Winter's ratios)."""

    height: float = 1.70

    @property
    def upper_arm(self) -> float:
        return 0.186 * self.height

    @property
    def forearm(self) -> float:
        return 0.146 * self.height

    @property
    def hand(self) -> float:
        """Wrist to the palm centre (the HAND joint) [m]; the fingertips are twice as far."""
        return 0.054 * self.height

    @property
    def shoulder_half_width(self) -> float:
        return 0.129 * self.height

    @property
    def hip_half_width(self) -> float:
        return 0.0955 * self.height

    @property
    def pelvis_height(self) -> float:
        return 0.53 * self.height

    @property
    def shoulder_height(self) -> float:
        return 0.818 * self.height

    @property
    def reach(self) -> float:
        """Shoulder to palm centre with the arm straight [m]."""
        return self.upper_arm + self.forearm + self.hand


@dataclass(frozen=True)
class Stance:
    """Where the person stands and how the trunk is held at one instant."""

    pelvis_xy: tuple[float, float]
    yaw: float  #: facing direction, about world z [rad]
    lean: float = 0.0  #: forward trunk pitch about the hips [rad]
    twist: float = 0.0  #: trunk yaw relative to the pelvis [rad]


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def trunk(body: Anthropometry, stance: Stance) -> dict[str, np.ndarray]:
    """Pelvis, spine, neck, head, clavicles, shoulders and legs for a stance [m, world]."""
    H = body.height
    pelvis = np.array([stance.pelvis_xy[0], stance.pelvis_xy[1], body.pelvis_height])
    R_pelvis = _rot_z(stance.yaw)
    R_trunk = R_pelvis @ _rot_z(stance.twist) @ _rot_y(stance.lean)  # lean: pitch forward (x down)
    up = body.shoulder_height - body.pelvis_height  # pelvis → shoulder line

    def t(x: float, y: float, z: float) -> np.ndarray:  # trunk-local (x fwd, y left, z up) → world
        return pelvis + R_trunk @ np.array([x, y, z])

    def p(x: float, y: float, z: float) -> np.ndarray:  # pelvis-local, not leaning (legs)
        return pelvis + R_pelvis @ np.array([x, y, z])

    sw = body.shoulder_half_width
    j = {
        "PELVIS": pelvis.copy(),
        "SPINE_NAVEL": t(0.012 * H, 0.0, 0.105 * H),
        "SPINE_CHEST": t(0.0, 0.0, 0.235 * H),
        "NECK": t(-0.005 * H, 0.0, up + 0.03 * H),
        "CLAVICLE_LEFT": t(0.0, 0.025 * H, up - 0.012 * H),
        "CLAVICLE_RIGHT": t(0.0, -0.025 * H, up - 0.012 * H),
        "SHOULDER_LEFT": t(-0.01 * H, sw, up),
        "SHOULDER_RIGHT": t(-0.01 * H, -sw, up),
        "HEAD": t(0.01 * H, 0.0, up + 0.11 * H),
        "NOSE": t(0.06 * H, 0.0, up + 0.10 * H),
        "EYE_LEFT": t(0.05 * H, 0.018 * H, up + 0.115 * H),
        "EYE_RIGHT": t(0.05 * H, -0.018 * H, up + 0.115 * H),
        "EAR_LEFT": t(0.0, 0.04 * H, up + 0.105 * H),
        "EAR_RIGHT": t(0.0, -0.04 * H, up + 0.105 * H),
    }
    hw = body.hip_half_width
    for side, s in (("LEFT", 1.0), ("RIGHT", -1.0)):
        j[f"HIP_{side}"] = p(0.0, s * hw, -0.02 * H)
        j[f"KNEE_{side}"] = p(0.01 * H, s * hw, -0.245 * H)
        j[f"ANKLE_{side}"] = p(0.0, s * hw, -0.49 * H)
        j[f"FOOT_{side}"] = p(0.08 * H, s * hw, -0.52 * H)
    return j


def arm_ik(shoulder: np.ndarray, hand: np.ndarray, body: Anthropometry, outward: np.ndarray,
           swivel: float, forward: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist [m, world] placing the palm centre at ``hand``.

    The forearm and hand are one straight link (wrist on the elbow→hand line); a target out
    of reach is pulled in to 99.5 % of full reach along the shoulder→hand line, as a person
    who cannot reach further would stop there.  ``swivel`` [rad] turns the elbow from
    straight down toward ``outward`` (the side the elbow points to).  "Down" is blended with
    "backward" (−``forward``) so the reference stays defined — and the elbow stays put —
    when the arm hangs straight down, where pure down is parallel to the arm.
    """
    L1, L2 = body.upper_arm, body.forearm + body.hand
    d = hand - shoulder
    D = float(np.linalg.norm(d))
    n = d / D
    D = min(max(D, abs(L1 - L2) + 1e-3), 0.995 * (L1 + L2))
    a = (L1 * L1 - L2 * L2 + D * D) / (2 * D)  # along n from the shoulder to the circle centre
    r = math.sqrt(max(L1 * L1 - a * a, 0.0))
    ref = -_UP if forward is None else -_UP - 0.5 * forward
    down = ref - float(ref @ n) * n
    if np.linalg.norm(down) < 1e-6:  # arm along the reference: any horizontal one
        down = outward - float(outward @ n) * n
    down /= np.linalg.norm(down)
    side = np.cross(n, down)
    if side @ outward < 0:
        side = -side
    elbow = shoulder + a * n + r * (math.cos(swivel) * down + math.sin(swivel) * side)
    reach_hand = shoulder + D * n
    wrist = elbow + (reach_hand - elbow) * (body.forearm / L2)
    return elbow, wrist


def rest_hand(body: Anthropometry, stance: Stance, side: str, forward: float = 0.05) -> np.ndarray:
    """Palm centre of a relaxed hanging arm [m, world]: below the shoulder, a little forward."""
    j = trunk(body, stance)
    s = 1.0 if side == "left" else -1.0
    R = _rot_z(stance.yaw)
    drop = body.upper_arm + body.forearm + body.hand
    return j[f"SHOULDER_{side.upper()}"] + R @ np.array([forward, s * 0.03, -0.97 * drop])


def skeleton(body: Anthropometry, stance: Stance, hands: dict[str, np.ndarray],
             swivels: dict[str, float]) -> dict[str, np.ndarray]:
    """All 32 joints [m, world] for a stance and palm-centre targets of both hands."""
    j = trunk(body, stance)
    R = _rot_z(stance.yaw + stance.twist)
    H = body.height
    for side, s in (("left", 1.0), ("right", -1.0)):
        S = side.upper()
        shoulder = j[f"SHOULDER_{S}"]
        outward = R @ np.array([0.0, s, 0.0])
        elbow, wrist = arm_ik(shoulder, hands[side], body, outward, swivels[side], R @ np.array([1.0, 0.0, 0.0]))
        hand = wrist + (wrist - elbow) / np.linalg.norm(wrist - elbow) * body.hand
        fwd = (hand - wrist) / np.linalg.norm(hand - wrist)
        thumb_dir = np.cross(fwd, _UP) * (-s)
        if np.linalg.norm(thumb_dir) < 1e-6:
            thumb_dir = R @ np.array([1.0, 0.0, 0.0])
        thumb_dir /= np.linalg.norm(thumb_dir)
        j[f"ELBOW_{S}"], j[f"WRIST_{S}"], j[f"HAND_{S}"] = elbow, wrist, hand
        j[f"HANDTIP_{S}"] = hand + fwd * 0.05 * H
        j[f"THUMB_{S}"] = wrist + fwd * 0.03 * H + thumb_dir * 0.025 * H
    return j
