"""Force skills: regulate a press (sliding or in place), limit the hand's force along an axis,
and record, per task, the force demonstrated and the force measured.

**What the measured forces are.**  Every figure here is read from contact forces the backend
reports, never from commanded-vs-measured joint tracking (no stiffness model is assumed):

* the *press* of a held object on a surface is its normal contact force with everything but
  the hands (``WorldState.object_contacts``) minus the object's weight share along the press
  axis (:func:`press_force`); the weight is measured, as the object's total support — the
  hand's net vertical force on it plus its surface force — while it is still
  (:func:`supported_weight_N`);
* the *hand's force along an axis* is the projection of the net force the hand's contacts
  exert on a body (``HandContact.net_force_by_body``, normal and friction, world frame)
  (:func:`hand_force_along`).

**Limits** (:class:`ForceLimit`): a detaching or articulation task may strain along its axis
up to the model's force (or ``--force``) plus :data:`FORCE_MARGIN` (40 %), judged on the
running mean over :data:`LIMIT_WINDOW_S` (a part accelerating for a moment is not a part
that needs more); beyond that the task stops and fails, naming the force.  The limit is a
stop, not a cap: the motion is position-controlled, so the force may rise past the limit in
the few control periods before the stop (a latched fridge door: ~50 N in 0.08 s).

The sliding press:

An admittance loop on the press depth (PI): every control period the filtered contact force of
the object on the surface (:func:`lfo_bt.skills.contact.surface_force`) is compared with the
target; the commanded depth along the press axis moves :data:`ADMITTANCE_M_PER_NS` per newton of
error per second, plus :data:`ADMITTANCE_P_M_PER_N` per newton of the error now.  The depth
enters the joint targets through one joint-space direction of "pressing deeper" computed at the
middle of the path (a wipe patch is small; one direction serves it).  What was felt comes back
as a :class:`ForceTrace`, so a postcondition judges the force that was measured, not the one
that was commanded.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, limits_arrays
from lfo_bt.motion.primitives import waypoint_poses
from lfo_bt.motion.timing import time_parameterize
from lfo_bt.backend import WorldState
from lfo_bt.skills.contact import surface_force
from lfo_bt.skills.grasping import grasp_point

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = [
    "ForceTrace",
    "PressTrace",
    "ForceLimit",
    "ForceRecord",
    "regulated_slide",
    "press_in_place",
    "press_force",
    "supported_weight_N",
    "hand_force_along",
    "record_force",
    "ADMITTANCE_M_PER_NS",
    "FORCE_MARGIN",
    "LIMIT_WINDOW_S",
    "PRESS_BAND",
]

#: admittance gain [m/(N s)]: the press depth moves this fast per newton of error.  0.004 until
#: 2026-12-17: the arm's vertical give at the sponge is ~1 mm/N and changes along a stroke (the
#: depth that gives 5 N went 5 -> 14 mm over one 7 cm pass), so the depth drifted at ~6 mm/s,
#: which that gain followed only 1.5 N short, and the reversals overshot to 10-15 N (fixed
#: stand, the person's postures: 73-76 % of the stroke in band; kitchen variation seeds 1, 6, 7)
ADMITTANCE_M_PER_NS = 0.02
#: [m/N] proportional share of the admittance: the depth also moves at once by this much per
#: newton of error (a PI loop: the step of friction reversing at a stroke's end is answered
#: within a period, not after the integral has wound through it)
ADMITTANCE_P_M_PER_N = 0.001
MAX_PRESS_M = 0.03  #: [m] deepest the tool is commanded below the path
MAX_LIFT_M = 0.01  #: [m] highest the tool is commanded above the path (force too high)
FORCE_FILTER = 0.3  #: low-pass weight of a new force reading per control period
PRESS_FIRST_S = 0.8  #: [s] pressing in place before the slide starts
SLIDE_SPEED = 0.5  #: share of the planner's limits while sliding under force
PATH_STEP_M = 0.01  #: [m] spacing of the path's samples
PATH_TOLERANCE_M = 0.003  #: [m] IK tolerance along the path
PRESS_PROBE_M = 0.01  #: [m] depth of the probe that gives the joint-space press direction
#: A detaching or articulation task fails when its hand needs more than the model's force
#: plus this share of it.
FORCE_MARGIN = 0.4
#: [s] a limit judges the running mean of the force over this window (measured in the kitchen,
#: seeds 1–3: while the examples' parts move, the hand's force along the motion stays under
#: 2.5 N; on a latched fridge door it passes 14 N within 0.1 s)
LIMIT_WINDOW_S = 0.25
LIMIT_MIN_SPAN_S = 0.05  #: [s] nor before it has seen this long a stretch (a single sample is noisy)
PRESS_BAND = 0.3  #: NC-PC: the press must be within ± this share of the force ...
PRESS_BAND_FLOOR_N = 0.3  #: ... or of this many newtons, whichever is larger (a 0 N place)
PRESS_RAMP_S = 1.2  #: [s] NC-PC: pressing in place before the press is measured
PRESS_MEASURE_S = 0.4  #: [s] NC-PC: the window the press is measured over
#: [m/(N s)] NC-PC's admittance gain: stiffer than the wipe's (a cup on a shelf is rigid; the
#: give is the arm's and the grip's), so the overshoot of stopping on contact is taken out
#: within the ramp
PRESS_ADMITTANCE_M_PER_NS = 0.012
UP = np.array([0.0, 0.0, 1.0])


def hand_force_along(world: WorldState, side: str, axis: Sequence[float], bodies: Sequence[str] | None = None) -> float:
    """The net force the ``side`` hand exerts along the unit ``axis`` [N] on ``bodies`` (default:
    everything it touches), from its contacts' force vectors (``HandContact.net_force_by_body``)."""
    h = world.hands[side]
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    f = np.zeros(3)
    for b, v in h.net_force_by_body.items():
        if bodies is None or b in bodies:
            f += np.asarray(v, float)
    return float(f @ a)


def supported_weight_N(world: WorldState, side: str, obj: str, body: str) -> float:
    """The weight of a still, held ``obj`` (MuJoCo body ``body``) [N]: what holds it up — the
    hand's net upward force on it plus its normal force on the surfaces under it (a horizontal
    surface).  Measured, so an object of any mass is pressed and lifted by the same rule."""
    return max(0.0, hand_force_along(world, side, UP, [body]) + surface_force(world, obj))


def press_force(world: WorldState, obj: str, axis: Sequence[float], weight_N: float) -> float:
    """How hard ``obj`` is pressed onto its surface along ``axis`` (into the surface) [N]: its
    normal contact force with everything but the hands, minus the share of its weight
    ``weight_N`` that acts along ``axis`` (all of it for a press straight down)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return surface_force(world, obj) - weight_N * max(0.0, float(-a @ UP))


@dataclass
class ForceLimit:
    """A guard on the hand's force along an axis: trips when the running mean over
    :data:`LIMIT_WINDOW_S` (at least :data:`LIMIT_MIN_SPAN_S` of samples) exceeds ``model_N`` ×
    (1 + ``margin``).  ``peak_N`` is the largest such running mean; :attr:`measured_N` is what
    the report gives."""

    part: str  #: what is pulled (for the reason)
    model_N: float  #: the model's force, or ``--force``
    margin: float = FORCE_MARGIN
    window_s: float = LIMIT_WINDOW_S

    def __post_init__(self) -> None:
        self._samples: list[tuple[float, float]] = []
        self._t0: float | None = None
        self._full = False
        self._sum, self._n = 0.0, 0
        self.peak_N = -math.inf
        self.mean_N = 0.0

    @property
    def limit_N(self) -> float:
        return round(self.model_N * (1.0 + self.margin), 9)

    @property
    def measured_N(self) -> float | None:
        """The task's measured force [N]: the largest running mean, or, for a motion shorter
        than :data:`LIMIT_MIN_SPAN_S`, the mean of all it saw (None: nothing seen)."""
        if self._full:
            return self.peak_N
        return self._sum / self._n if self._n else None

    def update(self, force_N: float, t_s: float) -> str | None:
        """Feed the force along the axis [N] at robot time ``t_s`` [s] (every period or every
        few); a reason when the mean over the last :attr:`window_s` exceeds the limit."""
        if not self._samples and self._t0 is None:
            self._t0 = float(t_s)
        self._samples.append((float(t_s), float(force_N)))
        full = t_s - self._t0 >= min(LIMIT_MIN_SPAN_S, self.window_s)  # enough seen to judge
        while self._samples[0][0] < t_s - self.window_s:
            self._samples.pop(0)
        self.mean_N = float(np.mean([f for _, f in self._samples]))
        self._sum, self._n = self._sum + float(force_N), self._n + 1
        if not full:
            return None
        self._full = True
        self.peak_N = max(self.peak_N, self.mean_N)
        if self.mean_N > self.limit_N:
            return (f"the {self.part} needs more than {self.limit_N:.3g} N "
                    f"(limit {self.model_N:.3g} N + {self.margin * 100:.0f} %; {self.mean_N:.1f} N over the last {min(self.window_s, t_s - self._t0):.2f} s)")
        return None


@dataclass(frozen=True)
class ForceRecord:
    """One task's force, for ``report.tasks[i].force``: what the model asked, what was used
    (``--force`` overrides), what was measured, and what the number means for this task type."""

    meaning: str  #: e.g. "press of the object on the surface, weight excluded"
    demonstrated_N: float  #: the task model's force
    commanded_N: float  #: the force used: ``--force`` if given, else the model's
    measured_N: float | None  #: what was measured (see ``meaning``); None when never measured
    limit_N: float | None = None  #: a detaching / articulation task's force limit
    within: bool | None = None  #: NC-PC: the press within its band; a limit: never exceeded


def record_force(ctx: DecoderContext, task: object, record: ForceRecord) -> None:
    """Keep ``record`` for the report's entry of ``task`` (the latest run of it wins)."""
    ctx.notes.setdefault("forces", {})[id(task)] = record


@dataclass(frozen=True)
class ForceTrace:
    """What a regulated slide measured, one sample per control period of the slide."""

    target_N: float
    forces_N: np.ndarray  #: filtered object–surface normal force [N]
    object_path: np.ndarray  #: (n, 3) object positions [m, world]
    duration_s: float  #: the slide's planned duration [s]
    raw_N: np.ndarray | None = None  #: unfiltered object–surface normal force per sample [N]
    depth_m: np.ndarray | None = None  #: the admittance's commanded depth per sample [m]

    def share_in_band(self, band: float = 0.5) -> float:
        """Share of the samples with the force within ±``band`` of the target."""
        f = self.forces_N
        return float(np.mean(np.abs(f - self.target_N) <= band * self.target_N)) if len(f) else 0.0

    @property
    def median_N(self) -> float:
        return float(np.median(self.forces_N)) if len(self.forces_N) else 0.0


def regulated_slide(ctx: DecoderContext, side: str, obj: str, poses: Sequence[np.ndarray], press_axis: Sequence[float],
                    force_N: float, progress: Callable[[str], None] = lambda m: None, label: str = "sliding",
                    squeeze: bool = True) -> ForceTrace:
    """Slide the held ``obj``'s tool point through ``poses`` (4×4, world) from where it is, pressing
    along ``press_axis`` (unit, into the surface) with ``force_N`` [N].  ``squeeze`` re-commands
    the hand closed every period (fingers stall at their torque limit on a soft object)."""
    point = grasp_point(ctx, side, obj)
    press = np.asarray(press_axis, float) / np.linalg.norm(press_axis)
    T0 = ctx.tool_pose(side, point)
    path = waypoint_poses([T0, *poses], step=PATH_STEP_M)[1:]
    Q = ctx.plan(side, path, point, what=label, tolerance=PATH_TOLERANCE_M, move_base=False)  # the admittance streams arm joints
    D = joint_direction(ctx, side, point, path[len(path) // 2], press)
    p = ctx.primitives
    traj = time_parameterize(Q, CONTROLLED_JOINTS, p.velocity_scale * SLIDE_SPEED, p.acceleration_scale * SLIDE_SPEED)
    ctx.planned.append((label, traj.duration, traj.duration + PRESS_FIRST_S))
    depth, f_filt = 0.0, surface_force(ctx.world(), obj)
    # the press's offset stays inside the joint limits: the next plan starts from these targets
    # (a wrist near its stop was pressed past it, and the move after the stroke could not be timed)
    lim = limits_arrays(CONTROLLED_JOINTS)
    lo, hi = lim["lower"], lim["upper"]
    forces: list[float] = []
    raws: list[float] = []
    depths: list[float] = []
    obj_path: list[np.ndarray] = []
    t = -PRESS_FIRST_S
    while t <= traj.duration:
        w = ctx.world()
        f_raw = surface_force(w, obj)
        f_filt += FORCE_FILTER * (f_raw - f_filt)
        depth = float(np.clip(depth + ADMITTANCE_M_PER_NS * (force_N - f_filt) * ctx.dt, -MAX_LIFT_M, MAX_PRESS_M))
        q, _ = traj.sample(max(t, 0.0))
        if squeeze:
            ctx.command_hand(side, 1.0)
        q_cmd = np.clip(q + D * (depth + ADMITTANCE_P_M_PER_N * (force_N - f_filt)), lo, hi)
        ctx.command_joints(dict(zip(CONTROLLED_JOINTS, q_cmd.tolist())))
        if t >= 0.0:
            forces.append(f_filt)
            raws.append(f_raw)
            depths.append(depth)
            obj_path.append(np.asarray(w.objects[obj].position, float))
            progress(f"{label}: {f_filt:.1f}/{force_N:.1f} N, {t / max(traj.duration, 1e-9):.0%}")
        ctx.robot.step()
        t += ctx.dt
    return ForceTrace(force_N, np.asarray(forces), np.asarray(obj_path).reshape(-1, 3), traj.duration,
                      np.asarray(raws), np.asarray(depths))


def joint_direction(ctx: DecoderContext, side: str, point, T: np.ndarray, press: np.ndarray) -> np.ndarray:
    """Joint-space direction of moving the tool point along ``press`` at pose ``T`` [rad/m],
    from a probe plan :data:`PRESS_PROBE_M` long: what an admittance adds to a held pose (the
    press, the slide, a drawer release giving way along its rail)."""
    deeper = T.copy()
    deeper[:3, 3] += PRESS_PROBE_M * press
    q_at = ctx.plan(side, [T], point, what="press direction", move_base=False)[-1]
    q_deep = ctx.plan(side, [T, deeper], point, what="press direction", move_base=False)[-1]
    return (q_deep - q_at) / PRESS_PROBE_M


@dataclass(frozen=True)
class PressTrace:
    """What a press in place measured."""

    target_N: float  #: the press asked for (weight excluded) [N]
    weight_N: float  #: the object's weight as measured before pressing [N]
    presses_N: np.ndarray  #: press per control period of the measuring window [N]

    @property
    def median_N(self) -> float:
        return float(np.median(self.presses_N)) if len(self.presses_N) else 0.0

    def band_N(self) -> float:
        """The ± tolerance on the press [N]: :data:`PRESS_BAND` of the target, at least
        :data:`PRESS_BAND_FLOOR_N`."""
        return max(PRESS_BAND * self.target_N, PRESS_BAND_FLOOR_N)

    @property
    def within(self) -> bool:
        return abs(self.median_N - self.target_N) <= self.band_N()


def press_in_place(ctx: DecoderContext, side: str, obj: str, body: str, press_axis: Sequence[float], force_N: float,
                   weight_N: float, progress: Callable[[str], None] = lambda m: None, label: str = "pressing") -> PressTrace:
    """Press the held ``obj`` (MuJoCo body ``body``), already on a surface, along ``press_axis``
    (unit, into the surface) with ``force_N`` [N] beyond its weight ``weight_N`` (see
    :func:`press_force`), by the admittance loop of :func:`regulated_slide` held in place:
    :data:`PRESS_RAMP_S` to settle, then :data:`PRESS_MEASURE_S` measured."""
    point = grasp_point(ctx, side, obj)
    press = np.asarray(press_axis, float) / np.linalg.norm(press_axis)
    T = ctx.tool_pose(side, point)
    D = joint_direction(ctx, side, point, T, press)
    q0 = np.array([ctx.world().joint_targets[n] for n in CONTROLLED_JOINTS])
    depth, f_filt = 0.0, press_force(ctx.world(), obj, press, weight_N)
    presses: list[float] = []
    n_ramp, n_meas = int(round(PRESS_RAMP_S / ctx.dt)), max(1, int(round(PRESS_MEASURE_S / ctx.dt)))
    ctx.planned.append((label, PRESS_RAMP_S + PRESS_MEASURE_S, PRESS_RAMP_S + PRESS_MEASURE_S))
    for k in range(n_ramp + n_meas):
        w = ctx.world()
        f_now = press_force(w, obj, press, weight_N)
        f_filt += FORCE_FILTER * (f_now - f_filt)
        depth = float(np.clip(depth + PRESS_ADMITTANCE_M_PER_NS * (force_N - f_filt) * ctx.dt, -MAX_LIFT_M, MAX_PRESS_M))
        ctx.command_joints(dict(zip(CONTROLLED_JOINTS, (q0 + D * depth).tolist())))
        if k >= n_ramp:
            presses.append(f_now)
        progress(f"{label}: {f_filt:.1f}/{force_N:.1f} N")
        ctx.robot.step()
    return PressTrace(force_N, weight_N, np.asarray(presses))
