"""What a decoder behaviour works with: the backend, the environment model, motion
planning from the measured state, and the world queries the guards share.

One :class:`DecoderContext` per run.  It caches the world state once per control cycle
(guards and leaves read it many times; the backend builds it once), remembers what each
hand holds, records why the tree failed, and owns the safe stop: a jerk-limited ruckig
brake from the last commanded joint state, streamed until the arm rests.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from lfo_bt.backend import Backend, WorldState
from lfo_bt.errors import PlanningError, TaskFailure
from lfo_bt.model.posture import PostureSequence
from lfo_bt.motion.ik import PostureTarget
from lfo_bt.motion.ik_posture import posture_path
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays, load_kinematics
from lfo_bt.motion.online import stop_trajectory
from lfo_bt.decoder.bridge import LockStep, SteppedBackend
from lfo_bt.decoder.posture_watch import PostureWatch
from lfo_bt.motion.ik import HandTarget
from lfo_bt.motion.primitives import Guard, PrimitiveResult, Primitives
from lfo_bt.tasks import Check

__all__ = ["DecoderContext"]


class DecoderContext:
    """Shared state of one run on one backend.

    ``force_override`` [N] replaces every task's modelled force magnitude (``--force``).
    ``velocity_scale`` / ``acceleration_scale`` scale the joint limits the planner uses.

    For task plugins (the members a behaviour or postcondition may use):

    * the world: :meth:`world` (cached per control cycle), :meth:`time`, ``environment``,
      :meth:`body_of`, :meth:`is_articulation`, :meth:`tilt_deg`;
    * the hands: ``active_hand``, :meth:`held_object`, :meth:`holding`, ``grasp_positions``;
      a free object's support: :meth:`supported`;
    * planning and motion: :meth:`tool_pose` (at the commanded joints, where plans start),
      :meth:`measured_tool_pose`, :meth:`plan`, :meth:`execute` (a guard returning a reason
      stops the motion; that is a :class:`TaskFailure` unless the behaviour catches it),
      :meth:`move`, :meth:`command_hand`, :meth:`command_joints`, ``robot.step()`` /
      ``robot.wait(s)`` (one control period / some seconds of the script's time), ``dt``;
    * parameters: :meth:`force` (``--force`` or the model's), ``posture_weight``;
    * retargeting: :meth:`plan_reachable` (the reachable part of a path), ``retargeted``
      (append ``lfo_bt.motion.retarget.Retargeted(...).as_dict()``: ``report.retargeted``);
    * the report: ``notes`` — a dict of measurements that goes into ``--report`` as
      ``notes`` (for a person to read; a postcondition judges its behaviour's ``outcome``,
      never ``notes``).
    """

    def __init__(
        self,
        backend: Backend,
        force_override: float | None = None,
        velocity_scale: float = 0.5,
        acceleration_scale: float = 0.5,
        posture_weight: float = 0.1,
        on_cycle: Callable[[DecoderContext], None] | None = None,
    ):
        self.backend = backend
        self.environment = backend.environment
        self.dt = 1.0 / float(backend.control_rate)
        self.force_override = force_override
        self.velocity_scale = velocity_scale
        self.acceleration_scale = acceleration_scale
        self.posture_weight = posture_weight  #: scale of the demonstrated posture's IK weight
        self.on_cycle = on_cycle  #: called after every control period (a disturbance in a test, a viewer's sync)
        #: how closely the manipulating arm takes the demonstrated posture (``report.posture``);
        #: its own kinematics instance, so measuring never disturbs the planner's
        self.posture_watch = PostureWatch(load_kinematics(with_collisions=False))
        self.posture_targeted: dict[str, bool] = {}  #: node label → the planner was given the demonstrated posture
        #: node label → the planned paths' waypoints that could not follow the posture, and why (issue 14)
        self.posture_infeasible: dict[str, list[dict[str, Any]]] = {}
        self.running: LockStep | None = None  #: the behaviour script being stepped now
        #: the backend as scripts see it: ``step()`` waits for the tree's next tick
        self.robot = SteppedBackend(backend, lambda: self.running, self.world, self.command_joints, self.command_hand)
        self.primitives = Primitives(self.robot, velocity_scale, acceleration_scale)
        self.held: dict[str, str | None] = {"right": None, "left": None}
        self.active_hand = "right"
        self.last_released: str | None = None
        self.grasp_positions: dict[str, np.ndarray] = {}  #: object → where it was grasped [m]
        self.tool_points: dict[tuple[str, str], tuple[float, float, float]] = {}  #: (hand, object) → palm-frame point holding it
        #: (hand, object) → the direction the hand came in to grasp it, palm frame (a release backs out the other way)
        self.grasp_approaches: dict[tuple[str, str], tuple[float, float, float]] = {}
        #: (hand, object) → where the planar base stood when the hand closed on it (x, y, yaw,
        #: the mount's frame; a mobile mount): a door closed again is closed from there
        self.grasp_bases: dict[tuple[str, str], np.ndarray] = {}
        self.failures: list[tuple[str, str]] = []
        self.planned: list[tuple[str, float, float]] = []  #: (what, toppra duration, executed duration) [s]
        self.notes: dict[str, Any] = {}  #: per-run measurements tasks leave for the report
        #: per operation index, how its furniture moved from the model's nominal layout (lfo_bt.decoder.site)
        self.site_motions: dict[int, Any] = {}
        #: what was executed short of the demonstration, and why (``report.retargeted``)
        self.retargeted: list[dict[str, Any]] = []
        self._world: WorldState | None = None
        #: the belief about objects and articulations when perception is noisy (None: the
        #: world as the backend gives it; :mod:`lfo_bt.skills.estimation`)
        self.estimator = _estimator(self, backend)
        self._lim = limits_arrays(CONTROLLED_JOINTS)
        self.max_limit_violation = 0.0  #: largest excursion of a measured joint past its limit [rad]
        self.worst_joint = ""
        w = self.world()
        self._q_cmd = w.q(CONTROLLED_JOINTS)
        self._dq_cmd = np.zeros(len(CONTROLLED_JOINTS))

    # --- the clock and the world ----------------------------------------------------------
    def world(self) -> WorldState:
        if self._world is None or (self.estimator is not None and self.estimator.stale()):
            w = self.backend.world()
            self._world = w if self.estimator is None else self.estimator(w)
        return self._world

    def time(self) -> float:
        return self.world().time

    def step(self) -> None:
        """Advance the backend one control period (the tree's side of the cycle), and watch
        the measured joints against their limits."""
        self._world = None
        self.backend.advance(1)
        q = self.world().q(CONTROLLED_JOINTS)
        over = np.maximum(self._lim["lower"] - q, q - self._lim["upper"])
        k = int(np.argmax(over))
        if over[k] > self.max_limit_violation:
            self.max_limit_violation, self.worst_joint = float(over[k]), CONTROLLED_JOINTS[k]
        self.posture_watch.sample(self.world())
        if self.on_cycle is not None:
            self.on_cycle(self)

    # --- commands -------------------------------------------------------------------------
    def command_joints(self, q: Mapping[str, float]) -> None:
        self.backend.set_joint_targets(q)
        self._world = None  # the world's joint_targets changed
        new = self._q_cmd.copy()
        for i, n in enumerate(CONTROLLED_JOINTS):
            if n in q:
                new[i] = q[n]
        self._dq_cmd = (new - self._q_cmd) / self.dt
        self._q_cmd = new

    def commanded_q(self) -> np.ndarray:
        """Last commanded positions of the controlled joints [rad], CONTROLLED_JOINTS order."""
        return self._q_cmd.copy()

    def command_hand(self, side: str, closure: float | str) -> None:
        self.backend.set_hand(side, closure)  # type: ignore[arg-type]
        self._world = None

    def safe_stop(self, max_time: float = 2.0, settle: float = 0.4) -> float:
        """Brake the arms from the last commanded state with ruckig, then hold the stop
        pose for ``settle`` [s] so the arm (which lags its targets) comes to rest; returns
        the braking duration [s].

        Velocity is clipped to the limits first: a finite-difference estimate of a jump
        (e.g. the first target of a new trajectory) is not a real speed.
        """
        self.primitives.stop_base()
        dq = np.clip(self._dq_cmd, -self._lim["velocity"], self._lim["velocity"])
        try:
            stop = stop_trajectory(self._q_cmd, dq)
        except PlanningError:
            self.backend.set_joint_targets(dict(zip(CONTROLLED_JOINTS, self._q_cmd.tolist())))
            return 0.0
        n = min(int(math.ceil(stop.duration / self.dt)), int(max_time / self.dt))
        for k in range(1, n + 1):
            self.command_joints(stop.joint_targets(k * self.dt))
            self.step()
        self._q_cmd, self._dq_cmd = stop.sample(stop.duration)[0], np.zeros_like(self._dq_cmd)
        for _ in range(int(round(settle / self.dt))):
            self.step()
        self.notes["safe_stop_s"] = round(stop.duration, 3)
        return stop.duration

    # --- planning -------------------------------------------------------------------------
    def force(self, skill: Any, default: float = 5.0) -> float:
        """The force magnitude to regulate [N]: ``--force`` if given, else the model's."""
        if self.force_override is not None:
            return self.force_override
        return float(getattr(skill, "force", default))

    def tool_pose(self, side: str, p_palm_tool: Sequence[float]) -> np.ndarray:
        """Tool pose at the *commanded* joints (forward kinematics) [world] — where plans
        start, so a Cartesian path and its first joint configuration agree even while the
        arm lags its targets (under load, against a handle)."""
        return self.primitives.commanded_tool_pose(side, p_palm_tool, self.world())

    def measured_tool_pose(self, side: str, p_palm_tool: Sequence[float]) -> np.ndarray:
        """Tool pose of the measured palm [world]."""
        return self.primitives.tool_pose(side, p_palm_tool, self.world())

    def plan(
        self,
        side: str,
        poses: Sequence[np.ndarray],
        p_palm_tool: Sequence[float],
        postures: Sequence[PostureTarget] | Sequence[Sequence[PostureTarget]] = (),
        what: str = "move",
        orientation: str = "full",
        tolerance: float = 0.002,
        move_base: bool = True,
        lock_waist: bool = False,
    ) -> np.ndarray:
        """Joint path (N × CONTROLLED_JOINTS, then the base joints when it moves the base)
        [rad, m] putting the tool on each of ``poses``.

        Starts from the *commanded* joints (the arm may still be settling onto them), so a
        new path joins the previous one without a step.  ``orientation="upright"``
        constrains only the palm's spread axis to its current world direction — a held cup
        stays upright while the yaw about the vertical is left to the IK (a cylinder does
        not care, and a fixed yaw over a long carry runs the wrist into its limits);
        ``orientation="bar"`` leaves the roll about a held bar handle (the palm's z) free
        within ±30° (:meth:`lfo_bt.motion.ik.HandTarget.bar`).
        ``tolerance`` [m]: the IK's position tolerance per sample, millimetres at contact,
        looser in free space.  On a mobile mount the planar base is in the IK (heavily
        weighted: it moves only when the arm alone cannot reach), unless ``move_base`` is
        False (a force-regulated slide streams its own arm-only path).  ``lock_waist``: the
        waist stays where it is commanded, too (a release's retreat beside an open door: a
        turning waist carries the idle arm into the panel).  Raises :class:`PlanningError`
        (a TaskFailure).
        """
        Q, stop = self.plan_reachable(side, poses, p_palm_tool, postures, what, orientation, tolerance, move_base,
                                      lock_waist=lock_waist)
        if stop is not None:
            raise PlanningError(f"{what}: no motion: {stop[1]}")
        return Q

    def plan_reachable(
        self,
        side: str,
        poses: Sequence[np.ndarray],
        p_palm_tool: Sequence[float],
        postures: Sequence[PostureTarget] | Sequence[Sequence[PostureTarget]] = (),
        what: str = "move",
        orientation: str = "full",
        tolerance: float = 0.002,
        move_base: bool = True,
        base_weight: float | None = None,
        base_goals: Any = None,
        posture_waist_weight: float | None = None,
        lock_waist: bool = False,
    ) -> tuple[np.ndarray, tuple[int, str] | None]:
        """Like :meth:`plan`, but a path that cannot be followed to its end gives the part that
        can: (joint path from the start through the last reachable pose, (index of the first
        pose out of reach, why)), or (whole path, None).  For retargeting.  ``base_weight``
        replaces the base's regularization (lighter: the base steps along, e.g. back from a
        swinging door); ``base_goals`` per waypoint where it pulls (see
        :meth:`lfo_bt.motion.ik.WholeBodyIK.solve_path_prefix`); ``posture_waist_weight``: the
        waist's regularization while a posture is on (``IKOptions.posture_waist_regularization``)."""
        if not poses:
            raise PlanningError(f"{what}: empty path")
        ik = self.primitives.ik
        opts = dataclasses.replace(ik.options, position_tolerance=tolerance, move_base=ik.options.move_base and move_base)
        if base_weight is not None:
            opts = dataclasses.replace(opts, base_regularization=base_weight)
        if posture_waist_weight is not None:
            opts = dataclasses.replace(opts, posture_waist_regularization=posture_waist_weight)
        if lock_waist:  # see plan(): only a caller that asks changes the options
            opts = dataclasses.replace(opts, lock_waist=True)
        ik.set_q(dict(zip(CONTROLLED_JOINTS, self._q_cmd)))
        q0 = ik.path_q(opts)  # with the measured base when plans move it
        if orientation == "upright":
            up = self.tool_pose(side, p_palm_tool)[:3, 2]
            wps = [[HandTarget(side, T[:3, 3], "axis", axis_palm=np.array([0.0, 0.0, 1.0]), axis_world=up, p_palm_tool=tuple(p_palm_tool))] for T in poses]
        elif orientation == "bar":  # a held bar handle: the roll about the bar is free within ±30°
            wps = [[HandTarget.bar(side, T, p_palm_tool)] for T in poses]
        else:
            wps = [[HandTarget.from_pose(side, T, p_palm_tool)] for T in poses]
        Q, stop = ik.solve_path_prefix(wps, postures, max_joint_step=0.35, options=opts, base_goals=base_goals)
        if ik.posture_yielded:  # issue 14: the waypoints that could not follow the posture, and why
            entry = {"what": what, "waypoints": [i for i, _, _ in ik.posture_yielded], "of": len(poses), "why": ik.posture_yielded[0][2][:200]}
            self.notes.setdefault("posture_infeasible", []).append(entry)
            if self.running is not None:
                self.posture_infeasible.setdefault(self.running.name, []).append(entry)
        if ik.posture_misfit:  # issue 14: ... and those where the posture does not fit the robot's body there
            d = np.array([v for _, v in ik.posture_misfit])
            entry = {"what": what, "waypoints": [i for i, _ in ik.posture_misfit], "of": len(poses),
                     "why": f"proportions or stance: laid along the robot's arm from its shoulder, the demonstrated codes put "
                            f"the wrist a median {np.median(np.linalg.norm(d, axis=1)) * 100:.0f} cm from the hand's target "
                            f"(height {np.median(d[:, 2]) * 100:+.0f} cm, across {np.median(np.linalg.norm(d[:, :2], axis=1)) * 100:.0f} cm)"}
            self.notes.setdefault("posture_infeasible", []).append(entry)
            if self.running is not None:
                self.posture_infeasible.setdefault(self.running.name, []).append(entry)
        return np.vstack([q0, Q]), stop

    def path_joints(self, Q: np.ndarray) -> tuple[str, ...]:
        """The joints of a planned path's columns (controlled joints, then the base's if any)."""
        return self.primitives.path_names(Q)

    def execute(self, Q: np.ndarray, what: str, guard: Guard | None = None, speed: float = 1.0, settle: float = 0.1) -> PrimitiveResult:
        """Time a joint path with toppra and stream it (a script call: it takes ticks).
        ``speed`` (0, 1] scales the limits further (slow contact approaches).  A stopped
        guard or an infeasible timing is a :class:`TaskFailure`."""
        p = self.primitives
        vs, acc = p.velocity_scale, p.acceleration_scale
        p.velocity_scale, p.acceleration_scale = vs * speed, acc * speed
        try:
            r = p.execute(Q, guard, what, settle=settle)
        finally:
            p.velocity_scale, p.acceleration_scale = vs, acc
        if "planned" in r.detail:
            self.planned.append((what, float(r.detail["planned"]), float(r.duration)))
        if not r.ok:
            raise TaskFailure(r.reason)
        return r

    def move(self, side: str, poses: Sequence[np.ndarray], p_palm_tool: Sequence[float], what: str, guard: Guard | None = None,
             speed: float = 1.0, settle: float = 0.1, step: float = 0.01, **plan_kw: Any) -> PrimitiveResult:
        """Straight segments from the current tool pose through ``poses``: :meth:`plan_move`,
        then :meth:`execute`."""
        return self.execute(self.plan_move(side, poses, p_palm_tool, what, step=step, **plan_kw), what, guard, speed, settle)

    def plan_move(self, side: str, poses: Sequence[np.ndarray], p_palm_tool: Sequence[float], what: str, step: float = 0.01,
                  **plan_kw: Any) -> np.ndarray:
        """The joint path of straight segments from the current tool pose through ``poses``
        (samples ``step`` [m] apart), for a behaviour that reworks it before :meth:`execute`.
        With ``task=``, the task's demonstrated posture is a soft target along the path
        (:meth:`posture_targets`); ``posture=`` gives one explicitly; if no path honours it, the path is planned without it
        and ``notes["posture_dropped"]`` says so."""
        from lfo_bt.motion.primitives import waypoint_poses

        path = waypoint_poses([self.tool_pose(side, p_palm_tool), *poses], step=step)[1:]
        task = plan_kw.pop("task", None)
        posture = plan_kw.pop("posture", None)
        if posture:
            postures = [posture] * len(path)
        else:
            # the code at the end of the task's segment.  issue 14: the time-mapped sequence here
            # (posture_path) took the carry to 86 % / 82 % agreement (69 % / 34 % with the end code,
            # synth seeds 1000-1004, fixed stand), but the arm re-shaping along the carry doubled its
            # robot time and the cup example was lost from the hand on 2 more of 10 kitchen-variation
            # seeds (mobile; docs/posture.md, Partial) — not taken until the carry holds the cup
            postures = self.posture_targets(task.posture, side, len(path), task.t_end) if task is not None else []
        try:
            Q = self.plan(side, path, p_palm_tool, postures, what=what, **plan_kw)
            if postures and self.running is not None and self.posture_weight > 0:
                self.posture_targeted[self.running.name] = True
        except PlanningError as exc:
            if not postures:
                raise
            # the posture is a preference, the hand target is the task: plan without it
            self.notes.setdefault("posture_dropped", []).append({"what": what, "why": str(exc)[:200]})
            Q = self.plan(side, path, p_palm_tool, (), what=what, **plan_kw)
        return Q

    def posture_path(self, task: Any, side: str, n: int, share: tuple[float, float] = (0.0, 1.0), ramp: bool = True) -> list[list[PostureTarget]]:
        """The demonstrated posture of ``task`` along ``n`` path samples covering ``share`` of
        its segment: time-mapped, code switches smoothed on the sphere, entered gradually from
        the arm's shape at the commanded joints (:func:`lfo_bt.motion.ik_posture.posture_path`),
        weight :attr:`posture_weight` (``ramp=False``: no gradual entry, for one free-space
        solve such as a handle's pre-pose); empty
        at weight 0 or without a posture.  Marks the running task as posture-targeted."""
        if task is None:
            return []
        posture = getattr(task, "posture", None)
        if posture is None or self.posture_weight <= 0 or n <= 0:
            return []
        ik = self.primitives.ik  # the arm's shape at the commanded joints, where the path starts
        ik.set_q(dict(zip(CONTROLLED_JOINTS, self._q_cmd)))
        out = posture_path(posture, side, getattr(task, "t_start", None), getattr(task, "t_end", None), n, self.posture_weight, share,
                           pole_offset_deg=ik.options.pole_offset_deg, start=ik.kin.segment_vectors_body(side) if ramp else None)
        if out and self.running is not None:
            self.posture_targeted[self.running.name] = True
        return out

    def posture_targets(self, posture: PostureSequence | None, side: str, n: int, t_end: float | None = None) -> list[list[PostureTarget]]:
        """The demonstrated arm posture as soft IK targets (weight :attr:`posture_weight`)
        for ``n`` path samples: the codes the arm held at the end of the demonstrated
        segment — how the person held the arm where the move ends.  Not frame by frame: a
        code switch is a 45° jump of the target direction, and following it sample by sample
        made the IK leap between branches mid-path (elbow jumps of 0.8 rad)."""
        if posture is None or not posture.frames or n == 0:
            return []
        f = posture.at(posture.frames[-1].t if t_end is None else t_end)
        return [[PostureTarget(side, getattr(f, f"{side}_upper_arm"), getattr(f, f"{side}_forearm"), weight=self.posture_weight)]] * n

    # --- world queries shared by guards and tasks -----------------------------------------
    def body_of(self, name: str) -> str:
        """The MuJoCo body a hand touches when it holds ``name`` (object or articulation)."""
        for o in self.environment.objects:
            if o.name == name:
                return o.body
        for a in self.environment.articulations:
            if a.name == name:
                return a.body or a.name.replace("-", "_")
        known = [o.name for o in self.environment.objects] + [a.name for a in self.environment.articulations]
        raise TaskFailure(f"no object or articulation {name!r} in scene {self.environment.scene!r}; known: {', '.join(known)}")

    def is_articulation(self, name: str) -> bool:
        return any(a.name == name for a in self.environment.articulations)

    def held_object(self, side: str) -> str | None:
        return self.held.get(side)

    def tilt_deg(self, obj: str, world: WorldState | None = None) -> float:
        w = world or self.world()
        return math.degrees(w.objects[obj].tilt)

    def grasp_precondition(self, grasp: Any) -> Check:
        """Before a grasp: the object is where the environment model says, the hand is free."""
        s = grasp.skill
        w = self.world()
        try:
            body = self.body_of(s.object)
        except TaskFailure as exc:
            return Check(False, str(exc))
        if self.held.get(s.hand) is not None:
            return Check(False, f"the {s.hand} hand already holds {self.held[s.hand]}")
        if w.hands[s.hand].bodies - {body}:
            return Check(False, f"the {s.hand} hand is not free: it touches {', '.join(sorted(w.hands[s.hand].bodies))}")
        try:
            area = self.environment.area(s.location)
        except KeyError as exc:
            return Check(False, str(exc.args[0]))
        if self.is_articulation(s.object):
            return Check(True, f"{s.object} present; {s.hand} hand free")
        if s.object not in w.objects:
            return Check(False, f"{s.object} is not in the scene")
        p = w.objects[s.object].position
        if not area.contains(p, margin=0.03):
            return Check(False, f"{s.object} is not in {s.location}: it is at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m")
        return Check(True, f"{s.object} in {s.location}; {s.hand} hand free")

    def holding(self, side: str, obj: str) -> Check:
        """The hand holds ``obj`` (an object or a handle): the thumb presses it against a finger
        or the palm, each side above ``guards.MIN_GRIP_N`` (:func:`lfo_bt.decoder.guards.opposition`).
        A backend that does not split hand forces by part falls back to thumb-and-finger contact."""
        from lfo_bt.decoder.guards import opposition

        h = self.world().hands[side]
        body = self.body_of(obj)
        if h.thumb_force_by_body or h.finger_force_by_body or h.palm_force_by_body or not h.bodies:
            return opposition(h, body, obj)
        if h.thumb_and_finger(body):
            return Check(True, f"{obj}: thumb and finger touch it (this backend gives no per-part forces)")
        return Check(False, f"{obj} is not in the {side} hand (touching {', '.join(sorted(h.bodies)) or 'nothing'})")

    #: A free object counts as upright below this tilt [deg] (the contact guard of a push).
    UPRIGHT_DEG = 20.0

    def supported(self, obj: str) -> Check:
        """``obj`` rests on a surface (it touches something else than a hand, with a normal
        force) and stands upright: the guard of a non-prehensile operation."""
        w = self.world()
        if obj not in w.objects:
            return Check(False, f"{obj} is not in the scene")
        touching = {b: f for b, f in w.object_contacts.get(obj, {}).items() if f > 0.0}
        tilt = math.degrees(w.objects[obj].tilt)
        if not touching:
            return Check(False, f"{obj} is supported by nothing (tilt {tilt:.0f}°)")
        if tilt > self.UPRIGHT_DEG:
            return Check(False, f"{obj} tipped: tilt {tilt:.0f}°")
        return Check(True, f"{obj} on {', '.join(sorted(touching))}, tilt {tilt:.0f}°")

    # --- failures -------------------------------------------------------------------------
    def record_failure(self, node: str, reason: str) -> None:
        self.failures.append((node, reason))

    def failure_reason(self) -> str:
        return f"{self.failures[0][0]}: {self.failures[0][1]}" if self.failures else ""


def _estimator(ctx: DecoderContext, backend: Any) -> Any:
    """A :class:`lfo_bt.skills.estimation.WorldEstimator` when the backend's perception reports
    an error (``perception_sigma_m`` > 0, :mod:`lfo_bt.perception`), else None."""
    from lfo_bt.skills.estimation import WorldEstimator, perception_sigma  # lazy: skills imports this module

    sigma = perception_sigma(backend)
    return WorldEstimator(ctx, sigma) if sigma > 0 else None
