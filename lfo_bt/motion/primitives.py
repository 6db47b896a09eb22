"""Physical manipulation primitives the decoder's leaves call: move, approach, grasp, release.

Why: every task (paper Table I) ends up as a few of the same physical actions — move the
hand's tool point along a line, an arc about a hinge axis, or through waypoints; approach
or retreat along an axis; close the hand on an object until it holds; open it and check
it let go.  Each is planned the same way, from the *measured* state:

    Cartesian tool path (1 cm / 5° samples)  →  placo IK per sample (WholeBodyIK.solve_path)
    →  toppra timing under the joint limits  →  streamed to the backend at its control rate

and every streamed period may check a guard that reads the real world (is the cup still
between the fingers? did the door follow?).  A failing guard stops the arm with ruckig's
jerk-limited brake and the primitive returns a failed :class:`PrimitiveResult` — it never
raises for a physical failure; it raises :class:`lfo_bt.errors.PlanningError` only when no
motion can be planned.

Tool points are points fixed in the palm frame (e.g. ``GRASP_POINT_CUP``); a tool *pose*
is the palm's orientation placed at that point.  Units: m, rad, s, N; world frame.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.backend import Backend, WorldState
from lfo_bt.errors import PlanningError
from lfo_bt.motion.cartesian import interpolate_poses
from lfo_bt.motion.ik import HandTarget, IKOptions, PostureTarget, WholeBodyIK, base_q_from_world
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays, load_kinematics, pose_matrix
from lfo_bt.motion.online import stop_trajectory
from lfo_bt.motion.timing import time_parameterize

__all__ = [
    "Guard",
    "PrimitiveResult",
    "rotation_about",
    "arc_poses",
    "line_poses",
    "waypoint_poses",
    "tool_pose",
    "Primitives",
    "path_ik_options",
]

log = logging.getLogger("lfo_bt.motion.primitives")

#: How strongly the base's velocity command corrects its pose error while following a plan
#: [1/s]: an error of 1 cm adds 2 cm/s, well inside the 0.3 m/s walking limit.
BASE_TRACKING_GAIN_PER_S = 2.0

#: A guard reads the world and returns ``None`` while all is well, else the reason to stop.
Guard = Callable[[WorldState], "str | None"]


@dataclass(frozen=True)
class PrimitiveResult:
    """Outcome of one primitive: ``ok``, a one-line ``reason``, and the world at the end."""

    ok: bool
    reason: str
    world: WorldState
    duration: float  # robot time spent [s]
    detail: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok


# --- Cartesian paths (pure) -----------------------------------------------------------------


def rotation_about(axis: Sequence[float], angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` [rad] about unit ``axis`` (right-hand rule)."""
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def line_poses(T_start: np.ndarray, T_goal: np.ndarray, step: float = 0.01, rot_step: float = math.radians(5)) -> list[np.ndarray]:
    """Straight line from ``T_start`` to ``T_goal`` (orientation slerped), ≤ ``step`` [m] apart."""
    return interpolate_poses(T_start, T_goal, max_step_m=step, max_step_rad=rot_step)


def arc_poses(
    T_start: np.ndarray,
    center: Sequence[float],
    axis: Sequence[float],
    angle: float,
    step: float = 0.01,
    rot_step: float = math.radians(3),
    turn: float = 1.0,
) -> list[np.ndarray]:
    """The tool point carried about the line through ``center`` along ``axis`` by
    ``angle`` [rad] — a point on a door handle as the door turns about its hinge.

    The orientation turns by ``turn`` × the angle about the same axis (through the tool
    point): 1 is rigid, as if welded to the door; a hand holding a round bar parallel to
    the hinge may turn less (it rotates about the bar), which keeps the wrist off its
    limits on a wide swing.
    """
    T0 = np.asarray(T_start, float)
    c = np.asarray(center, float)
    r = T0[:3, 3] - c
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    radius = float(np.linalg.norm(r - a * (r @ a)))
    n = max(2, 1 + int(math.ceil(max(abs(angle) * radius / step, abs(angle) / rot_step))))
    out = []
    for s in np.linspace(0.0, 1.0, n):
        R = rotation_about(a, s * angle)
        T = np.eye(4)
        T[:3, :3] = rotation_about(a, s * angle * turn) @ T0[:3, :3]
        T[:3, 3] = c + R @ r
        out.append(T)
    return out


def waypoint_poses(poses: Sequence[np.ndarray], step: float = 0.01, rot_step: float = math.radians(5)) -> list[np.ndarray]:
    """Straight segments through ``poses`` (each sampled like :func:`line_poses`)."""
    if len(poses) < 2:
        raise ValueError("need at least two poses")
    out: list[np.ndarray] = [np.asarray(poses[0], float)]
    for a, b in zip(poses[:-1], poses[1:]):
        out.extend(line_poses(a, b, step, rot_step)[1:])
    return out


def tool_pose(T_world_palm: np.ndarray, p_palm_tool: Sequence[float]) -> np.ndarray:
    """Tool pose: palm orientation, origin at the palm-frame point ``p_palm_tool``."""
    T = np.array(T_world_palm, float)
    T[:3, 3] = T[:3, 3] + T[:3, :3] @ np.asarray(p_palm_tool, float)
    return T


# --- the primitives -------------------------------------------------------------------------


def path_ik_options(**overrides) -> IKOptions:
    """IK settings for following a path: no restarts from canonical seeds (a restart jumps
    to another arm branch between two samples 1 cm apart) and a stronger pull toward the
    previous sample."""
    fields = IKOptions.__dataclass_fields__
    defaults = {
        "restarts": 0,
        "posture_seed_iterations": 0,
        # pull each solve toward its warm start (the previous sample) and keep the torso
        # upright: without this the 4-dimensional null space drifts and consecutive samples
        # of a door arc differ by up to 1 rad in the wrist (measured on the kitchen door)
        "arm_regularization": 1e-3,
        "waist_regularization": 1e-2,
    }
    kw = {k: v for k, v in defaults.items() if k in fields}
    kw.update(overrides)
    return IKOptions(**kw)


class Primitives:
    """Primitives on one backend, with one IK model fixed at the scene's robot mount.

    ``velocity_scale`` / ``acceleration_scale`` scale the planning limits of
    :mod:`lfo_bt.motion.kinematics` (gentle by default: a full cup, a door).
    ``guard_every`` checks guards every n control periods (world snapshots cost ~0.1 ms).
    """

    def __init__(
        self,
        backend: Backend,
        velocity_scale: float = 0.5,
        acceleration_scale: float = 0.5,
        ik_options: IKOptions | None = None,
        guard_every: int = 2,
        path_step: float = 0.01,  # [m]
    ):
        self.backend = backend
        mount = backend.environment.robot
        self.T_world_base = pose_matrix(mount.base_position, mount.base_quaternion)
        #: "mobile": the IK model has the planar base, set from the measured base at every plan
        self.mount = getattr(backend, "mount", "fixed")
        base_source = (lambda: backend.base_state().pose) if self.mount == "mobile" else None  # type: ignore[attr-defined]
        self.ik = WholeBodyIK(
            T_world_base=self.T_world_base,
            options=ik_options or path_ik_options(move_base=self.mount == "mobile"),
            kinematics=load_kinematics(mount=self.mount),
            base_source=base_source,
        )
        self.velocity_scale = velocity_scale
        self.acceleration_scale = acceleration_scale
        self.guard_every = max(1, int(guard_every))
        self.path_step = path_step
        self.rate = float(backend.control_rate)

    # -- reading --
    def tool_pose(self, side: str, p_palm_tool: Sequence[float], world: WorldState | None = None) -> np.ndarray:
        """Measured tool pose of ``side`` [world]."""
        w = world or self.backend.world()
        return tool_pose(w.palms[side], p_palm_tool)

    def commanded_q(self, world: WorldState | None = None) -> np.ndarray:
        """The joint targets now held (CONTROLLED_JOINTS order) [rad].

        Paths start here, not at the measured joints: after a grasp the object pushes the
        arm a little off its targets, and restarting the IK from that deflected state can
        land it on another branch; starting at the held targets keeps the streamed targets
        continuous and the arm on its branch.
        """
        w = world or self.backend.world()
        return np.array([w.joint_targets[n] for n in CONTROLLED_JOINTS])

    def commanded_tool_pose(self, side: str, p_palm_tool: Sequence[float], world: WorldState | None = None) -> np.ndarray:
        """Tool pose of ``side`` at the held joint targets (forward kinematics) [world]."""
        self.ik.set_q(dict(zip(CONTROLLED_JOINTS, self.commanded_q(world))))
        return tool_pose(self.ik.kin.T_world_frame(f"{side}_hand_palm_link"), p_palm_tool)

    # -- planning + streaming --
    def plan(
        self,
        side: str,
        poses: Sequence[np.ndarray],
        p_palm_tool: Sequence[float],
        postures: Sequence[PostureTarget] = (),
        world: WorldState | None = None,
    ) -> np.ndarray:
        """Joint path (N × CONTROLLED_JOINTS) [rad] putting the tool on each pose, from the measured state."""
        self.ik.set_q(dict(zip(CONTROLLED_JOINTS, self.commanded_q(world))))
        q0 = self.ik.path_q()
        wps = [[HandTarget.from_pose(side, T, p_palm_tool)] for T in poses]
        Q = self.ik.solve_path(wps, postures, max_joint_step=0.5)
        return np.vstack([q0, Q])

    def path_names(self, Q: np.ndarray) -> tuple[str, ...]:
        """The joints of a path's columns: the controlled joints, and the base's when it has them."""
        names = tuple(CONTROLLED_JOINTS)
        if Q.shape[1] == len(names) + len(self.ik.kin.base_joints) and self.ik.kin.base_joints:
            return names + self.ik.kin.base_joints
        if Q.shape[1] != len(names):
            raise PlanningError(f"a joint path has {Q.shape[1]} columns; expected {len(names)} (or {len(names) + 3} with the base)")
        return names

    def command_base(self, q_base: np.ndarray, dq_base: np.ndarray) -> None:
        """Drive the planar base along its planned joint trajectory the way a walking robot is
        driven: a velocity command (planned rate + feedback on the measured pose) in the
        robot's heading frame."""
        st = self.backend.base_state()  # type: ignore[attr-defined]
        meas = base_q_from_world(self.T_world_base, st.pose)
        err = np.asarray(q_base, float) - meas
        err[2] = (err[2] + math.pi) % (2 * math.pi) - math.pi
        v = np.asarray(dq_base, float) + BASE_TRACKING_GAIN_PER_S * err
        c, s_ = math.cos(meas[2]), math.sin(meas[2])
        self.backend.set_base_velocity(c * v[0] + s_ * v[1], -s_ * v[0] + c * v[1], v[2])  # type: ignore[attr-defined]

    def stop_base(self) -> None:
        """Command the base to stand (the locomotion ramps down within its limits)."""
        if self.mount == "mobile":
            self.backend.set_base_velocity(0.0, 0.0, 0.0)  # type: ignore[attr-defined]

    def execute(self, Q: np.ndarray, guard: Guard | None = None, what: str = "move", settle: float = 0.15) -> PrimitiveResult:
        """Time ``Q`` with toppra and stream it; stop safely if ``guard`` objects."""
        b = self.backend
        t0 = b.world().time
        try:
            traj = self._time(Q)
        except PlanningError as exc:
            return PrimitiveResult(False, f"{what}: timing failed: {exc}", b.world(), 0.0)
        ts, q, dq = traj.at_rate(self.rate)
        names = tuple(CONTROLLED_JOINTS)
        k = len(names)
        with_base = Q.shape[1] > k
        for i in range(1, len(ts)):
            b.set_joint_targets(dict(zip(names, q[i, :k].tolist())))
            if with_base:
                self.command_base(q[i, k:], dq[i, k:])
            b.advance(1)
            if guard is not None and i % self.guard_every == 0:
                w = b.world()
                why = guard(w)
                if why is not None:
                    self._brake(q[i, :k], dq[i, :k])
                    w = b.world()
                    return PrimitiveResult(False, f"{what}: stopped at {ts[i]:.2f}/{traj.duration:.2f} s: {why}", w, w.time - t0)
        if with_base:
            self.stop_base()
        if settle > 0:
            b.wait(settle)
        w = b.world()
        if guard is not None:
            why = guard(w)
            if why is not None:
                return PrimitiveResult(False, f"{what}: {why}", w, w.time - t0)
        err = float(np.max(np.abs(w.q(names) - q[-1, :k])))
        return PrimitiveResult(True, f"{what}: done in {traj.duration:.2f} s", w, w.time - t0, {"tracking_error": err, "planned": traj.duration})

    def _time(self, Q: np.ndarray):
        """toppra timing, with retries for the two ways a real IK path trips it.

        * A path whose consecutive IK samples jitter (0.2 rad steps between 1 cm samples
          happen in the null space) gets a spline with huge curvature at the knots, and
          toppra crawls (measured: 427 s for a 6 s door arc).  Retry with a smoothing spline
          (0.01 rad RMS, a few mm at the hand).
        * Near a joint limit (the IK keeps only 0.01 rad) the spline overshoots it and
          toppra refuses.  Retry with the samples pulled 0.04 rad inside the limits.
        """
        names = self.path_names(Q)
        lim = limits_arrays(names)
        v = lim["velocity"] * self.velocity_scale
        t_min = float(np.sum(np.max(np.abs(np.diff(Q, axis=0)) / v, axis=1)))  # lower bound [s]
        Qc = np.clip(Q, lim["lower"] + 0.04, lim["upper"] - 0.04)
        Qc[0] = Q[0]
        last: Exception | None = None
        for W, smoothing in ((Q, 0.0), (Q, 0.01), (Qc, 0.0), (Qc, 0.01)):
            try:
                traj = time_parameterize(W, names, self.velocity_scale, self.acceleration_scale, smoothing=smoothing)
            except PlanningError as exc:
                last = exc
                continue
            if traj.duration <= 10.0 * (t_min + 0.5):
                return traj
            last = PlanningError(f"timing degenerate: {traj.duration:.1f} s for a path of at least {t_min:.1f} s")
            log.debug("%s; retrying", last)
        assert last is not None
        raise last

    def _brake(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Jerk-limited stop from the commanded state (ruckig), streamed at the control rate."""
        self.stop_base()
        try:
            stop = stop_trajectory(q, dq)
        except PlanningError:
            self.backend.set_joint_targets(dict(zip(CONTROLLED_JOINTS, q.tolist())))
            return
        n = max(1, int(math.ceil(stop.duration * self.rate)))
        for k in range(1, n + 1):
            qk, _ = stop.sample(k / self.rate)
            self.backend.set_joint_targets(dict(zip(CONTROLLED_JOINTS, qk.tolist())))
            self.backend.step(1)

    def move_through(
        self,
        side: str,
        poses: Sequence[np.ndarray],
        p_palm_tool: Sequence[float],
        guard: Guard | None = None,
        postures: Sequence[PostureTarget] = (),
        what: str = "move",
    ) -> PrimitiveResult:
        """Plan IK through ``poses`` (already finely sampled) and execute."""
        try:
            Q = self.plan(side, poses, p_palm_tool, postures)
        except PlanningError as exc:
            return PrimitiveResult(False, f"{what}: no motion: {exc}", self.backend.world(), 0.0)
        return self.execute(Q, guard, what)

    def move_offset(self, side: str, delta_world: Sequence[float], p_palm_tool: Sequence[float], guard: Guard | None = None, what: str = "offset", **kw) -> PrimitiveResult:
        """Translate the tool by ``delta_world`` [m], keeping the measured orientation."""
        T0 = self.commanded_tool_pose(side, p_palm_tool)
        T1 = T0.copy()
        T1[:3, 3] += np.asarray(delta_world, float)
        return self.move_through(side, line_poses(T0, T1, self.path_step)[1:], p_palm_tool, guard, what=what, **kw)

    def move_arc(
        self,
        side: str,
        center: Sequence[float],
        axis: Sequence[float],
        angle: float,
        p_palm_tool: Sequence[float],
        guard: Guard | None = None,
        what: str = "arc",
        turn: float = 1.0,
        **kw,
    ) -> PrimitiveResult:
        """Carry the tool point about the axis through ``center`` by ``angle`` [rad]; the hand
        turns by ``turn`` × ``angle`` (see :func:`arc_poses`)."""
        T0 = self.commanded_tool_pose(side, p_palm_tool)
        return self.move_through(side, arc_poses(T0, center, axis, angle, self.path_step, turn=turn)[1:], p_palm_tool, guard, what=what, **kw)

    def move_waypoints(self, side: str, poses: Sequence[np.ndarray], p_palm_tool: Sequence[float], guard: Guard | None = None, what: str = "waypoints", **kw) -> PrimitiveResult:
        """Straight segments from the current tool pose through ``poses``."""
        T0 = self.commanded_tool_pose(side, p_palm_tool)
        return self.move_through(side, waypoint_poses([T0, *poses], self.path_step)[1:], p_palm_tool, guard, what=what, **kw)

    def move_to(self, side: str, T_goal: np.ndarray, p_palm_tool: Sequence[float], guard: Guard | None = None, what: str = "move to",
                postures: Sequence[PostureTarget] = ()) -> PrimitiveResult:
        """Free-space move: one IK solve for ``T_goal`` (restarts allowed; ``postures``: the arm
        shape to reach it with, issue 14), then a straight joint-space move there.  The hand's
        path in between is not a line and nothing checks it against the furniture: use it only
        where the way is clear (away from objects)."""
        q0 = self.commanded_q()
        try:
            try:
                # the posture shapes the arm; the waist stays where it is (turned toward the
                # posture, the torso stood nearer a door the hand then swung: panel-clearance
                # cuts at 38° on the example fridge, issue 14)
                res = self.ik.solve([HandTarget.from_pose(side, T_goal, p_palm_tool)], postures, q_start=dict(zip(CONTROLLED_JOINTS, q0)),
                                    options=IKOptions(lock_waist=bool(postures)))
            except PlanningError:
                if not postures:
                    raise
                # the posture is a preference, the hand target is the task
                res = self.ik.solve([HandTarget.from_pose(side, T_goal, p_palm_tool)], q_start=dict(zip(CONTROLLED_JOINTS, q0)), options=IKOptions())
        except PlanningError as exc:
            return PrimitiveResult(False, f"{what}: no motion: {exc}", self.backend.world(), 0.0)
        return self.execute(np.vstack([q0, (q0 + res.q_array) / 2, res.q_array]), guard, what)

    def approach(
        self,
        side: str,
        T_goal: np.ndarray,
        axis_world: Sequence[float],
        distance: float,
        p_palm_tool: Sequence[float],
        guard: Guard | None = None,
        via: Sequence[np.ndarray] = (),
        free_space: bool = False,
        postures: Sequence[PostureTarget] = (),
    ) -> PrimitiveResult:
        """Go to a pre-pose ``distance`` [m] back from ``T_goal`` along ``axis_world`` (the
        direction of the final motion), already in the goal orientation, then move straight
        in along the axis.  ``via``: optional tool poses to pass on the way to the pre-pose;
        ``free_space``: reach the pre-pose by :meth:`move_to` (a joint-space move) instead
        of a Cartesian line — for long moves with a large rotation, away from objects.
        ``postures``: the arm shape held on the way and along the straight approach (issue 14).

        The goal orientation is reached *before* the final straight segment (robots/g1/NOTES.md:
        moving and rotating at once near a handle swept the fingers through it).
        """
        a = np.asarray(axis_world, float)
        a = a / np.linalg.norm(a)
        T_pre = np.array(T_goal, float)
        T_pre[:3, 3] -= distance * a
        if free_space and not via:
            r = self.move_to(side, T_pre, p_palm_tool, what="to pre-pose", postures=postures)
        else:
            r = self.move_waypoints(side, [*via, T_pre], p_palm_tool, what="to pre-pose", postures=postures)
        if not r:
            return r
        r2 = self.move_through(side, line_poses(self.commanded_tool_pose(side, p_palm_tool), T_goal, self.path_step * 0.7)[1:], p_palm_tool, guard,
                               postures=postures, what="approach")
        return PrimitiveResult(r2.ok, r2.reason, r2.world, r.duration + r2.duration, r2.detail)

    def retreat(self, side: str, axis_world: Sequence[float], distance: float, p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0)) -> PrimitiveResult:
        """Move the hand ``distance`` [m] along ``axis_world`` (away from what it held)."""
        a = np.asarray(axis_world, float)
        return self.move_offset(side, a / np.linalg.norm(a) * distance, p_palm_tool, what="retreat")

    # -- hands --
    def grasp(
        self,
        side: str,
        body: str,
        closure: float = 1.0,
        close_time: float = 0.6,
        min_force: float = 2.0,
        timeout: float = 1.5,
        stall_speed: float = 0.2,
    ) -> PrimitiveResult:
        """Close the hand on ``body`` until it is pinched and the fingers stall; verify.

        The closure is ramped over ``close_time`` [s] to ``closure``; success when the
        thumb *and* an opposing finger touch ``body``, the contact force on it is at least
        ``min_force`` [N] and the finger joints move slower than ``stall_speed`` [rad/s].
        """
        b = self.backend
        t0 = b.world().time
        n_ramp = max(1, int(round(close_time * self.rate)))
        fingers = [j for j in b.joint_names() if j.startswith(f"{side}_hand_")]
        w = b.world()
        for k in range(1, int(round(timeout * self.rate)) + 1):
            b.set_hand(side, closure * min(1.0, k / n_ramp))  # type: ignore[arg-type]
            w = b.step(1)
            if k >= n_ramp and k % 2 == 0:
                h = w.hands[side]
                speed = max(abs(w.joint_velocities[j]) for j in fingers)
                if h.thumb_and_finger(body) and h.force_by_body.get(body, 0.0) >= min_force and speed < stall_speed:
                    # the grip figure is the squeeze (thumb against fingers + palm), not the sum of
                    # every contact's normal force, which counts it twice and the weight besides
                    return PrimitiveResult(True, f"grasped {body}: squeeze {h.squeeze_N(body):.1f} N (thumb against "
                                                 f"fingers and palm)", w, w.time - t0,
                                           {"force": h.force_by_body[body], "squeeze_N": h.squeeze_N(body)})
        h = w.hands[side]
        speed = max(abs(w.joint_velocities[j]) for j in fingers)
        if not h.thumb_and_finger(body):
            why = f"{body} not pinched (thumb touches {sorted(h.thumb_bodies) or 'nothing'}, fingers touch {sorted(h.finger_bodies) or 'nothing'})"
        elif h.force_by_body.get(body, 0.0) < min_force:
            why = f"grip on {body} too weak ({h.force_by_body.get(body, 0.0):.1f} N < {min_force} N)"
        else:
            why = f"fingers did not stall on {body} ({speed:.2f} rad/s)"
        return PrimitiveResult(False, f"grasp: {why}", w, w.time - t0)

    def release(self, side: str, body: str | None = None, open_time: float = 0.4, timeout: float = 1.0) -> PrimitiveResult:
        """Open the hand and wait until it touches ``body`` (default: anything) no more."""
        b = self.backend
        t0 = b.world().time
        n_ramp = max(1, int(round(open_time * self.rate)))
        start = b.world().hands[side].closure
        w = b.world()
        for k in range(1, int(round(timeout * self.rate)) + 1):
            b.set_hand(side, start * max(0.0, 1.0 - k / n_ramp))  # type: ignore[arg-type]
            w = b.step(1)
            h = w.hands[side]
            free = (body not in h.bodies) if body else not h.bodies
            if k >= n_ramp and free:
                return PrimitiveResult(True, f"released {body or 'hand'}", w, w.time - t0)
        return PrimitiveResult(False, f"release: hand still touches {sorted(w.hands[side].bodies)}", w, w.time - t0)
