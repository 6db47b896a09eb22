"""Choosing where to stand before an operation, and walking there.

Why: a walking robot does not manipulate from wherever it happens to be.  Before an
operation it picks a base pose from which the whole operation is reachable — the grasp,
every waypoint, the release — walks there, and then manipulates with its base nearly still
(the whole-body IK keeps it heavily weighted).  The kitchen's furniture may stand 8 cm
further away, the robot may start turned 15°: the stance absorbs both.

How (:func:`choose_stance`): a stance is good when every required tool point is reached by
the arm and waist alone (base masked) with a reach margin — the point pushed
:data:`REACH_MARGIN_M` further from the shoulder, so the real, oriented grasp has room.
Candidates are tried cheapest walk first: where the robot stands; the base poses the
whole-body IK itself finds for each point (base free, lightly weighted); their mean; then a
ring of steps toward and around the points.  :func:`walk_plan` times the walk with ruckig
under the walking limits.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfo_bt.motion.ik import HandTarget, IKOptions, solve_ik
from lfo_bt.motion.kinematics import RobotKinematics
from lfo_bt.motion.online import JerkLimitedTrajectory, plan_point_to_point

__all__ = ["REACH_MARGIN_M", "StanceChoice", "choose_stance", "walk_plan", "walk_cost"]

#: A required point must be reachable this much further out [m] (room for the grasp's
#: orientation and the approach).
REACH_MARGIN_M = 0.04
#: A point counts as reached within this distance [m].
REACH_TOLERANCE_M = 0.01
#: Turning costs like walking this far per radian [m/rad] when candidates are ranked.
YAW_COST_M_PER_RAD = 0.3
#: Steps tried in the ring search [m] and turns [rad].
RING_STEPS_M = (0.06, 0.12, 0.18, 0.25)
RING_TURNS_RAD = (0.0, 0.2, -0.2)

_CHECK = IKOptions(
    max_iterations=60, polish_iterations=20, posture_seed_iterations=0, restarts=1,
    position_tolerance=REACH_TOLERANCE_M, raise_on_failure=False, move_base=False,
)


@dataclass(frozen=True)
class StanceChoice:
    """The base pose chosen (x, y, yaw in the mount's frame), how it was found, and how far
    each required point ends from the hand there [m]."""

    base_q: np.ndarray
    source: str  # "here", "ik", "mean", "ring", or "none" (no candidate reaches everything)
    residuals_m: tuple[float, ...]
    candidates_tried: int

    @property
    def feasible(self) -> bool:
        return self.source != "none"


def walk_cost(a: np.ndarray, b: np.ndarray) -> float:
    """Walking distance plus turning, in metres, between two base poses."""
    d = b - a
    return float(math.hypot(d[0], d[1]) + YAW_COST_M_PER_RAD * abs((d[2] + math.pi) % (2 * math.pi) - math.pi))


def _with_margin(kin: RobotKinematics, side: str, p: np.ndarray) -> np.ndarray:
    shoulder = kin.T_world_frame(kin.segment_point_frames[side][0])[:3, 3]
    d = p - shoulder
    n = float(np.linalg.norm(d))
    return p if n < 1e-6 else p + REACH_MARGIN_M * d / n


def _residuals(kin: RobotKinematics, side: str, points: Sequence[np.ndarray], tool: Sequence[float], q_arm: np.ndarray) -> list[float]:
    out = []
    for p in points:
        kin.set_q(q_arm)
        res = solve_ik(kin, [HandTarget(side, _with_margin(kin, side, p), "none", p_palm_tool=tuple(tool))], options=_CHECK)
        out.append(res.hands[side].position_error)
        if out[-1] > REACH_TOLERANCE_M:
            break  # one miss rules the candidate out
    return out


def choose_stance(
    kin: RobotKinematics,
    side: str,
    points_world: Sequence[Sequence[float]],
    p_palm_tool: Sequence[float],
    max_candidates: int = 40,
) -> StanceChoice:
    """The cheapest base pose from which ``side``'s tool point reaches every point (with the
    reach margin), starting from the model's current base and arm configuration.  Leaves the
    model at its starting configuration."""
    if not kin.base_joints:
        raise ValueError("choose_stance needs a mobile-mount model")
    pts = [np.asarray(p, float).reshape(3) for p in points_world]
    b0, q0 = kin.base_q(), kin.q()
    tried: list[np.ndarray] = []

    def ok(b: np.ndarray) -> tuple[bool, list[float]]:
        kin.set_base_q(b)
        r = _residuals(kin, side, pts, p_palm_tool, q0)
        tried.append(b)
        return len(r) == len(pts) and max(r) <= REACH_TOLERANCE_M, r

    def done(b: np.ndarray, src: str, r: list[float]) -> StanceChoice:
        kin.set_base_q(b0)
        kin.set_q(q0)
        return StanceChoice(np.asarray(b, float), src, tuple(r), len(tried))

    good, r = ok(b0)
    if good:
        return done(b0, "here", r)
    # the whole-body IK's own answer per point: the base, lightly weighted, moves as needed
    free = dataclasses.replace(_CHECK, move_base=True, base_regularization=1e-3, restarts=2)
    ik_bases = []
    for p in pts:
        kin.set_base_q(b0)
        kin.set_q(q0)
        res = solve_ik(kin, [HandTarget(side, _with_margin(kin, side, p), "none", p_palm_tool=tuple(p_palm_tool))], options=free)
        if res.reached:
            ik_bases.append(res.base_q.copy())
    candidates = sorted(ik_bases, key=lambda b: -walk_cost(b0, b))  # the point that needs the most walking first
    if ik_bases:
        candidates.append(np.mean(ik_bases, axis=0))
    # a ring toward and around the points' centroid, in the mount's frame
    kin.set_base_q(b0)
    c = np.mean(pts, axis=0)
    R = kin.T_world_base[:3, :3]
    pelvis = kin.T_world_pelvis()[:3, 3]
    toward = R.T @ (c - pelvis)
    toward = toward[:2] / max(1e-9, float(np.linalg.norm(toward[:2])))
    side_dir = np.array([-toward[1], toward[0]])
    ring = []
    for step in RING_STEPS_M:
        for d in (toward, -toward, side_dir, -side_dir, (toward + side_dir) / math.sqrt(2), (toward - side_dir) / math.sqrt(2)):
            for turn in RING_TURNS_RAD:
                ring.append(b0 + np.array([step * d[0], step * d[1], turn]))
    ring.sort(key=lambda b: walk_cost(b0, b))
    for label, group in (("ik", candidates[:-1] if ik_bases else []), ("mean", candidates[-1:] if ik_bases else []), ("ring", ring)):
        for b in group:
            if len(tried) >= max_candidates:
                break
            good, r = ok(b)
            if good:
                return done(b, label, r)
    return done(b0, "none", r)


def walk_plan(base_now: np.ndarray, base_goal: np.ndarray, joint_names: Sequence[str], velocity_scale: float = 1.0) -> JerkLimitedTrajectory:
    """A jerk-limited walk (ruckig) between two base poses under the walking limits."""
    goal = np.asarray(base_goal, float).copy()
    goal[2] = base_now[2] + (goal[2] - base_now[2] + math.pi) % (2 * math.pi) - math.pi
    return plan_point_to_point(base_now, goal, joint_names=joint_names, velocity_scale=velocity_scale, acceleration_scale=velocity_scale)
