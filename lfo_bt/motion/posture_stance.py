"""Where the torso should stand for the arm to take the demonstrated posture (issue 14).

Why: the demonstrated upper-arm and forearm directions ``u``, ``f`` (body frame) and the
robot's *own* segment lengths fix where the wrist is relative to the shoulder:
``wrist ≈ shoulder + L_upper·u + L_fore·f``.  For a hand target known in the world (a handle,
a cup), the codes therefore say where the robot's torso must stand.  The IK's posture task
can only bend the arm: with the hand pinned to its target and the torso where it happens to
stand, the arm has one free turn left (the elbow's swivel), and a shoulder in the wrong place
cannot take the posture at all (measured on the fridge: 26 % / 18 % agreement).  The stance
before an operation is the one place where the base may move freely, so it takes the posture
into account (:func:`posture_stance`, used by :func:`lfo_bt.motion.stance.choose_stance`).

The model here is the robot with its waist upright (the body frame is then the pelvis frame,
turned by the base's yaw) — the stance leaves the waist its range for the motion.  The pelvis
height is fixed on the G1's planar base: a demonstrated reach whose height the robot's
shorter arm cannot match is a mismatch of proportions, reported as ``z_mismatch_m``.  The
shoulder point is held where it is at the zero pose (it moves ~1 cm as the shoulder pitches),
so a stance is placed to within about 2 cm (``tests/test_posture_stance.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.motion.kinematics import RobotKinematics

__all__ = ["ArmGeometry", "PosturePoint", "PostureStance", "arm_geometry", "posture_point", "posture_stance", "posture_mismatch_m"]

#: Yaws tried about the robot's current heading [rad]: ±90° in 2.5° steps.
YAW_SPAN_RAD = math.radians(90.0)
YAW_STEP_RAD = math.radians(2.5)
#: Turning away from the current heading costs like this much wrist mismatch per radian [m/rad]
#: (breaks ties between headings that fit equally; a person faces the work).
YAW_TIE_M_PER_RAD = 0.02


@dataclass(frozen=True)
class ArmGeometry:
    """One arm's proportions with the waist upright: segment lengths [m], the shoulder point in
    the pelvis frame [m], the wrist point in the palm frame [m]."""

    upper_m: float
    fore_m: float
    shoulder_pelvis: np.ndarray
    wrist_palm: np.ndarray


def arm_geometry(kin: RobotKinematics, side: str) -> ArmGeometry:
    """Measured on the kinematic model at the zero pose (the waist upright), which is left as it was."""
    q0 = kin.q()
    b0 = kin.base_q() if kin.base_joints else None
    try:
        kin.set_q(np.zeros_like(q0))
        sh, el, wr = (kin.T_world_frame(f)[:3, 3] for f in kin.segment_point_frames[side])
        T_p = kin.T_world_pelvis()
        T_palm = kin.T_world_frame(kin.palm_frame[side])
        return ArmGeometry(float(np.linalg.norm(el - sh)), float(np.linalg.norm(wr - el)),
                           T_p[:3, :3].T @ (sh - T_p[:3, 3]), T_palm[:3, :3].T @ (wr - T_palm[:3, 3]))
    finally:
        kin.set_q(q0)
        if b0 is not None:
            kin.set_base_q(b0)


@dataclass(frozen=True)
class PosturePoint:
    """A point the arm must reach with a demonstrated posture: where the arm's end must be
    [m, world] and the arm's reach from the shoulder to it the posture implies [m, body frame]."""

    end_world: np.ndarray
    reach_body: np.ndarray


def posture_point(geo: ArmGeometry, target: np.ndarray, tool: Sequence[float], upper: np.ndarray, fore: np.ndarray) -> PosturePoint:
    """A required tool point (3-vector) or tool pose (4×4) with the demonstrated unit directions
    ``upper``, ``fore`` (body frame).  With a pose, the arm's end is the wrist point (the palm's
    orientation is known); with a position only, the tool point itself, the hand taken as a
    continuation of the forearm."""
    u, f = np.asarray(upper, float), np.asarray(fore, float)
    if np.shape(target) == (4, 4):
        T = np.asarray(target, float)
        p_palm = T[:3, 3] - T[:3, :3] @ np.asarray(tool, float)
        return PosturePoint(p_palm + T[:3, :3] @ geo.wrist_palm, geo.upper_m * u + geo.fore_m * f)
    hand_m = float(np.linalg.norm(np.asarray(tool, float) - geo.wrist_palm))
    return PosturePoint(np.asarray(target, float).reshape(3), geo.upper_m * u + (geo.fore_m + hand_m) * f)


@dataclass(frozen=True)
class PostureStance:
    """The base pose (x, y, yaw in the mount's frame) at which the posture's arm ends fit the
    targets best, the mean horizontal misfit left there (the postures disagree among
    themselves or with the targets' layout) and the mean height misfit (proportions) [m]."""

    base_q: np.ndarray
    xy_misfit_m: float
    z_mismatch_m: float


def _rz(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _mount(kin: RobotKinematics) -> tuple[np.ndarray, np.ndarray, float]:
    R, o = kin.T_world_base[:3, :3], kin.T_world_base[:3, 3]
    return R, o, math.atan2(R[1, 0], R[0, 0])


def posture_stance(kin: RobotKinematics, side: str, points: Sequence[PosturePoint], geo: ArmGeometry | None = None) -> PostureStance | None:
    """The planar base pose that puts the shoulder, with the waist upright, where the
    demonstrated postures say it is relative to each point (least squares over the points,
    the heading searched within :data:`YAW_SPAN_RAD` of the current one).  None without points
    or on a fixed mount."""
    if not points or not kin.base_joints:
        return None
    geo = geo or arm_geometry(kin, side)
    R, o, mount_yaw = _mount(kin)
    b_now = kin.base_q()
    z_pelvis = float(kin.T_world_pelvis()[2, 3])
    ends = np.array([p.end_world for p in points])
    reach = np.array([geo.shoulder_pelvis + p.reach_body for p in points])  # pelvis → arm's end, pelvis frame
    best: tuple[float, np.ndarray, float, float] | None = None
    for dyaw in np.arange(-YAW_SPAN_RAD, YAW_SPAN_RAD + 1e-9, YAW_STEP_RAD):
        yaw = mount_yaw + float(b_now[2]) + float(dyaw)
        pel = ends - reach @ _rz(yaw).T  # where the pelvis would stand for each point
        xy = pel[:, :2].mean(axis=0)
        misfit = float(np.mean(np.linalg.norm(pel[:, :2] - xy, axis=1)))
        cost = misfit + YAW_TIE_M_PER_RAD * abs(float(dyaw))
        if best is None or cost < best[0]:
            best = (cost, xy, yaw, misfit)
    assert best is not None
    _, xy, yaw, misfit = best
    b_xy = (R.T @ np.array([xy[0] - o[0], xy[1] - o[1], 0.0]))[:2]
    b_yaw = (yaw - mount_yaw + math.pi) % (2 * math.pi) - math.pi
    z = float(np.mean(np.abs(ends[:, 2] - (z_pelvis + reach[:, 2]))))
    return PostureStance(np.array([b_xy[0], b_xy[1], b_yaw]), misfit, z)


def posture_mismatch_m(kin: RobotKinematics, side: str, points: Sequence[PosturePoint], base_q: Sequence[float], geo: ArmGeometry | None = None) -> float:
    """Mean horizontal distance [m] between where the demonstrated posture would put the arm's
    end, from a shoulder at base pose ``base_q`` (waist upright), and where each point is: how
    far that stance is from letting the arm take the posture."""
    if not points or not kin.base_joints:
        return 0.0
    geo = geo or arm_geometry(kin, side)
    R, o, mount_yaw = _mount(kin)
    b = np.asarray(base_q, float)
    yaw = mount_yaw + float(b[2])
    pelvis = o + R @ np.array([b[0], b[1], 0.0])
    out = []
    for p in points:
        pred = pelvis + _rz(yaw) @ (geo.shoulder_pelvis + p.reach_body)
        out.append(float(np.linalg.norm((pred - p.end_world)[:2])))
    return float(np.mean(out))
