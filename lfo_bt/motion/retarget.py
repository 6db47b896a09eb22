"""Retargeting what the body cannot do: execute a demonstrated extent as far as it safely goes.

Why: a person opens a fridge 80–110°; the robot's reach (even with its base), its joint
limits and the door swinging into its own idle arm cap what it can do.  A path whose last
waypoints are out of reach must not become "no motion": the reachable, safe prefix is
executed, and the report says what was asked, what was done and why
(``report.retargeted``: ``{task, demonstrated, executed, why}``).

Two cuts, both on the planned joint path:

* **reach** — :meth:`lfo_bt.motion.ik.WholeBodyIK.solve_path_prefix` stops at the first
  waypoint the IK cannot reach (or a branch jump);
* **clearance** — :func:`swept_panel_clearance` stops at the first waypoint where a swinging
  door's panel would come closer than a margin to the robot's trunk or idle arm (parts the
  IK's collision model does not know about the door).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from lfo_bt.motion.kinematics import RobotKinematics

__all__ = ["Retargeted", "PANEL_CLEARANCE_M", "MIN_SHARE", "body_points", "panel_distance", "swept_panel_clearance"]

#: The door panel must stay this far from the robot's trunk and idle arm [m].
PANEL_CLEARANCE_M = 0.06
#: A retargeted motion shorter than this share of the demonstrated extent is not worth
#: executing as the task (the caller fails instead).
MIN_SHARE = 0.2


@dataclass(frozen=True)
class Retargeted:
    """One retargeting, as the report shows it: what was demonstrated, what is executed, why.
    Extents in the task's own unit (degrees for a door, metres for a drawer)."""

    task: str
    demonstrated: float
    executed: float
    unit: str
    why: str

    def as_dict(self) -> dict:
        d = asdict(self)
        d["demonstrated"] = round(self.demonstrated, 4)
        d["executed"] = round(self.executed, 4)
        return d


def body_points(kin: RobotKinematics, idle_side: str) -> np.ndarray:
    """World points of the trunk and the idle arm at the model's configuration (k × 3) [m]:
    torso and pelvis origins, and the idle arm's elbow, wrist, palm and a fingertip point."""
    d = kin.description
    frames = [d.body_frame, "pelvis", *kin.segment_point_frames[idle_side][1:], kin.palm_frame[idle_side]]
    pts = [kin.T_world_frame(f)[:3, 3] for f in frames]
    pts.append(kin.p_world_tool(idle_side, (0.15, 0.0, 0.0)))  # the fingertips, 15 cm along the palm
    return np.array(pts)


def panel_distance(points: np.ndarray, hinge: np.ndarray, edge: np.ndarray, axis: np.ndarray) -> float:
    """Smallest distance from ``points`` to a door panel (the segment hinge → free edge, swept
    along the hinge ``axis``), measured normal to the axis [m]."""
    a = axis / np.linalg.norm(axis)
    P = points - np.outer((points - hinge) @ a, a)  # onto the plane through the hinge normal to the axis
    e = edge - hinge - a * float((edge - hinge) @ a)
    L2 = float(e @ e)
    s = np.clip((P - hinge) @ e / L2, 0.0, 1.0)
    return float(np.min(np.linalg.norm(P - (hinge + np.outer(s, e)), axis=1)))


def swept_panel_clearance(
    kin: RobotKinematics,
    Q: np.ndarray,
    names: Sequence[str],
    idle_side: str,
    hinge: Sequence[float],
    axis: Sequence[float],
    edge_points: Sequence[np.ndarray],
    clearance: float = PANEL_CLEARANCE_M,
) -> int:
    """How many rows of the joint path ``Q`` (columns ``names``) keep the door panel — hinge
    to ``edge_points[i]``, the free edge's position when the hand is at waypoint ``i`` —
    ``clearance`` [m] from the robot's trunk and ``idle_side`` arm.  ``len(Q)`` when all do."""
    h, a = np.asarray(hinge, float), np.asarray(axis, float)
    for i, row in enumerate(Q):
        kin.set_q(dict(zip(names, row)))
        if panel_distance(body_points(kin, idle_side), h, np.asarray(edge_points[i], float), a) < clearance:
            return i
    return len(Q)


#: While a door swings, the base steps away until the panel is this far from the body [m]
#: (more than :data:`PANEL_CLEARANCE_M`, so the clearance cut does not end the swing).
STEP_AWAY_CLEARANCE_M = 0.14


def _closest_on_panel(points: np.ndarray, hinge: np.ndarray, edge: np.ndarray, axis: np.ndarray) -> tuple[int, np.ndarray, float]:
    """(index of the closest point, the away direction normal to the axis, its distance)."""
    a = axis / np.linalg.norm(axis)
    P = points - np.outer((points - hinge) @ a, a)
    e = edge - hinge - a * float((edge - hinge) @ a)
    s = np.clip((P - hinge) @ e / float(e @ e), 0.0, 1.0)
    D = P - (hinge + np.outer(s, e))
    d = np.linalg.norm(D, axis=1)
    k = int(np.argmin(d))
    away = D[k] / d[k] if d[k] > 1e-9 else np.cross(a, e) / np.linalg.norm(np.cross(a, e))
    return k, away, float(d[k])


def step_away_goal(
    kin: RobotKinematics,
    idle_side: str,
    hinge: Sequence[float],
    axis: Sequence[float],
    edge: np.ndarray,
    clearance: float = STEP_AWAY_CLEARANCE_M,
) -> np.ndarray:
    """Where the planar base should stand (x, y, yaw in the mount's frame) so the door panel
    (hinge → ``edge``) stays ``clearance`` [m] from the trunk and the idle arm: the base now,
    moved straight away from the panel by what is missing.  The arm's hand task keeps the
    handle; the IK trades the two."""
    b = kin.base_q()
    if not len(b):
        return b
    k, away, d = _closest_on_panel(body_points(kin, idle_side), np.asarray(hinge, float), np.asarray(edge, float), np.asarray(axis, float))
    if d >= clearance:
        return b
    R = kin.T_world_base[:3, :3]
    step_mount = R.T @ (away * (clearance - d))
    return b + np.array([step_mount[0], step_mount[1], 0.0])
