"""Cartesian hand paths: straight-line pose interpolation for approach/retreat moves.

Why: robots/g1/NOTES.md records that straight *joint-space* moves from home knock the cup over, and that
moving and rotating at once swept the fingers through a door handle.  Motions near objects
are therefore planned as Cartesian paths – here, a straight line in position with a
spherical-linear blend of orientation, sampled finely enough that IK of consecutive
waypoints stays on one branch – and then solved waypoint by waypoint
(:meth:`lfo_bt.motion.ik.WholeBodyIK.solve_path`) and timed (:mod:`lfo_bt.motion.timing`).

Example::

    from lfo_bt.motion.cartesian import interpolate_poses
    poses = interpolate_poses(T_world_pregrasp, T_world_grasp, max_step_m=0.01)
    targets = [[HandTarget.from_pose("right", T, GRASP_POINT_CUP["right"])] for T in poses]
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["interpolate_poses", "slerp_rotation", "offset_pose"]


def _log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a rotation matrix."""
    c = max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0))
    angle = math.acos(c)
    if angle < 1e-9:
        return np.zeros(3)
    if math.pi - angle < 1e-6:
        # near π: axis from the largest diagonal entry of (R + I) / 2
        M = (R + np.eye(3)) / 2.0
        i = int(np.argmax(np.diag(M)))
        axis = M[:, i] / math.sqrt(max(M[i, i], 1e-12))
        return axis / np.linalg.norm(axis) * angle
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2.0 * math.sin(angle))
    return w * angle


def _exp_so3(w: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(w))
    if angle < 1e-12:
        return np.eye(3)
    k = w / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def slerp_rotation(R_a: np.ndarray, R_b: np.ndarray, s: float) -> np.ndarray:
    """Rotation a fraction ``s`` ∈ [0, 1] of the way from ``R_a`` to ``R_b`` (shortest arc)."""
    return R_a @ _exp_so3(s * _log_so3(R_a.T @ R_b))


def interpolate_poses(
    T_a: np.ndarray,
    T_b: np.ndarray,
    max_step_m: float = 0.01,
    max_step_rad: float = math.radians(5.0),
    min_points: int = 2,
) -> list[np.ndarray]:
    """Poses from ``T_a`` to ``T_b`` (both included): straight line, slerped orientation.

    The number of points is chosen so that no step exceeds ``max_step_m`` [m] nor
    ``max_step_rad`` [rad]; fine steps keep consecutive IK solutions on one branch.
    """
    T_a, T_b = np.asarray(T_a, float), np.asarray(T_b, float)
    if T_a.shape != (4, 4) or T_b.shape != (4, 4):
        raise ValueError("poses must be 4×4")
    if max_step_m <= 0 or max_step_rad <= 0:
        raise ValueError("step sizes must be positive")
    dist = float(np.linalg.norm(T_b[:3, 3] - T_a[:3, 3]))
    angle = float(np.linalg.norm(_log_so3(T_a[:3, :3].T @ T_b[:3, :3])))
    n = max(min_points, 1 + int(math.ceil(max(dist / max_step_m, angle / max_step_rad) - 1e-9)))
    out = []
    for s in np.linspace(0.0, 1.0, n):
        T = np.eye(4)
        T[:3, :3] = slerp_rotation(T_a[:3, :3], T_b[:3, :3], float(s))
        T[:3, 3] = (1 - s) * T_a[:3, 3] + s * T_b[:3, 3]
        out.append(T)
    return out


def offset_pose(T_world_tool: np.ndarray, offset_tool: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    """``T_world_tool`` moved by ``offset_tool`` [m] expressed in its own axes (e.g. a
    pre-grasp standoff: ``offset_pose(T_grasp, (-0.08, 0, 0))`` backs off along the fingers)."""
    T = np.array(T_world_tool, float)
    T[:3, 3] = T[:3, 3] + T[:3, :3] @ np.asarray(offset_tool, float)
    return T
