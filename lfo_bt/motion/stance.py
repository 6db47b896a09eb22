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

from lfo_bt.model.floorplan import disc_touches
from lfo_bt.model.posture import digitize
from lfo_bt.motion.ik import HandTarget, IKOptions, PostureTarget, solve_ik
from lfo_bt.motion.kinematics import RobotKinematics
from lfo_bt.motion.online import JerkLimitedTrajectory, plan_point_to_point

__all__ = ["REACH_MARGIN_M", "BODY_RADIUS_M", "GraspZone", "StanceChoice", "PostureCheck", "choose_stance", "follow_posture",
           "posture_agreement", "walk_plan", "walk_cost"]

#: A required point must be reachable this much further out [m] (room for the grasp's
#: orientation and the approach).
REACH_MARGIN_M = 0.04
#: A stance must reach every point with the waist inside this share of its range about
#: upright: the waist at its stops leaves the motion nothing (measured: a door's arc from a
#: stance whose check used the whole range ended with roll and pitch at ±0.51 of ±0.52 rad
#: and the waist's yaw leaping 0.5 rad between two 1-cm samples, the turn cut at 49° of 60°).
WAIST_RANGE_SHARE = 0.6
#: A point counts as reached within this distance [m].
REACH_TOLERANCE_M = 0.01
#: Turning costs like walking this far per radian [m/rad] when candidates are ranked.
YAW_COST_M_PER_RAD = 0.3
#: Steps tried in the ring search [m] and turns [rad].
RING_STEPS_M = (0.06, 0.12, 0.18, 0.25)
RING_TURNS_RAD = (0.0, 0.2, -0.2)

_CHECK = IKOptions(
    max_iterations=60, polish_iterations=20, posture_seed_iterations=0, restarts=1,
    position_tolerance=REACH_TOLERANCE_M, raise_on_failure=False, move_base=False, waist_range_share=WAIST_RANGE_SHARE,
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


def _target(kin: RobotKinematics, side: str, p: np.ndarray, tool: Sequence[float]) -> HandTarget:
    """A required point (3-vector: position only) or a held bar's pose (4×4: the bar's
    freedoms, :meth:`HandTarget.bar`), pushed out by the reach margin."""
    if p.shape == (4, 4):
        T = p.copy()
        T[:3, 3] = _with_margin(kin, side, T[:3, 3])
        return HandTarget.bar(side, T, tuple(tool))
    return HandTarget(side, _with_margin(kin, side, p), "none", p_palm_tool=tuple(tool))


def _residuals(kin: RobotKinematics, side: str, points: Sequence[np.ndarray], tool: Sequence[float], q_arm: np.ndarray) -> list[float]:
    out = []
    for p in points:
        kin.set_q(q_arm)
        res = solve_ik(kin, [_target(kin, side, p, tool)], options=_CHECK)
        out.append(res.hands[side].position_error)
        if out[-1] > REACH_TOLERANCE_M:
            break  # one miss rules the candidate out
    return out


@dataclass(frozen=True)
class GraspZone:
    """Where, in the robot's own floor-plan frame (x forward, y left of the pelvis) [m], the
    first required point (a free object's grasp) should lie: the stance walks there when it
    does not.  Why: a hand reaches much farther than it grasps well; close to the trunk or at
    full stretch the approach sweeps the object away (benchmarks/bench_grasp_zone.py)."""

    center: tuple[float, float]
    half: tuple[float, float]

    def contains(self, xy: np.ndarray) -> bool:
        return bool(abs(xy[0] - self.center[0]) <= self.half[0] and abs(xy[1] - self.center[1]) <= self.half[1])


#: The robot's floor-plan radius about the pelvis [m]: a stance keeps it out of furniture.
BODY_RADIUS_M = 0.12


def _point_xyz(p: np.ndarray) -> np.ndarray:
    return p[:3, 3] if p.shape == (4, 4) else p


def _rot2(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def choose_stance(
    kin: RobotKinematics,
    side: str,
    points_world: Sequence[Sequence[float]],
    p_palm_tool: Sequence[float],
    max_candidates: int = 40,
    keep_out: Sequence[np.ndarray] = (),
    zone: GraspZone | None = None,
    taught: Sequence[np.ndarray] = (),
) -> StanceChoice:
    """The cheapest base pose from which ``side``'s tool point reaches every point (with the
    reach margin), starting from the model's current base and arm configuration.  A point is
    a position [m, world], or a 4×4 tool pose of a held bar handle (reached with the bar's
    freedoms: a door's arc needs the hand turned with the door, not only there).

    ``keep_out``: floor-plan polygons [m, world] (furniture) the robot's body
    (:data:`BODY_RADIUS_M` about the pelvis) must not stand in.  ``zone``: where the first
    point should lie in the robot's frame; candidates that put it there are preferred (and
    one that walks it there is tried first), the others only if none does.  ``taught``: base
    poses (mount frame) to try before any other — where the model was taught to stand.
    Leaves the model at its starting configuration."""
    if not kin.base_joints:
        raise ValueError("choose_stance needs a mobile-mount model")
    pts = [np.asarray(p, float) if np.shape(p) == (4, 4) else np.asarray(p, float).reshape(3) for p in points_world]
    b0, q0 = kin.base_q(), kin.q()
    tried: list[np.ndarray] = []
    R, origin = kin.T_world_base[:3, :3], kin.T_world_base[:3, 3]
    first_m = (R.T @ (_point_xyz(pts[0]) - origin))[:2]  # the first point in the mount's frame

    def pelvis_xy(b: np.ndarray) -> np.ndarray:
        return origin[:2] + R[:2, :2] @ b[:2]

    def free(b: np.ndarray) -> bool:
        return not any(disc_touches(pelvis_xy(b), BODY_RADIUS_M, poly) for poly in keep_out)

    def in_zone(b: np.ndarray) -> bool:
        return zone is None or zone.contains(_rot2(-float(b[2])) @ (first_m - b[:2]))

    def ok(b: np.ndarray) -> tuple[bool, list[float]]:
        kin.set_base_q(b)
        r = _residuals(kin, side, pts, p_palm_tool, q0)
        tried.append(b)
        return len(r) == len(pts) and max(r) <= REACH_TOLERANCE_M, r

    def done(b: np.ndarray, src: str, r: list[float]) -> StanceChoice:
        kin.set_base_q(b0)
        kin.set_q(q0)
        return StanceChoice(np.asarray(b, float), src, tuple(r), len(tried))

    r: list[float] = [float("inf")]
    here_ok = free(b0) or not keep_out
    if in_zone(b0) and here_ok and not len(taught):  # where it was taught to stand comes first
        good, r = ok(b0)
        if good:
            return done(b0, "here", r)
    zoned = []
    if zone is not None:  # walk the first point into the zone: as the robot faces now, and turned toward it
        cz = np.asarray(zone.center, float)
        bearing = math.atan2(first_m[1] - b0[1], first_m[0] - b0[0]) - math.atan2(cz[1], cz[0])
        for yaw in (float(b0[2]), bearing):
            zoned.append(np.array([*(first_m - _rot2(yaw) @ cz), yaw]))
    # the whole-body IK's own answer per point: the base, lightly weighted, moves as needed
    free_ik = dataclasses.replace(_CHECK, move_base=True, base_regularization=1e-3, restarts=2)
    ik_bases = []
    for p in pts:
        kin.set_base_q(b0)
        kin.set_q(q0)
        res = solve_ik(kin, [_target(kin, side, p, p_palm_tool)], options=free_ik)
        if res.reached:
            ik_bases.append(res.base_q.copy())
    candidates = sorted(ik_bases, key=lambda b: -walk_cost(b0, b))  # the point that needs the most walking first
    if ik_bases:
        candidates.append(np.mean(ik_bases, axis=0))
    # a ring toward and around the points' centroid, in the mount's frame
    kin.set_base_q(b0)
    c = np.mean([_point_xyz(p) for p in pts], axis=0)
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
    groups = [("taught", [np.asarray(b, float) for b in taught]), *([("here", [b0])] if len(taught) else []), ("zone", zoned), ("ik", candidates[:-1] if ik_bases else []), ("mean", candidates[-1:] if ik_bases else []), ("ring", ring)]
    # first only stances that put the first point in the zone, then (none did) any that reaches
    for need_zone in ((True, False) if zone is not None else (False,)):
        for label, group in ([("here", [b0])] if need_zone is False and zone is not None and not len(taught) else []) + groups:
            for b in group:
                if len(tried) >= max_candidates:
                    break
                if (keep_out and not free(b)) or (need_zone and not in_zone(b)):
                    continue
                good, r = ok(b)
                if good:
                    return done(b, label if need_zone or zone is None else f"{label}, outside the grasp zone", r)
    return done(b0, "none", r)


# --- the stance follows the posture (issue 14) -----------------------------------------------

#: How far from the posture's stance toward the ordinary one the candidates lie (0: the
#: posture's own stance).
POSTURE_BLEND = (0.0, 0.25, 0.5, 0.75)
#: A posture stance is taken only when it lets the arm take this much more of the demonstrated
#: codes at the operation's key points than the ordinary stance (share of segment codes, 0..1):
#: a stance is also the arm's reach for the whole motion (a door's arc stepped from a stance
#: chosen for a posture the robot's height cannot take stopped at 55° of 60°).
POSTURE_GAIN_MIN = 0.15


@dataclass(frozen=True)
class PostureCheck:
    """A key point of the operation (3-vector, or a held bar's 4×4 tool pose) with the posture
    the person showed there (a :class:`PostureTarget` of the manipulating arm)."""

    point: np.ndarray
    posture: PostureTarget


def posture_agreement(kin: RobotKinematics, side: str, checks: Sequence[PostureCheck], p_palm_tool: Sequence[float], base_q: np.ndarray,
                      q_arm: np.ndarray, posture_weight: float = 5e-3) -> float:
    """The share of segment codes (upper arm and forearm at every check) the arm shows when the
    IK reaches each check's point from base pose ``base_q`` with its posture as the soft target
    the run gives it (``posture_weight`` × the target's weight), the base still and the waist
    in the stance's share of its range.  Leaves the model at ``q_arm`` and ``base_q``."""
    opts = dataclasses.replace(_CHECK, posture_seed_iterations=15, posture_weight=posture_weight)
    hits = 0
    for c in checks:
        kin.set_base_q(np.asarray(base_q, float))
        kin.set_q(q_arm)
        p = np.asarray(c.point, float)
        hand = HandTarget.bar(side, p, tuple(p_palm_tool)) if p.shape == (4, 4) else HandTarget(side, p.reshape(3), "none", p_palm_tool=tuple(p_palm_tool))
        res = solve_ik(kin, [hand], postures=[c.posture], options=opts)
        want = [cd if cd is not None else digitize(c.posture.direction_body(k, opts.pole_offset_deg)) for k, cd in enumerate(c.posture.codes())]
        hits += sum(a == w for a, w in zip(res.postures[side], want))
    kin.set_q(q_arm)
    return hits / (2 * len(checks)) if checks else 0.0


def follow_posture(
    kin: RobotKinematics,
    side: str,
    points_world: Sequence[Sequence[float]],
    p_palm_tool: Sequence[float],
    ordinary: StanceChoice,
    preferred: np.ndarray,
    checks: Sequence[PostureCheck],
    keep_out: Sequence[np.ndarray] = (),
    zone: GraspZone | None = None,
    posture_weight: float = 5e-3,
) -> tuple[StanceChoice, dict[str, float]]:
    """The stance follows the posture: among ``preferred`` (where the demonstrated codes put the
    torso, :func:`lfo_bt.motion.posture_stance.posture_stance`) and the poses part of the way
    from it to the ``ordinary`` choice (:data:`POSTURE_BLEND`) that reach every point as
    :func:`choose_stance` requires, the one at which the arm takes most of the demonstrated
    codes (:func:`posture_agreement`) — when it beats the ordinary stance by
    :data:`POSTURE_GAIN_MIN`; else the ordinary one.  Returns the choice and the agreement
    scores (``"ordinary"``, and per blend tried).  Leaves the model where it was."""
    b0, q0 = kin.base_q(), kin.q()
    R, origin = kin.T_world_base[:3, :3], kin.T_world_base[:3, 3]
    pts = [np.asarray(p, float) if np.shape(p) == (4, 4) else np.asarray(p, float).reshape(3) for p in points_world]
    first_m = (R.T @ (_point_xyz(pts[0]) - origin))[:2]
    scores: dict[str, float] = {}
    try:
        if not ordinary.feasible or not checks:
            return ordinary, scores
        best = (posture_agreement(kin, side, checks, p_palm_tool, ordinary.base_q, q0, posture_weight), ordinary)
        scores["ordinary"] = round(best[0], 3)
        d = np.asarray(ordinary.base_q, float) - np.asarray(preferred, float)
        d[2] = (d[2] + math.pi) % (2 * math.pi) - math.pi
        for a in POSTURE_BLEND:
            b = np.asarray(preferred, float) + a * d
            if zone is not None:  # at its heading, moved so the first point lies in the zone
                rel = np.clip(_rot2(-float(b[2])) @ (first_m - b[:2]), np.asarray(zone.center) - 0.9 * np.asarray(zone.half),
                              np.asarray(zone.center) + 0.9 * np.asarray(zone.half))
                b = np.array([*(first_m - _rot2(float(b[2])) @ rel), b[2]])
            pelvis = origin[:2] + R[:2, :2] @ b[:2]
            if any(disc_touches(pelvis, BODY_RADIUS_M, poly) for poly in keep_out):
                continue
            kin.set_base_q(b)
            r = _residuals(kin, side, pts, p_palm_tool, q0)
            if len(r) < len(pts) or max(r) > REACH_TOLERANCE_M:
                continue
            label = "posture" if a == 0.0 else f"posture {int(round((1 - a) * 100))} %"
            s = posture_agreement(kin, side, checks, p_palm_tool, b, q0, posture_weight)
            scores[label] = round(s, 3)
            if s >= best[0] + (POSTURE_GAIN_MIN if best[1] is ordinary else 1e-9):
                best = (s, StanceChoice(b, label, tuple(r), ordinary.candidates_tried + len(scores) - 1))
        return best[1], scores
    finally:
        kin.set_base_q(b0)
        kin.set_q(q0)


def walk_plan(base_now: np.ndarray, base_goal: np.ndarray, joint_names: Sequence[str], velocity_scale: float = 1.0) -> JerkLimitedTrajectory:
    """A jerk-limited walk (ruckig) between two base poses under the walking limits."""
    goal = np.asarray(base_goal, float).copy()
    goal[2] = base_now[2] + (goal[2] - base_now[2] + math.pi) % (2 * math.pi) - math.pi
    return plan_point_to_point(base_now, goal, joint_names=joint_names, velocity_scale=velocity_scale, acceleration_scale=velocity_scale)
