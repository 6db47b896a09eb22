"""Whole-body inverse kinematics of the G1 upper body with placo, posture-aware.

Why: a decoder leaf knows *where* a hand must go (computed on site from the object's pose)
and *how the human held the arm* (the demonstrated 26-direction codes of upper arm and
forearm, paper Sec. III-B).  This module turns both into joint positions: the hand target
is the main (heavily weighted soft) task, the posture codes are lighter segment-direction
tasks (torso-relative, see :class:`_SegmentAxis`) in the redundancy that is left (elbow
swivel + 3 waist joints), and joint limits and self-collision are constraints.

Solve phases: "posture" (only when the start does not already show the demonstrated codes:
bend the arm into the demonstrated shape, so the hand task keeps that branch), "reach"
(hand + posture), "polish" (posture and regularization weakened so the hand lands to
< 0.2 mm).  Each QP step is bounded (``IKOptions.max_step``) so the linearized
self-collision constraint stays valid between steps.

Self-collision: placo's ``AvoidSelfCollisionsKinematicsConstraint`` (hard, margin 1 cm) on
primitive shapes that :mod:`lfo_bt.motion.kinematics` adds to the mesh-free URDF (torso,
pelvis, head boxes; upper arm, forearm, wrist cylinders; palm+finger boxes), for the pairs
trunk × arm links and distal right × distal left.  Box–box contacts settle up to ~5 mm
inside the margin (linearization), never into penetration in our tests.

Design (mink style): :func:`solve_ik` is the pure core – robot model in, result out, no
hidden state beyond the model's configuration it writes; :class:`WholeBodyIK` is a thin
wrapper that owns a model, the fixed base pose and the last solution as warm start, and
adds :meth:`WholeBodyIK.solve_path` for Cartesian paths.

Example::

    import numpy as np
    from lfo_bt.model.environment import load_environment
    from lfo_bt.motion.ik import HandTarget, PostureTarget, WholeBodyIK, GRASP_POINT_CUP
    from lfo_bt.motion.kinematics import pose_matrix

    mount = load_environment("kitchen").robot
    ik = WholeBodyIK(T_world_base=pose_matrix(mount.base_position, mount.base_quaternion))
    T_world_tool = pose_matrix([0.40, -0.20, 0.85])          # cup centre, palm = world axes
    res = ik.solve(
        [HandTarget.from_pose("right", T_world_tool, p_palm_tool=GRASP_POINT_CUP["right"])],
        postures=[PostureTarget("right", "forward-low", "forward-middle")],
    )
    res.q                      # {joint name: [rad]} for CONTROLLED_JOINTS
    res.hands["right"].position_error   # [m]
    res.postures["right"]      # (upper-arm code, forearm code) achieved

A target that cannot be reached, or an infeasible QP, raises
:class:`lfo_bt.errors.PlanningError` whose message names the task that is off.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.errors import PlanningError
from lfo_bt.model.posture import Direction, direction_vector
from lfo_bt.motion.kinematics import (
    ARM_JOINTS,
    BODY_FRAME,
    CONTROLLED_JOINTS,
    HAND_JOINTS,
    PALM_FRAME,
    SEGMENT_POINT_FRAMES,
    ROBOT,
    SIDES,
    WAIST_JOINTS,
    RobotKinematics,
    load_kinematics,
)

__all__ = [
    "GRASP_POINT_CUP",
    "GRASP_POINT_BAR",
    "PALM_NORMAL",
    "HandTarget",
    "PostureTarget",
    "IKOptions",
    "HandResidual",
    "IKResult",
    "solve_ik",
    "WholeBodyIK",
    "rotation_angle",
]

log = logging.getLogger("lfo_bt.motion")

#: The default robot's grasp points in each palm frame [m] (from its description).
GRASP_POINT_CUP: Mapping[str, tuple[float, float, float]] = ROBOT.grasp_points["cup"]
GRASP_POINT_BAR: Mapping[str, tuple[float, float, float]] = ROBOT.grasp_points["bar"]
#: Palm normal (the direction the fingers curl toward) in each palm frame.
PALM_NORMAL: Mapping[str, tuple[float, float, float]] = ROBOT.palm_normal

_ORIENTATION_MODES = ("full", "axis", "none")


def _unit(v: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    a = np.asarray(v, float).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n < 1e-9:
        raise ValueError(f"{what} must be a finite non-zero 3-vector, got {a!r}")
    return a / n


@dataclass(frozen=True)
class HandTarget:
    """Where one hand's tool point must go, and how much of its orientation matters.

    ``position_world`` is the target of the *tool point* ``p_palm_tool`` (a point fixed in
    the palm frame, e.g. :data:`GRASP_POINT_CUP`), in world coordinates [m].

    Orientation, by ``orientation``:

    * ``"full"`` – the palm frame must have rotation ``R_world_palm``;
    * ``"axis"`` – only the palm axis ``axis_palm`` must point along ``axis_world`` (e.g.
      the palm normal toward a handle; rotation about it is left to the posture);
    * ``"none"`` – position only.
    """

    side: str
    position_world: np.ndarray
    orientation: str = "full"
    R_world_palm: np.ndarray | None = None
    axis_palm: np.ndarray | None = None
    axis_world: np.ndarray | None = None
    p_palm_tool: tuple[float, float, float] = (0.0, 0.0, 0.0)
    position_weight: float = 1.0
    orientation_weight: float = 0.5

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ValueError(f"side must be one of {SIDES}, got {self.side!r}")
        if self.orientation not in _ORIENTATION_MODES:
            raise ValueError(f"orientation must be one of {_ORIENTATION_MODES}, got {self.orientation!r}")
        p = np.asarray(self.position_world, float).reshape(3)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"position_world not finite: {p!r}")
        object.__setattr__(self, "position_world", p)
        object.__setattr__(self, "p_palm_tool", tuple(float(x) for x in self.p_palm_tool))
        if self.orientation == "full":
            if self.R_world_palm is None:
                raise ValueError("orientation='full' needs R_world_palm")
            R = np.asarray(self.R_world_palm, float).reshape(3, 3)
            if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
                raise ValueError("R_world_palm is not a rotation matrix")
            object.__setattr__(self, "R_world_palm", R)
        if self.orientation == "axis":
            if self.axis_palm is None or self.axis_world is None:
                raise ValueError("orientation='axis' needs axis_palm and axis_world")
            object.__setattr__(self, "axis_palm", _unit(self.axis_palm, "axis_palm"))
            object.__setattr__(self, "axis_world", _unit(self.axis_world, "axis_world"))

    @classmethod
    def from_pose(
        cls,
        side: str,
        T_world_tool: np.ndarray,
        p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0),
        **kw: float,
    ) -> HandTarget:
        """Full pose target: the tool frame (palm axes, origin at the tool point) at ``T_world_tool``."""
        T = np.asarray(T_world_tool, float)
        return cls(side, T[:3, 3], "full", R_world_palm=T[:3, :3], p_palm_tool=tuple(p_palm_tool), **kw)

    @classmethod
    def palm_axis(
        cls,
        side: str,
        position_world: Sequence[float],
        axis_world: Sequence[float],
        axis_palm: Sequence[float] | None = None,
        p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0),
        **kw: float,
    ) -> HandTarget:
        """Position + one palm axis (default: the palm normal :data:`PALM_NORMAL`) along ``axis_world``."""
        return cls(
            side,
            np.asarray(position_world, float),
            "axis",
            axis_palm=np.asarray(axis_palm if axis_palm is not None else PALM_NORMAL[side], float),
            axis_world=np.asarray(axis_world, float),
            p_palm_tool=tuple(p_palm_tool),
            **kw,
        )


@dataclass(frozen=True)
class PostureTarget:
    """The demonstrated arm posture of one side: codes in the body frame (x fwd, y left, z up).

    ``side`` is the robot's arm that mimics the demonstrator's arm of the same name (both
    use their own left/right).  ``weight`` scales both axis-alignment tasks.
    """

    side: str
    upper_arm: Direction | str
    forearm: Direction | str
    weight: float = 1.0

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ValueError(f"side must be one of {SIDES}, got {self.side!r}")
        object.__setattr__(self, "upper_arm", Direction(self.upper_arm))
        object.__setattr__(self, "forearm", Direction(self.forearm))


@dataclass(frozen=True)
class IKOptions:
    """Solver settings.  Defaults were tuned on the G1 (see tests/test_motion_ik.py).

    Weights are relative to the hand position task (1.0, error in m).  The posture weight
    must stay ≥ 100× below it so a posture that fights the hand costs < 1 mm of hand error.
    """

    max_iterations: int = 100  # "reach" phase
    posture_seed_iterations: int = 15  # "posture" phase (0 disables)
    polish_iterations: int = 80  # "polish" phase (0 disables); most solves stop after a few
    polish_factor: float = 0.01  # posture weights × this in "polish"
    polish_regularization_factor: float = 1e-4  # waist/arm regularization × this in "polish"
    #   (at full stretch even 5e-5 on the waist cost 1 mm of hand error)
    min_iterations: int = 2
    max_step: float = 0.15  # largest joint change per QP step [rad] (keeps the linearized
    #                        self-collision constraint valid between steps)
    step_tolerance: float = 1e-7  # stop when the largest joint step is below this [rad]
    reach_step_tolerance: float = 1e-4  # "reach" hands over to "polish" below this step [rad]
    position_tolerance: float = 1e-3  # hand error that counts as reached [m]
    orientation_tolerance: float = math.radians(1.0)  # [rad]
    posture_weight: float = 5e-3
    pole_offset_deg: float = 5.0  # aim place-high / place-low this far off the pole
    waist_regularization: float = 5e-2  # pulls the torso upright (posture tasks are torso-relative)
    arm_regularization: float = 1e-5  # pulls arms toward the start configuration
    damping: float = 1e-6  # placo regularization of the step
    self_collision: bool = True
    self_collision_margin: float = 0.01  # distance the QP keeps between checked pairs [m];
    #                                     box–box contacts settle ~5 mm inside it (linearized)
    self_collision_trigger: float = 0.04  # distance at which the constraint activates [m]
    joint_limit_margin: float = 0.01  # kept inside the URDF limits [rad]
    move_other_arm: bool = False  # an arm without hand target or posture keeps its pose
    lock_waist: bool = False  # keep the 3 waist joints where they are
    restarts: int = 3  # extra tries from canonical arm seeds when the hand misses (≤ 3)
    raise_on_failure: bool = True


@dataclass(frozen=True)
class HandResidual:
    """How far one hand ended from its target."""

    position_error: float  # tool point distance to its target [m]
    orientation_error: float  # angle to the target orientation / axis [rad] (0 for "none")
    p_world_tool: np.ndarray  # where the tool point is [m]


@dataclass(frozen=True)
class IKResult:
    """Joint solution and residuals of one IK solve."""

    q: dict[str, float]  # CONTROLLED_JOINTS → [rad]
    q_array: np.ndarray  # same, ordered as CONTROLLED_JOINTS
    hands: dict[str, HandResidual]
    postures: dict[str, tuple[Direction, Direction]]  # side → achieved (upper arm, forearm)
    posture_match: dict[str, bool]  # side → both codes equal the demonstrated ones
    iterations: int
    converged: bool  # steps became small before max_iterations
    reached: bool  # every hand within tolerance
    min_collision_distance: float  # [m], inf without collision model
    messages: list[str] = field(default_factory=list)


def rotation_angle(R: np.ndarray) -> float:
    """Angle of a rotation matrix [rad]."""
    c = (float(np.trace(R)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def _hand_residual(kin: RobotKinematics, t: HandTarget) -> HandResidual:
    T = kin.T_world_frame(PALM_FRAME[t.side])
    p_tool = T[:3, :3] @ np.asarray(t.p_palm_tool) + T[:3, 3]
    pos_err = float(np.linalg.norm(p_tool - t.position_world))
    if t.orientation == "full":
        ori = rotation_angle(t.R_world_palm.T @ T[:3, :3])  # type: ignore[union-attr]
    elif t.orientation == "axis":
        a = T[:3, :3] @ t.axis_palm  # type: ignore[operator]
        ori = math.acos(max(-1.0, min(1.0, float(a @ t.axis_world))))  # type: ignore[operator]
    else:
        ori = 0.0
    return HandResidual(pos_err, ori, p_tool)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3-vector cross product (np.cross costs ~30 µs of axis handling per call here)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    v = _cross(a, b)
    c = float(a @ b)
    if c < -1.0 + 1e-9:  # opposite: half-turn about any axis normal to a
        n = _cross(a, np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0]))
        n /= np.linalg.norm(n)
        return 2.0 * np.outer(n, n) - np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def _basis_with_third(axis: np.ndarray) -> np.ndarray:
    """Rows: two unit vectors normal to ``axis``, then ``axis`` (an orthonormal basis)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = _cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return np.array([e1, _cross(axis, e1), axis])


class _SegmentAxis:
    """Points one arm segment along its code, *relative to the torso* (the body frame).

    A placo relative-orientation task between ``torso_link`` and the segment's link, masked
    to the two rotation components normal to the segment (its twist stays free), re-aimed
    every step at the smallest rotation that turns the segment onto the code direction.
    Being relative, its Jacobian sees that turning the waist turns arm and target alike –
    a world-frame axis-align task instead let the QP lean the torso to "help" the posture
    (measured: the waist ran to its ±0.52 rad limits on a simple approach).
    """

    def __init__(self, solver, kin: RobotKinematics, side: str, which: int, code: Direction, weight: float, pole_deg: float):
        self.kin = kin
        pts = SEGMENT_POINT_FRAMES[side]
        self.a, self.b = pts[which], pts[which + 1]
        # the task acts on the link that carries the segment's distal end
        self.frame = kin.description.segment_task_frames[side][which]
        self.d_body = direction_vector(code, pole_deg)
        self.task = solver.add_relative_orientation_task(BODY_FRAME, self.frame, np.eye(3))
        self.task.mask.set_axises("xy", "custom")
        self.name = f"{side}_{'upper_arm' if which == 0 else 'forearm'}_posture"
        self.weight = weight
        self.task.configure(self.name, "soft", weight)
        self.update()

    def scale(self, factor: float) -> None:
        self.task.configure(self.name, "soft", self.weight * factor)

    def update(self) -> None:
        k = self.kin
        T_world_body = k.T_world_frame(BODY_FRAME)
        R_body_world = T_world_body[:3, :3].T
        pa, pb = k.T_world_frame(self.a)[:3, 3], k.T_world_frame(self.b)[:3, 3]
        seg = R_body_world @ (pb - pa)
        seg /= np.linalg.norm(seg)
        R_body_link = R_body_world @ k.T_world_frame(self.frame)[:3, :3]
        self.task.R_a_b = _rotation_between(seg, self.d_body) @ R_body_link
        self.task.mask.R_custom_world = _basis_with_third(seg)


class _HandTask:
    """The placo tasks of one hand target; re-aims the palm so the *tool point* hits the target."""

    def __init__(self, solver, kin: RobotKinematics, t: HandTarget):
        self.kin, self.t = kin, t
        frame = PALM_FRAME[t.side]
        self.tool = np.asarray(t.p_palm_tool)
        self.axis = None
        if t.orientation == "full":
            T = np.eye(4)
            T[:3, :3] = t.R_world_palm
            T[:3, 3] = t.position_world - t.R_world_palm @ self.tool  # type: ignore[operator]
            self.frame_task = solver.add_frame_task(frame, T)
            self.frame_task.configure(f"{t.side}_hand", "soft", t.position_weight, t.orientation_weight)
            self.pos = None
        else:
            self.frame_task = None
            self.pos = solver.add_position_task(frame, t.position_world.copy())
            self.pos.configure(f"{t.side}_hand_position", "soft", t.position_weight)
            if t.orientation == "axis":
                self.axis = solver.add_axisalign_task(frame, t.axis_palm, t.axis_world)
                self.axis.configure(f"{t.side}_hand_axis", "soft", t.orientation_weight)
        self.update()

    def configure(self, priority: str, scale: float = 1.0) -> None:
        """Switch between soft (weights × ``scale``) and hard (exact, in the QP's equalities)."""
        t = self.t
        if self.frame_task is not None:
            self.frame_task.configure(f"{t.side}_hand", priority, t.position_weight * scale, t.orientation_weight * scale)
        else:
            self.pos.configure(f"{t.side}_hand_position", priority, t.position_weight * scale)
            if self.axis is not None:
                self.axis.configure(f"{t.side}_hand_axis", priority, t.orientation_weight * scale)

    def update(self) -> None:
        if self.pos is not None:
            R = self.kin.T_world_frame(PALM_FRAME[self.t.side])[:3, :3]
            self.pos.target_world = self.t.position_world - R @ self.tool


def _describe_offenders(kin: RobotKinematics, hands: Sequence[HandTarget], opts: IKOptions) -> str:
    parts = []
    for t in hands:
        r = _hand_residual(kin, t)
        parts.append(f"{t.side} hand {r.position_error * 1000:.1f} mm / {math.degrees(r.orientation_error):.1f}° off")
    q = kin.q()
    lim = kin.robot
    near = []
    for n, v in zip(CONTROLLED_JOINTS, q):
        lo, hi = lim.get_joint_limits(n)
        if v <= lo + opts.joint_limit_margin + 1e-3 or v >= hi - opts.joint_limit_margin - 1e-3:
            near.append(n)
    if near:
        parts.append("at joint limits: " + ", ".join(near))
    if kin.with_collisions and opts.self_collision:
        parts.append(f"closest self-collision pair {kin.self_collision_distance() * 1000:.1f} mm")
    return "; ".join(parts)


#: Canonical right-arm restart seeds [rad] (shoulder pitch, roll, yaw, elbow) of the robot;
#: the left arm uses the mirror image (roll and yaw negated).
_RIGHT_SEEDS = ROBOT.ik_restart_seeds


def _restart_seeds(sides: Sequence[str], n: int) -> list[dict[str, float]]:
    out = []
    for pitch, roll, yaw, elbow in _RIGHT_SEEDS[: max(0, n)]:
        seed: dict[str, float] = {j: 0.0 for j in WAIST_JOINTS}
        for s in sides:
            m = 1.0 if s == "right" else -1.0
            arm = ARM_JOINTS[s]
            seed.update({arm[0]: pitch, arm[1]: m * roll, arm[2]: m * yaw, arm[3]: elbow, arm[4]: 0.0, arm[5]: 0.0, arm[6]: 0.0})
        out.append(seed)
    return out


def solve_ik(
    kin: RobotKinematics,
    hands: Sequence[HandTarget],
    postures: Sequence[PostureTarget] = (),
    q_start: Mapping[str, float] | np.ndarray | None = None,
    options: IKOptions = IKOptions(),
) -> IKResult:
    """Solve whole-body IK on ``kin`` (its base pose must already be set).

    Starts from ``q_start`` (controlled joints; default: ``kin``'s current state), iterates
    placo QP steps to convergence, and leaves ``kin`` at the solution.  Hand joints and
    the floating base never move.  Raises :class:`PlanningError` when the QP is infeasible
    or (with ``options.raise_on_failure``) when a hand ends outside tolerance.
    """
    import placo  # deferred, see kinematics

    if not hands and not postures:
        raise ValueError("solve_ik needs at least one hand target or posture")
    sides_h = [t.side for t in hands]
    if len(set(sides_h)) != len(sides_h):
        raise ValueError(f"one target per hand, got {sides_h}")
    if q_start is not None:
        kin.set_q(q_start)
    active = set(sides_h) | {p.side for p in postures}

    robot = kin.robot
    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    for s in SIDES:
        for j in HAND_JOINTS[s]:
            solver.mask_dof(j)
        if not options.move_other_arm and s not in active:
            for j in ARM_JOINTS[s]:
                solver.mask_dof(j)
    if options.lock_waist:
        for j in WAIST_JOINTS:
            solver.mask_dof(j)
    solver.enable_joint_limits(True)
    # trust region: placo's velocity limits bound |dq| ≤ v_max·dt per step
    solver.dt = 0.01
    robot.set_velocity_limits(options.max_step / solver.dt)
    solver.enable_velocity_limits(True)
    solver.add_regularization_task(options.damping)

    hand_tasks = [_HandTask(solver, kin, t) for t in hands]
    seg_tasks = []
    for p in postures:
        w = options.posture_weight * p.weight
        seg_tasks.append(_SegmentAxis(solver, kin, p.side, 0, p.upper_arm, w, options.pole_offset_deg))
        seg_tasks.append(_SegmentAxis(solver, kin, p.side, 1, p.forearm, w, options.pole_offset_deg))

    waist = solver.add_joints_task()
    waist.set_joints({j: 0.0 for j in WAIST_JOINTS})
    waist.configure("waist_upright", "soft", options.waist_regularization)
    arm_ref = solver.add_joints_task()
    arm_ref.set_joints({j: float(robot.get_joint(j)) for s in active for j in ARM_JOINTS[s]})
    arm_ref.configure("arm_regularization", "soft", options.arm_regularization)

    use_collisions = options.self_collision and kin.with_collisions
    if use_collisions:
        sc = solver.add_avoid_self_collisions_constraint()
        sc.configure("self_collisions", "hard", 1.0)
        sc.self_collisions_margin = options.self_collision_margin
        sc.self_collisions_trigger = options.self_collision_trigger

    # keep a margin inside the URDF limits while solving; restore afterwards
    saved = {}
    for n in CONTROLLED_JOINTS:
        lo, hi = robot.get_joint_limits(n)
        saved[n] = (float(lo), float(hi))
        m = options.joint_limit_margin
        robot.set_joint_limits(n, lo + m, hi - m)
        v = robot.get_joint(n)
        robot.set_joint(n, min(max(v, lo + m), hi - m))
    robot.update_kinematics()

    def hands_close(fraction: float) -> bool:
        for t in hands:
            r = _hand_residual(kin, t)
            if r.position_error > fraction * options.position_tolerance:
                return False
            if t.orientation != "none" and r.orientation_error > fraction * options.orientation_tolerance:
                return False
        return True

    def iterate(phase: str, n_max: int, tol: float, close: float = 0.0) -> tuple[int, bool]:
        """Run up to ``n_max`` QP steps; True when the largest joint step fell below ``tol``
        (or, with ``close`` > 0, when every hand is within ``close`` × its tolerance)."""
        for i in range(1, n_max + 1):
            q_before = kin.q()
            try:
                solver.solve(True)
            except RuntimeError as e:
                raise PlanningError(
                    f"IK QP infeasible in phase {phase!r}, step {i} ({e}); {_describe_offenders(kin, hands, options)}"
                ) from e
            robot.update_kinematics()
            step = float(np.max(np.abs(kin.q() - q_before)))
            for h in hand_tasks:
                h.update()
            for sg in seg_tasks:
                sg.update()
            if i >= options.min_iterations and (step < tol or (close and step < 1e-3 and hands_close(close))):
                return i, True
        return n_max, False

    def run_phases() -> tuple[int, bool]:
        # Phase "posture": without hand tasks, bend the arm into the demonstrated shape – a
        # seed on the demonstrated branch, so the hand task does not fold the elbow the
        # other way (skipped when the start already shows the demonstrated codes, e.g.
        # warm starts along a path).  Phase "reach": hand + posture, both soft.  Phase
        # "polish": posture and regularization weakened, so the posture costs (almost) no
        # hand accuracy.  (A hard hand task was tried for "polish": it oscillates near
        # wrist singularities.)
        its = 0
        for h in hand_tasks:
            h.configure("soft", 1.0)
        for sg in seg_tasks:
            sg.scale(1.0)
        waist.configure("waist_upright", "soft", options.waist_regularization)
        arm_ref.configure("arm_regularization", "soft", options.arm_regularization)
        on_branch = all(kin.posture_codes(p.side) == (p.upper_arm, p.forearm) for p in postures)
        if seg_tasks and options.posture_seed_iterations and hand_tasks and not on_branch:
            for h in hand_tasks:
                h.configure("soft", 0.0)
            for sg in seg_tasks:
                sg.scale(1.0 / options.posture_weight)
            # waist locked: it cannot change a torso-relative posture, only drift
            if not options.lock_waist:
                for j in WAIST_JOINTS:
                    solver.mask_dof(j)
            n, _ = iterate("posture", options.posture_seed_iterations, 1e-4)
            its += n
            if not options.lock_waist:
                for j in WAIST_JOINTS:
                    solver.unmask_dof(j)
            for h in hand_tasks:
                h.configure("soft", 1.0)
            for sg in seg_tasks:
                sg.scale(1.0)
        n, conv = iterate("reach", options.max_iterations, options.reach_step_tolerance)
        its += n
        if hand_tasks and options.polish_iterations:
            for sg in seg_tasks:
                sg.scale(options.polish_factor)
            fr = options.polish_regularization_factor
            waist.configure("waist_upright", "soft", options.waist_regularization * fr)
            arm_ref.configure("arm_regularization", "soft", options.arm_regularization * fr)
            n, conv = iterate("polish", options.polish_iterations, options.step_tolerance, close=0.2)
            its += n
        return its, conv

    def worst_error() -> float:
        return max((_hand_residual(kin, t).position_error for t in hands), default=0.0)

    # Restarts: a start far from the answer can leave the hand in a local minimum (arm
    # folded against a limit or the torso; ~2 % of random reachable targets from the zero
    # pose without posture).  Then retry from a few canonical arm seeds; keep the best.
    seeds: list[dict[str, float] | None] = [None] + _restart_seeds(sorted(active), options.restarts)
    converged, it = False, 0
    best: tuple[float, np.ndarray] | None = None
    last_error: PlanningError | None = None
    try:
        for k, seed in enumerate(seeds):
            if seed is not None:
                if best is not None:
                    kin.set_q(best[1])  # other arm / waist as in the best try
                for n_, v in seed.items():
                    lo, hi = robot.get_joint_limits(n_)
                    robot.set_joint(n_, min(max(v, lo), hi))
                robot.update_kinematics()
                if use_collisions and kin.self_collision_distance() < options.self_collision_margin:
                    continue  # a seed in collision cannot be pushed out reliably
                for h in hand_tasks:
                    h.update()
                for sg in seg_tasks:
                    sg.update()
                log.debug("IK restart %d/%d", k, len(seeds) - 1)
            try:
                n, converged = run_phases()
            except PlanningError as e:
                last_error = e
                continue
            it += n
            err = worst_error()
            if use_collisions and kin.self_collision_distance() < 0.0:
                err += 1.0  # any collision-free answer beats a penetrating one
            if best is None or err < best[0]:
                best = (err, kin.q())
            if not hand_tasks or hands_close(1.0):
                break
        if best is None:
            assert last_error is not None
            raise last_error
        kin.set_q(best[1])
    finally:
        for n_, (lo, hi) in saved.items():
            robot.set_joint_limits(n_, lo, hi)

    residuals = {t.side: _hand_residual(kin, t) for t in hands}
    achieved = {s: kin.posture_codes(s) for s in SIDES}
    match = {p.side: achieved[p.side] == (p.upper_arm, p.forearm) for p in postures}
    reached = all(
        r.position_error <= options.position_tolerance
        and (t.orientation == "none" or r.orientation_error <= options.orientation_tolerance)
        for t, r in zip(hands, residuals.values())
    )
    msgs = []
    for t in hands:
        r = residuals[t.side]
        msgs.append(f"{t.side} hand {r.position_error * 1000:.2f} mm, {math.degrees(r.orientation_error):.2f}°")
    for p in postures:
        if not match[p.side]:
            msgs.append(
                f"{p.side} posture {achieved[p.side][0].value}/{achieved[p.side][1].value} "
                f"instead of {p.upper_arm.value}/{p.forearm.value}"
            )
    dist = kin.self_collision_distance() if kin.with_collisions else math.inf
    q = kin.q()
    result = IKResult(
        q=dict(zip(CONTROLLED_JOINTS, map(float, q))),
        q_array=q,
        hands=residuals,
        postures=achieved,
        posture_match=match,
        iterations=it,
        converged=converged,
        reached=reached,
        min_collision_distance=dist,
        messages=msgs,
    )
    if options.raise_on_failure and not reached:
        raise PlanningError(f"IK did not reach the target after {it} iterations: {_describe_offenders(kin, hands, options)}")
    return result


class WholeBodyIK:
    """Stateful wrapper: one model, a fixed pelvis pose, warm starts between solves."""

    def __init__(
        self,
        T_world_base: np.ndarray | None = None,
        options: IKOptions = IKOptions(),
        kinematics: RobotKinematics | None = None,
    ):
        self.kin = kinematics if kinematics is not None else load_kinematics()
        if T_world_base is not None:
            self.kin.set_T_world_base(T_world_base)
        self.options = options

    @property
    def q(self) -> np.ndarray:
        """Current (last solved) controlled-joint positions [rad]."""
        return self.kin.q()

    def set_q(self, q: Mapping[str, float] | np.ndarray) -> None:
        """Set the warm start, e.g. to the measured joint state before planning."""
        self.kin.set_q(q)

    def solve(
        self,
        hands: Sequence[HandTarget],
        postures: Sequence[PostureTarget] = (),
        q_start: Mapping[str, float] | np.ndarray | None = None,
        options: IKOptions | None = None,
    ) -> IKResult:
        """:func:`solve_ik` from ``q_start`` or from the last solution."""
        return solve_ik(self.kin, hands, postures, q_start, options or self.options)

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
        Returns joint positions (len(waypoints) × len(CONTROLLED_JOINTS)) [rad], ready for
        :func:`lfo_bt.motion.timing.time_parameterize`.  Raises :class:`PlanningError` when
        a waypoint fails or two neighbours differ by more than ``max_joint_step`` [rad] (a
        branch flip that a joint-space interpolation would turn into a sweep).
        """
        if q_start is not None:
            self.kin.set_q(q_start)
        per_wp = len(postures) == len(waypoints) and all(isinstance(p, Sequence) for p in postures)
        first = options or self.options
        # after the first waypoint every solve is warm-started next to its answer: restarts
        # and posture seeding could only jump to another arm branch between two samples
        following = dataclasses.replace(first, restarts=0, posture_seed_iterations=0)
        out = []
        prev = self.kin.q()
        for i, wp in enumerate(waypoints):
            pst = postures[i] if per_wp else postures  # type: ignore[index]
            try:
                res = self.solve(wp, pst, None, first if i == 0 else following)  # type: ignore[arg-type]
            except PlanningError as e:
                raise PlanningError(f"waypoint {i}/{len(waypoints)}: {e}") from e
            jump = float(np.max(np.abs(res.q_array - prev)))
            if i > 0 and jump > max_joint_step:
                j = CONTROLLED_JOINTS[int(np.argmax(np.abs(res.q_array - prev)))]
                raise PlanningError(f"waypoint {i}: joint {j} jumps {jump:.2f} rad (> {max_joint_step}); path too coarse or branch flip")
            out.append(res.q_array)
            prev = res.q_array
        return np.array(out)
