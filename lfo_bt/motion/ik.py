"""Whole-body inverse kinematics with placo: hand targets, posture, base, limits, collisions.

Why: a decoder leaf knows *where* a hand must go (computed on site from the object's pose)
and *how the human held the arm* (the demonstrated arm directions, paper Sec. III-B).  This
module turns both into joint positions: the hand target is the main (heavily weighted
soft) task, the posture directions are lighter segment-direction tasks (torso-relative, see
:class:`lfo_bt.motion.ik_tasks.SegmentAxisTask`) in the redundancy that is left (elbow
swivel, waist, base), and joint limits and self-collision are constraints.  On a mobile
mount the planar base joins the problem (``IKOptions.move_base``), regularized toward
where it stands so it moves only when the arm alone cannot reach.

Build, then solve (mink's ``solve_ik`` shape): :func:`build_problem` assembles one placo
problem, one function per part (solver and masks, hand tasks, posture tasks,
regularization, self-collision, limit margins); :func:`solve_problem` runs the phases —

* "posture" (only when the start does not already show the demonstrated codes: bend the
  arm into the demonstrated shape, so the hand task keeps that branch),
* "reach" (hand + posture),
* "polish" (posture and regularization weakened so the hand lands to < 0.2 mm) —

from the start and, when the hand misses, from a few canonical arm seeds (with
``IKOptions.warm_start_within_m`` > 0, off by default, a start already next to its target —
a path's previous waypoint — skips "reach": docs/speed.md, "The IK per waypoint"); and
:func:`collect_result` measures what was reached.  :func:`solve_ik` is the three in a row.
Each QP step is bounded (``IKOptions.max_step``) so the linearized self-collision
constraint stays valid between steps.

Self-collision: placo's ``AvoidSelfCollisionsKinematicsConstraint`` (hard, margin 1 cm) on
the primitive hulls the robot description adds to the mesh-free URDF.  Box–box contacts
settle up to ~5 mm inside the margin (linearization), never into penetration in our tests.

:class:`WholeBodyIK` is a thin stateful wrapper: one model, the base pose, the last
solution as warm start, and :meth:`WholeBodyIK.solve_path` for Cartesian paths.

Example::

    import numpy as np
    from lfo_bt.scene import load_environment
    from lfo_bt.motion.ik import HandTarget, PostureTarget, WholeBodyIK, GRASP_POINT_CUP
    from lfo_bt.motion.kinematics import pose_matrix

    mount = load_environment("kitchen").robot
    ik = WholeBodyIK(T_world_base=pose_matrix(mount.base_position, mount.base_quaternion))
    T_world_tool = pose_matrix([0.40, -0.20, 0.85])          # cup centre, palm = world axes
    res = ik.solve(
        [HandTarget.from_pose("right", T_world_tool, p_palm_tool=GRASP_POINT_CUP["right"])],
        postures=[PostureTarget("right", "forward-low", "forward-middle")],
    )
    res.q                      # {joint name: [rad]} for the controlled joints
    res.hands["right"].position_error   # [m]
    res.postures["right"]      # (upper-arm code, forearm code) achieved

A target that cannot be reached, or an infeasible QP, raises
:class:`lfo_bt.errors.PlanningError` whose message names the task that is off.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfo_bt.errors import PlanningError
from lfo_bt.motion.ik_targets import (
    HandResidual,
    HandTarget,
    IKOptions,
    IKResult,
    PostureTarget,
    rotation_angle,
)
from lfo_bt.motion.ik_tasks import FrameCache, HandTask, SegmentAxisTask, hand_residual
from lfo_bt.model.posture import digitize
from lfo_bt.motion.kinematics import ROBOT, RobotKinematics, load_kinematics

__all__ = [
    "GRASP_POINT_CUP",
    "GRASP_POINT_BAR",
    "PALM_NORMAL",
    "HandTarget",
    "PostureTarget",
    "IKOptions",
    "HandResidual",
    "IKResult",
    "IKProblem",
    "build_problem",
    "solve_problem",
    "collect_result",
    "solve_ik",
    "WholeBodyIK",
    "base_q_from_world",
    "rotation_angle",
    "posture_misfit",
    "POSTURE_MISFIT_M",
]

log = logging.getLogger("lfo_bt.motion")

#: The default robot's grasp points in each palm frame [m] (from its description).
GRASP_POINT_CUP: Mapping[str, tuple[float, float, float]] = ROBOT.grasp_points["cup"]
GRASP_POINT_BAR: Mapping[str, tuple[float, float, float]] = ROBOT.grasp_points["bar"]
#: Palm normal (the direction the fingers curl toward) in each palm frame.
PALM_NORMAL: Mapping[str, tuple[float, float, float]] = ROBOT.palm_normal

# --- solver tuning that is not an option (named, with units) ---------------------------------
#: placo bounds each step by velocity limits × dt; dt only sets the scale of that bound [s].
TRUST_REGION_DT_S = 0.01
#: the "posture" seed phase stops once its largest joint step is below this [rad].
POSTURE_SEED_STEP_TOL_RAD = 1e-4
#: hands are tested for "close enough" only once the largest step is below this [rad].
CLOSE_CHECK_MAX_STEP_RAD = 1e-3
#: the same for a warm start ("reach" skipped, :data:`WARM_START_WITHIN_M`) [rad]: ten times
#: looser.  The bound is there so a solve from afar does not stop while the arm sweeps through
#: the target; a warm start moves a few millimetres, and what still moves once the hand is in
#: is the redundancy (elbow, waist) settling, which the next waypoint carries on (measured on
#: the door arc: 12 more steps of 1e-2…1e-3 rad with the hand already within 0.01 mm).  No
#: bound at all was tried: 2.9 instead of 4.2 steps a waypoint on the door arc, but the wipe
#: of seed 2 (fixed stand) pressed in band 78 % of its stroke instead of 83 % (needs 80 %).
WARM_CLOSE_CHECK_MAX_STEP_RAD = 1e-2
#: a warm start not landed within this many "polish" steps is not next to its answer: it is
#: solved again from the same start with the full phases (what a cold start does).
WARM_POLISH_ITERATIONS = 10
#: "polish" may stop early when every hand is within this fraction of its tolerance.
POLISH_CLOSE_FRACTION = 0.2
#: added to a try's error when it ends in self-collision: any collision-free answer wins [m].
PENETRATION_PENALTY_M = 1.0
#: a joint this close to its tightened limit is reported as "at joint limits" [rad].
AT_LIMIT_SLACK_RAD = 1e-3
#: Along a path, a waypoint whose solution with the posture jumps (a branch flip) or fails is
#: solved again from the previous waypoint with the posture weights × these (issue 14: the
#: waypoint yields, the path keeps the posture); ``WholeBodyIK.posture_yielded`` lists them.
POSTURE_YIELD_SCALES = (1.0, 0.25, 0.0)
#: A path waypoint whose solution does not show the demonstrated codes, and where those codes,
#: laid along the robot's own segments from its shoulder, put the wrist this far [m] from where
#: the solution has it, is listed in ``WholeBodyIK.posture_misfit`` (issue 14: the posture
#: could not be followed because of the robot's proportions or where it stands — the G1's
#: shoulder is 1.08 m high, a 1.58–1.88 m person's 1.29–1.54 m; a fridge handle at 1.13 m is
#: below the person's shoulder and above the robot's).
POSTURE_MISFIT_M = 0.08
#: The warm start measured in docs/speed.md (``IKOptions(warm_start_within_m=..., warm_start_within_rad=...)``):
#: along a path, a waypoint whose start (the previous waypoint's answer) has every hand within
#: these of its target is landed by "polish" alone.  Off by default: it changes the planned
#: paths, and five tests that hold today's paths to sub-millimetre detail fail with it.
WARM_START_WITHIN_M = 0.02
WARM_START_WITHIN_RAD = math.radians(6.0)


@functools.lru_cache(maxsize=64)
def _variant(options: IKOptions, **changes: Any) -> IKOptions:
    """``dataclasses.replace(options, **changes)``, once per distinct pair (a path asks the
    same variants at every waypoint; a replace costs ~30 µs)."""
    return dataclasses.replace(options, **changes)


def posture_misfit(kin: RobotKinematics, target: PostureTarget, pole_offset_deg: float) -> np.ndarray:
    """Where ``target``'s directions, laid along the robot's upper arm and forearm from its
    shoulder, put the wrist, minus where the wrist is now (body frame, x fwd, y left, z up) [m]."""
    sh, el, wr = (kin.T_world_frame(f)[:3, 3] for f in kin.segment_point_frames[target.side])
    R = kin.T_world_frame(kin.body_frame)[:3, :3]
    implied = float(np.linalg.norm(el - sh)) * target.direction_body(0, pole_offset_deg) + float(np.linalg.norm(wr - el)) * target.direction_body(1, pole_offset_deg)
    return implied - R.T @ (wr - sh)


@dataclass
class IKProblem:
    """One assembled placo problem: the solver, the task wrappers, and what to restore."""

    kin: RobotKinematics
    solver: Any  # placo.KinematicsSolver
    hands: list[HandTarget]
    postures: list[PostureTarget]
    options: IKOptions
    active_sides: list[str]
    hand_tasks: list[HandTask] = field(default_factory=list)
    segment_tasks: list[SegmentAxisTask] = field(default_factory=list)
    waist_task: Any = None
    arm_task: Any = None
    base_task: Any = None
    use_collisions: bool = False
    saved_limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    moves_base: bool = False
    base_goal: np.ndarray | None = None  # where the base's regularization pulls (x, y, yaw); default: where it is

    def update_tasks(self) -> FrameCache:
        """Re-aim every task at the current configuration (after a step or a reseed); returns
        the frame poses read there, for more questions at the same configuration."""
        frames = FrameCache(self.kin)
        for h in self.hand_tasks:
            h.update(frames)
        for sg in self.segment_tasks:
            sg.update(frames)
        return frames

    def hands_close(self, fraction: float, frames: FrameCache | None = None) -> bool:
        """Every hand within ``fraction`` × its tolerances (``frames``: poses already read at
        the current configuration)."""
        o = self.options
        for t in self.hands:
            r = hand_residual(self.kin, t, frames)
            if r.position_error > fraction * o.position_tolerance:
                return False
            if t.orientation != "none" and r.orientation_error > fraction * o.orientation_tolerance:
                return False
        return True

    def worst_error(self, frames: FrameCache | None = None) -> float:
        return max((hand_residual(self.kin, t, frames).position_error for t in self.hands), default=0.0)

    def q_moving(self) -> np.ndarray:
        """The configuration the steps change: controlled joints, then the base."""
        k = self.kin
        return np.concatenate([k.q(), k.base_q()]) if self.moves_base else k.q()


# --- build ------------------------------------------------------------------------------------


def _check_targets(hands: Sequence[HandTarget], postures: Sequence[PostureTarget]) -> None:
    if not hands and not postures:
        raise ValueError("solve_ik needs at least one hand target or posture")
    sides = [t.side for t in hands]
    if len(set(sides)) != len(sides):
        raise ValueError(f"one target per hand, got {sides}")


def _new_solver(kin: RobotKinematics, options: IKOptions, active: Sequence[str]):
    """A placo solver with the floating base, the fingers, idle arms, (waist) and (base) masked,
    joint limits on and a per-step trust region."""
    import placo  # deferred: importing placo costs ~0.2 s

    desc = kin.description
    solver = placo.KinematicsSolver(kin.robot)
    solver.mask_fbase(True)
    for s in kin.sides:
        for j in desc.hand_joints[s]:
            solver.mask_dof(j)
        if not options.move_other_arm and s not in active:
            for j in desc.arm_joints[s]:
                solver.mask_dof(j)
    if options.lock_waist:
        for j in desc.waist_joints:
            solver.mask_dof(j)
    if kin.base_joints and not options.move_base:
        for j in kin.base_joints:
            solver.mask_dof(j)
    solver.enable_joint_limits(True)
    solver.dt = TRUST_REGION_DT_S
    kin.robot.set_velocity_limits(options.max_step / solver.dt)
    for j in kin.base_joints:
        kin.robot.set_velocity_limit(j, options.base_max_step_m / solver.dt)
    solver.enable_velocity_limits(True)
    solver.add_regularization_task(options.damping)
    return solver


def _add_hand_tasks(pb: IKProblem, frames: FrameCache | None = None) -> None:
    pb.hand_tasks = [HandTask(pb.solver, pb.kin, t, frames) for t in pb.hands]


def _add_posture_tasks(pb: IKProblem, frames: FrameCache | None = None) -> None:
    """Two segment-direction tasks (upper arm, forearm) per posture target (issue 14: a
    per-waypoint target with its own weight is one more :class:`PostureTarget`)."""
    o = pb.options
    for p in pb.postures:
        w = o.posture_weight * p.weight
        for which in (0, 1):
            pb.segment_tasks.append(SegmentAxisTask(pb.solver, pb.kin, p, which, w, o.pole_offset_deg, frames))


def _waist_weight(pb: IKProblem) -> float:
    """The waist's regularization: firmer while a posture target is on (``IKOptions.posture_waist_regularization``)."""
    o = pb.options
    on = any(o.posture_weight * p.weight > 0 for p in pb.postures)
    return max(o.waist_regularization, o.posture_waist_regularization) if on else o.waist_regularization


def _add_regularization(pb: IKProblem) -> None:
    """Waist toward upright, active arms toward their start, base toward where it stands."""
    o, kin, desc = pb.options, pb.kin, pb.kin.description
    pb.waist_task = pb.solver.add_joints_task()
    pb.waist_task.set_joints({j: 0.0 for j in desc.waist_joints})
    pb.waist_task.configure("waist_upright", "soft", _waist_weight(pb))
    pb.arm_task = pb.solver.add_joints_task()
    pb.arm_task.set_joints({j: float(kin.robot.get_joint(j)) for s in pb.active_sides for j in desc.arm_joints[s]})
    pb.arm_task.configure("arm_regularization", "soft", o.arm_regularization)
    if pb.moves_base:
        pb.base_task = pb.solver.add_joints_task()
        goal = pb.base_goal if pb.base_goal is not None else kin.base_q()
        pb.base_task.set_joints(dict(zip(kin.base_joints, map(float, goal))))
        pb.base_task.configure("base_regularization", "soft", o.base_regularization)


def _add_self_collision(pb: IKProblem) -> None:
    o = pb.options
    pb.use_collisions = o.self_collision and pb.kin.with_collisions
    if pb.use_collisions:
        sc = pb.solver.add_avoid_self_collisions_constraint()
        sc.configure("self_collisions", "hard", 1.0)
        sc.self_collisions_margin = o.self_collision_margin
        sc.self_collisions_trigger = o.self_collision_trigger


def _tighten_joint_limits(pb: IKProblem) -> None:
    """Keep a margin inside the URDF limits while solving (restored by :func:`solve_problem`),
    and move a start that lies in the margin inside."""
    robot, m = pb.kin.robot, pb.options.joint_limit_margin
    share = pb.options.waist_range_share
    waist = set(pb.kin.description.waist_joints) if share < 1.0 else set()
    q = pb.kin.q().tolist()
    for n, v in zip(pb.kin.controlled_joints, q):
        lo, hi = (float(x) for x in robot.get_joint_limits(n))
        pb.saved_limits[n] = (lo, hi)
        a, b = (lo * share, hi * share) if n in waist and lo < 0.0 < hi else (lo + m, hi - m)
        robot.set_joint_limits(n, a, b)
        inside = min(max(v, a), b)
        if inside != v:  # (most starts are inside: no write)
            robot.set_joint(n, inside)
    robot.update_kinematics()


def _restore_joint_limits(pb: IKProblem) -> None:
    for n, (lo, hi) in pb.saved_limits.items():
        pb.kin.robot.set_joint_limits(n, lo, hi)


def build_problem(
    kin: RobotKinematics,
    hands: Sequence[HandTarget],
    postures: Sequence[PostureTarget] = (),
    options: IKOptions = IKOptions(),
    base_goal: Sequence[float] | None = None,
) -> IKProblem:
    """Assemble the placo problem on ``kin`` at its current configuration (limits tightened:
    pair with :func:`solve_problem`, which restores them).  ``base_goal`` (x, y, yaw in the
    mount's frame): where the base's regularization pulls when it moves (default: where it is)."""
    _check_targets(hands, postures)
    active = sorted({t.side for t in hands} | {p.side for p in postures})
    pb = IKProblem(kin, _new_solver(kin, options, active), list(hands), list(postures), options, active)
    pb.moves_base = bool(kin.base_joints) and options.move_base
    pb.base_goal = None if base_goal is None else np.asarray(base_goal, float)
    frames = FrameCache(kin)  # the start, as every task is first aimed at it
    _add_hand_tasks(pb, frames)
    _add_posture_tasks(pb, frames)
    _add_regularization(pb)
    _add_self_collision(pb)
    _tighten_joint_limits(pb)
    return pb


# --- solve ------------------------------------------------------------------------------------


def _iterate(pb: IKProblem, phase: str, n_max: int, tol: float, close: float = 0.0,
             close_step: float = CLOSE_CHECK_MAX_STEP_RAD) -> tuple[int, bool]:
    """Run up to ``n_max`` QP steps; True when the largest joint step fell below ``tol`` [rad]
    (or, with ``close`` > 0, when every hand is within ``close`` × its tolerance after a step
    below ``close_step`` [rad])."""
    o = pb.options
    q_before = pb.q_moving()
    for i in range(1, n_max + 1):
        try:
            pb.solver.solve(True)
        except RuntimeError as e:
            raise PlanningError(f"IK QP infeasible in phase {phase!r}, step {i} ({e}); {_describe_offenders(pb)}") from e
        pb.kin.robot.update_kinematics()
        pb.kin.ik_qp_steps += 1
        q_after = pb.q_moving()
        step = float(np.max(np.abs(q_after - q_before)))
        q_before = q_after  # nothing moves the model between two steps but the step itself
        frames = pb.update_tasks()
        if i >= o.min_iterations and (step < tol or (close and step < close_step and pb.hands_close(close, frames))):
            return i, True
    return n_max, False


def _set_weights(pb: IKProblem, hand: float, posture: float, regularization: float) -> None:
    o = pb.options
    for h in pb.hand_tasks:
        h.configure("soft", hand)
    for sg in pb.segment_tasks:
        sg.scale(posture)
    pb.waist_task.configure("waist_upright", "soft", _waist_weight(pb) * regularization)
    pb.arm_task.configure("arm_regularization", "soft", o.arm_regularization * regularization)


def _on_demonstrated_branch(pb: IKProblem) -> bool:
    """The start already shows the demonstrated codes (a target given as a vector — a
    smoothed direction along a path — counts by the code it digitizes to)."""
    for p in pb.postures:
        achieved = pb.kin.posture_codes(p.side)
        for which, (c, a) in enumerate(zip(p.codes(), achieved)):
            if (c if c is not None else digitize(p.direction_body(which, 0.0))) != a:
                return False
    return True


def _phase_posture(pb: IKProblem) -> int:
    """Without hand tasks, bend the arm into the demonstrated shape – a seed on the
    demonstrated branch, so the hand task does not fold the elbow the other way (skipped
    when the start already shows the demonstrated codes, e.g. warm starts along a path).
    The waist (and base) are locked: they cannot change a torso-relative posture, only drift."""
    o, desc = pb.options, pb.kin.description
    if not (pb.segment_tasks and o.posture_seed_iterations and pb.hand_tasks) or _on_demonstrated_branch(pb):
        return 0
    _set_weights(pb, 0.0, 1.0 / o.posture_weight, 1.0)
    locked = ([] if o.lock_waist else list(desc.waist_joints)) + (list(pb.kin.base_joints) if pb.moves_base else [])
    for j in locked:
        pb.solver.mask_dof(j)
    try:
        n, _ = _iterate(pb, "posture", o.posture_seed_iterations, POSTURE_SEED_STEP_TOL_RAD)
    finally:
        for j in locked:
            pb.solver.unmask_dof(j)
    return n


def _phase_reach(pb: IKProblem) -> tuple[int, bool]:
    """Hand and posture, both soft, full regularization."""
    _set_weights(pb, 1.0, 1.0, 1.0)
    return _iterate(pb, "reach", pb.options.max_iterations, pb.options.reach_step_tolerance)


def _phase_polish(pb: IKProblem, warm: bool = False) -> tuple[int, bool]:
    """Posture and regularization weakened, so the posture costs (almost) no hand accuracy.
    (A hard hand task was tried here: it oscillates near wrist singularities.)  ``warm``: the
    start was next to the answer and "reach" was skipped (:func:`_warm`)."""
    o = pb.options
    _set_weights(pb, 1.0, o.polish_factor, o.polish_regularization_factor)
    if warm:
        return _iterate(pb, "polish", min(o.polish_iterations, WARM_POLISH_ITERATIONS), o.step_tolerance,
                        close=POLISH_CLOSE_FRACTION, close_step=WARM_CLOSE_CHECK_MAX_STEP_RAD)
    return _iterate(pb, "polish", o.polish_iterations, o.step_tolerance, close=POLISH_CLOSE_FRACTION)


def _warm(pb: IKProblem) -> bool:
    """Every hand starts within ``IKOptions.warm_start_within_m`` / ``_rad`` of its target."""
    o = pb.options
    if not (pb.hand_tasks and o.polish_iterations and o.warm_start_within_m > 0.0):
        return False
    frames = FrameCache(pb.kin)
    for t in pb.hands:
        r = hand_residual(pb.kin, t, frames)
        if r.position_error > o.warm_start_within_m or (t.orientation != "none" and r.orientation_error > o.warm_start_within_rad):
            return False
    return True


def _run_phases(pb: IKProblem) -> tuple[int, bool]:
    _set_weights(pb, 1.0, 1.0, 1.0)
    its = _phase_posture(pb)
    if _warm(pb):
        q0, b0 = pb.kin.q(), pb.kin.base_q()
        try:
            n, conv = _phase_polish(pb, warm=True)
        except PlanningError:
            n, conv = 0, False
        its += n
        if pb.hands_close(POLISH_CLOSE_FRACTION):
            return its, conv
        # not landed from the warm start (as "polish" lands a hand): the full phases from the same start
        pb.kin.set_q(q0)
        if len(b0):
            pb.kin.set_base_q(b0)
        pb.update_tasks()
        _set_weights(pb, 1.0, 1.0, 1.0)
    n, conv = _phase_reach(pb)
    its += n
    if pb.hand_tasks and pb.options.polish_iterations:
        n, conv = _phase_polish(pb)
        its += n
    return its, conv


def _restart_seeds(pb: IKProblem) -> list[dict[str, float]]:
    """Canonical arm seeds of the robot (the left arm mirrored), waist upright."""
    desc = pb.kin.description
    out = []
    for pitch, roll, yaw, elbow in desc.ik_restart_seeds[: max(0, pb.options.restarts)]:
        seed: dict[str, float] = {j: 0.0 for j in desc.waist_joints}
        for s in pb.active_sides:
            m = 1.0 if s == "right" else -1.0
            arm = desc.arm_joints[s]
            seed.update({arm[0]: pitch, arm[1]: m * roll, arm[2]: m * yaw, arm[3]: elbow})
            seed.update({j: 0.0 for j in arm[4:]})
        out.append(seed)
    return out


def _apply_seed(pb: IKProblem, seed: dict[str, float], best_q: np.ndarray | None, best_base: np.ndarray | None) -> bool:
    """Start the next try from ``seed`` (other joints as in the best try); False when the seed
    is in self-collision (it cannot be pushed out reliably)."""
    kin, robot = pb.kin, pb.kin.robot
    if best_q is not None:
        kin.set_q(best_q)
        if best_base is not None and len(best_base):
            kin.set_base_q(best_base)
    for n, v in seed.items():
        lo, hi = robot.get_joint_limits(n)
        robot.set_joint(n, min(max(v, lo), hi))
    robot.update_kinematics()
    if pb.use_collisions and kin.self_collision_distance() < pb.options.self_collision_margin:
        return False
    pb.update_tasks()
    return True


def solve_problem(pb: IKProblem) -> tuple[int, bool]:
    """Run the phases from the start, then from restart seeds while the hands miss; leave the
    model at the best try and restore the joint limits.  Returns (iterations, converged).

    Restarts: a start far from the answer can leave the hand in a local minimum (arm folded
    against a limit or the torso; ~2 % of random reachable targets from the zero pose
    without posture).
    """
    kin = pb.kin
    converged, it = False, 0
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    last_error: PlanningError | None = None
    try:
        seeds = [None, *_restart_seeds(pb)]
        at_best = False  # the model is at the best try now
        for k, seed in enumerate(seeds):
            at_best = False
            if seed is not None:
                if not _apply_seed(pb, seed, best[1] if best else None, best[2] if best else None):
                    continue
                log.debug("IK restart %d", k)
            try:
                n, converged = _run_phases(pb)
            except PlanningError as e:
                last_error = e
                continue
            it += n
            frames = FrameCache(kin)
            err = pb.worst_error(frames)
            done = not pb.hand_tasks or pb.hands_close(1.0, frames)
            # the penalty only matters when this try is compared with another one: a first
            # try that is also the last is the answer whatever its distance (and measuring
            # it costs as much as a QP step)
            compared = best is not None or not (done or k == len(seeds) - 1)
            if pb.use_collisions and compared and kin.self_collision_distance() < 0.0:
                err += PENETRATION_PENALTY_M
            if best is None or err < best[0]:
                best = (err, kin.q(), kin.base_q())
                at_best = True
            if done:
                break
        if best is None:
            assert last_error is not None
            raise last_error
        if not at_best:  # (writing the same values back would change nothing)
            kin.set_q(best[1])
            if len(best[2]):
                kin.set_base_q(best[2])
    finally:
        _restore_joint_limits(pb)
    return it, converged


# --- result -----------------------------------------------------------------------------------


def collect_result(pb: IKProblem, iterations: int, converged: bool) -> IKResult:
    """Residuals, achieved posture codes and messages at the model's current configuration."""
    kin, o = pb.kin, pb.options
    frames = FrameCache(kin)
    residuals = {t.side: hand_residual(kin, t, frames) for t in pb.hands}
    achieved = {s: kin.posture_codes(s, frames) for s in kin.sides}
    match = {p.side: all(c is None or c == a for c, a in zip(p.codes(), achieved[p.side])) for p in pb.postures}
    reached = all(
        r.position_error <= o.position_tolerance and (t.orientation == "none" or r.orientation_error <= o.orientation_tolerance)
        for t, r in zip(pb.hands, residuals.values())
    )
    msgs = [f"{t.side} hand {residuals[t.side].position_error * 1000:.2f} mm, {math.degrees(residuals[t.side].orientation_error):.2f}°" for t in pb.hands]
    for p in pb.postures:
        if not match[p.side]:
            want = "/".join(c.value if c is not None else "vector" for c in p.codes())
            msgs.append(f"{p.side} posture {achieved[p.side][0].value}/{achieved[p.side][1].value} instead of {want}")
    q = kin.q()
    return IKResult(
        q=dict(zip(kin.controlled_joints, map(float, q))),
        q_array=q,
        hands=residuals,
        postures=achieved,
        posture_match=match,
        iterations=iterations,
        converged=converged,
        reached=reached,
        messages=msgs,
        base_q=kin.base_q(),
        collision_distance=_collision_probe(kin),
    )


def _collision_probe(kin: RobotKinematics) -> Callable[[], float]:
    """A function measuring the self-collision distance at ``kin``'s configuration now, on a
    model of its own (``kin`` moves on; the result may be read later, from another thread)."""
    if not kin.with_collisions:
        return lambda: math.inf
    known = kin.known_self_collision_distance()
    if known is not None:
        return lambda: known  # already measured here (a try that was compared with another)
    q_full, T_base = np.array(kin.robot.state.q), kin.T_world_base.copy()

    def probe() -> float:
        probe_kin = load_kinematics(with_collisions=True, robot=kin.description, mount=kin.mount)
        probe_kin.robot.state.q = q_full.copy()
        probe_kin.set_T_world_base(T_base)  # (and updates the kinematics)
        return probe_kin.self_collision_distance()

    return probe


def _describe_offenders(pb: IKProblem) -> str:
    """Which hand is how far off, which joints sit at their limits, the closest collision pair."""
    kin, o = pb.kin, pb.options
    parts = []
    for t in pb.hands:
        r = hand_residual(kin, t)
        parts.append(f"{t.side} hand {r.position_error * 1000:.1f} mm / {math.degrees(r.orientation_error):.1f}° off")
    near = []
    for n, v in zip(kin.controlled_joints, kin.q()):
        lo, hi = kin.robot.get_joint_limits(n)
        if v <= lo + o.joint_limit_margin + AT_LIMIT_SLACK_RAD or v >= hi - o.joint_limit_margin - AT_LIMIT_SLACK_RAD:
            near.append(n)
    if near:
        parts.append("at joint limits: " + ", ".join(near))
    if kin.with_collisions and o.self_collision:
        parts.append(f"closest self-collision pair {kin.self_collision_distance() * 1000:.1f} mm")
    return "; ".join(parts)


def solve_ik(
    kin: RobotKinematics,
    hands: Sequence[HandTarget],
    postures: Sequence[PostureTarget] = (),
    q_start: Mapping[str, float] | np.ndarray | None = None,
    options: IKOptions = IKOptions(),
    base_goal: Sequence[float] | None = None,
) -> IKResult:
    """Solve whole-body IK on ``kin`` (its base pose must already be set): build, solve, collect.

    Starts from ``q_start`` (controlled joints; default: ``kin``'s current state) and leaves
    ``kin`` at the solution.  Hand joints and the floating base never move; the planar base
    only with ``options.move_base``.  Raises :class:`PlanningError` when the QP is infeasible
    or (with ``options.raise_on_failure``) when a hand ends outside tolerance.
    """
    if q_start is not None:
        kin.set_q(q_start)
    pb = build_problem(kin, hands, postures, options, base_goal)
    it, converged = solve_problem(pb)
    result = collect_result(pb, it, converged)
    if options.raise_on_failure and not result.reached:
        raise PlanningError(f"IK did not reach the target after {it} iterations: {_describe_offenders(pb)}")
    return result


def base_q_from_world(T_world_mount: np.ndarray, pose_world: Sequence[float]) -> np.ndarray:
    """Planar base joints (x, y in the mount's frame [m], yaw [rad]) that put the pelvis at the
    planar world pose ``pose_world`` (x [m], y [m], yaw [rad]), for a mount at ``T_world_mount``."""
    x, y, yaw = (float(v) for v in pose_world)
    R = T_world_mount[:3, :3]
    d = R.T @ (np.array([x, y, T_world_mount[2, 3]]) - T_world_mount[:3, 3])
    mount_yaw = math.atan2(R[1, 0], R[0, 0])
    return np.array([d[0], d[1], (yaw - mount_yaw + math.pi) % (2 * math.pi) - math.pi])


class WholeBodyIK:
    """Stateful wrapper: one model, its base pose, warm starts between solves.

    ``base_source`` (a mobile mount): a callable returning the planar world pose (x, y, yaw)
    of the pelvis as measured now; every :meth:`set_q` / solve starts from it, so plans
    start where the robot stands (the base may have walked, or been pushed by a door).
    """

    def __init__(
        self,
        T_world_base: np.ndarray | None = None,
        options: IKOptions = IKOptions(),
        kinematics: RobotKinematics | None = None,
        base_source: Callable[[], Sequence[float]] | None = None,
    ):
        self.kin = kinematics if kinematics is not None else load_kinematics()
        if T_world_base is not None:
            self.kin.set_T_world_base(T_world_base)
        self.options = options
        self.base_source = base_source if self.kin.base_joints else None
        #: the last path's waypoints that could not follow the posture: (index, weight scale kept, why)
        self.posture_yielded: list[tuple[int, float, str]] = []
        #: the last path's waypoints whose solution missed the demonstrated codes where the posture
        #: itself does not fit the hand's target on the robot's body (:data:`POSTURE_MISFIT_M`):
        #: (index, wrist misfit [m, body frame])
        self.posture_misfit: list[tuple[int, np.ndarray]] = []
        #: the last path's QP steps per waypoint tried (retries and yields included)
        self.path_qp_steps: list[int] = []

    @property
    def q(self) -> np.ndarray:
        """Current (last solved) controlled-joint positions [rad]."""
        return self.kin.q()

    def sync_base(self) -> None:
        """Put the model's planar base where ``base_source`` says the robot stands."""
        if self.base_source is not None:
            self.kin.set_base_q(base_q_from_world(self.kin.T_world_base, self.base_source()))

    def set_q(self, q: Mapping[str, float] | np.ndarray) -> None:
        """Set the warm start, e.g. to the measured joint state before planning (the base
        from ``base_source``)."""
        self.kin.set_q(q)
        self.sync_base()

    def solve(
        self,
        hands: Sequence[HandTarget],
        postures: Sequence[PostureTarget] = (),
        q_start: Mapping[str, float] | np.ndarray | None = None,
        options: IKOptions | None = None,
        base_goal: Sequence[float] | None = None,
    ) -> IKResult:
        """:func:`solve_ik` from ``q_start`` or from the last solution."""
        return solve_ik(self.kin, hands, postures, q_start, options or self.options, base_goal)

    def moves_base(self, options: IKOptions | None = None) -> bool:
        """Whether plans with ``options`` (default: this solver's) move the planar base (a
        mobile mount with ``move_base``)."""
        return bool(self.kin.base_joints) and (options or self.options).move_base

    def path_joints(self, options: IKOptions | None = None) -> tuple[str, ...]:
        """The columns of :meth:`solve_path`'s answer: the controlled joints, then the base
        joints when plans move the base."""
        return self.kin.controlled_joints + (self.kin.base_joints if self.moves_base(options) else ())

    def path_q(self, options: IKOptions | None = None) -> np.ndarray:
        """The model's configuration in :meth:`path_joints` order."""
        q = self.kin.q()
        return np.concatenate([q, self.kin.base_q()]) if self.moves_base(options) else q

    def _solve_waypoint(self, wp, pst, options: IKOptions, base_goal: Sequence[float] | None = None) -> IKResult:
        """One waypoint: with the base heavily regularized first (a reach the arm can make
        does not walk); if that misses, again from the same start with the base's lighter
        weight (the arm alone cannot reach: step)."""
        if not self.moves_base(options):
            return self.solve(wp, pst, None, options)
        q0, b0 = self.kin.q(), self.kin.base_q()
        res = self.solve(wp, pst, None, _variant(options, raise_on_failure=False), base_goal)
        if res.reached:
            return res
        self.kin.set_q(q0)
        self.kin.set_base_q(b0)
        return self.solve(wp, pst, None, _variant(options, base_regularization=min(options.base_regularization, options.base_regularization_reach)), base_goal)

    def solve_path(
        self,
        waypoints: Sequence[Sequence[HandTarget]],
        postures: Sequence[PostureTarget] | Sequence[Sequence[PostureTarget]] = (),
        q_start: Mapping[str, float] | np.ndarray | None = None,
        max_joint_step: float = 0.5,
        options: IKOptions | None = None,
    ) -> np.ndarray:
        """IK along a Cartesian path: one solve per waypoint, each warm-started by the last.

        ``postures`` is either one list for the whole path or one list per waypoint.
        Returns joint positions (len(waypoints) × :attr:`path_joints`) [rad, m], ready for
        :func:`lfo_bt.motion.timing.time_parameterize`.  Raises :class:`PlanningError` when
        a waypoint fails or two neighbours differ by more than ``max_joint_step`` [rad] (a
        branch flip that a joint-space interpolation would turn into a sweep).
        """
        Q, stop = self.solve_path_prefix(waypoints, postures, q_start, max_joint_step, options)
        if stop is not None:
            raise PlanningError(stop[1])
        return Q

    def solve_path_prefix(
        self,
        waypoints: Sequence[Sequence[HandTarget]],
        postures: Sequence[PostureTarget] | Sequence[Sequence[PostureTarget]] = (),
        q_start: Mapping[str, float] | np.ndarray | None = None,
        max_joint_step: float = 0.5,
        options: IKOptions | None = None,
        base_goals: Sequence[Sequence[float]] | Callable[[int, np.ndarray], Sequence[float]] | None = None,
    ) -> tuple[np.ndarray, tuple[int, str] | None]:
        """Like :meth:`solve_path`, but a path that cannot be followed to its end returns the
        part that can: (joint path of the first k waypoints, (k, why)) — what a retargeted
        motion executes "as far as it safely goes".  ``None`` as the second item: complete.
        ``base_goals``: per waypoint, where the base's regularization pulls (x, y, yaw in the
        mount's frame) — a list, or a function of (waypoint index, base now)."""
        if q_start is not None:
            self.set_q(q_start)
        per_wp = len(postures) == len(waypoints) and all(isinstance(p, Sequence) for p in postures)
        first = options or self.options
        # after the first waypoint every solve is warm-started next to its answer: restarts
        # and posture seeding could only jump to another arm branch between two samples
        following = dataclasses.replace(first, restarts=0, posture_seed_iterations=0)
        out: list[np.ndarray] = []
        prev = self.path_q(first)
        names = self.path_joints(first)
        self.posture_yielded = []
        self.posture_misfit = []
        self.path_qp_steps = []
        for i, wp in enumerate(waypoints):
            steps0 = self.kin.ik_qp_steps
            pst = list(postures[i] if per_wp else postures)  # type: ignore[index,arg-type]
            why = ""
            # issue 14: a waypoint the posture pulls off the branch (a jump, or no solution) is
            # solved again from the previous one with the posture weaker, then without it —
            # that waypoint yields, the rest of the path keeps the posture
            for k, scale in enumerate(POSTURE_YIELD_SCALES if pst else (1.0,)):
                if k:
                    self._restore(prev, first)
                tried = [dataclasses.replace(p, weight=p.weight * scale) for p in pst] if scale > 0 else []
                try:
                    goal = None
                    if base_goals is not None and self.moves_base(first):
                        goal = base_goals(i, self.kin.base_q()) if callable(base_goals) else base_goals[i]
                    self._solve_waypoint(wp, tried, first if i == 0 else following, goal)
                except PlanningError as e:
                    why = f"waypoint {i}/{len(waypoints)}: {e}"
                    continue
                q = self.path_q(first)
                jump = float(np.max(np.abs(q - prev)))
                if i > 0 and jump > max_joint_step and self.moves_base(first):
                    # a leap to another branch with the base held still (a waist at its limit
                    # swinging round): again from the last good waypoint with the base free to
                    # step, as a person steps rather than twists (the door's arc toward the body)
                    self._restore(prev, first)
                    stepping = dataclasses.replace(following, base_regularization=min(first.base_regularization, first.base_regularization_reach),
                                                   raise_on_failure=False)
                    res = self.solve(wp, tried, None, stepping, goal)
                    q2 = self.path_q(first)
                    if res.reached and float(np.max(np.abs(q2 - prev))) <= max_joint_step:
                        q, jump = q2, float(np.max(np.abs(q2 - prev)))
                if i > 0 and jump > max_joint_step:
                    j = names[int(np.argmax(np.abs(q - prev)))]
                    why = f"waypoint {i}: joint {j} jumps {jump:.2f} (> {max_joint_step}); path too coarse or branch flip"
                    continue
                if k:
                    self.posture_yielded.append((i, scale, why))
                why = ""
                break
            self.path_qp_steps.append(self.kin.ik_qp_steps - steps0)
            if why:
                return self._prefix(out, prev, i, why, first)
            self._note_misfit(i, pst, first)
            out.append(q)
            prev = q
        return np.array(out).reshape(len(out), len(names)), None

    def _note_misfit(self, i: int, pst: Sequence[PostureTarget], options: IKOptions) -> None:
        """Record waypoint ``i`` in :attr:`posture_misfit` when its solution shows other codes
        than the (first) demonstrated posture and that posture does not fit the robot's arm there."""
        pst = [p for p in pst if p.weight * options.posture_weight > 0]  # a weight-0 target asks nothing
        if not pst:
            return
        p = pst[0]
        achieved = self.kin.posture_codes(p.side, FrameCache(self.kin))
        wanted = [c if c is not None else digitize(p.direction_body(k, options.pole_offset_deg)) for k, c in enumerate(p.codes())]
        if list(achieved) == wanted:
            return
        d = posture_misfit(self.kin, p, options.pole_offset_deg)
        if float(np.linalg.norm(d)) > POSTURE_MISFIT_M:
            self.posture_misfit.append((i, d))

    def _restore(self, prev: np.ndarray, options: IKOptions) -> None:
        """Put the model back at a path configuration ``prev`` (controlled joints, then the base's if it moves)."""
        k = len(self.kin.controlled_joints)
        self.kin.set_q(prev[:k])
        if self.moves_base(options):
            self.kin.set_base_q(prev[k:])

    def _prefix(self, out: list[np.ndarray], prev: np.ndarray, i: int, why: str, options: IKOptions) -> tuple[np.ndarray, tuple[int, str]]:
        """Leave the model at the last good waypoint and return the path up to it."""
        self._restore(prev, options)
        return np.array(out).reshape(len(out), len(self.path_joints(options))), (i, why)
