"""What the whole-body IK is asked and what it answers: targets, options, results.

Why a module of its own: the decoder's leaves build targets (where a hand goes, which
directions a grasp leaves free, which posture the person showed); the solver
(:mod:`lfo_bt.motion.ik`) consumes them.  Keeping the vocabulary apart from the placo
plumbing lets a plugin build targets without reading the solver.

Grasps with free directions (issue 13): a full 6-D pose over-constrains most grasps.

* a **bar handle** leaves rotation about the bar free within ``roll_limit_rad`` (±30°: a
  free roll "reaches" far doors by rolling the hand against them, ``robots/g1/NOTES.md``)
  and sliding along the bar within ``slide_range_m`` — :meth:`HandTarget.bar`;
* a **cylinder** (a cup) leaves the yaw about its axis free — :meth:`HandTarget.cylinder`.

The solver re-aims such a target every step at the nearest pose the freedom allows, and
measures the residual to that nearest pose.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.model.posture import Direction, direction_vector

__all__ = [
    "ORIENTATION_MODES",
    "BAR_ROLL_LIMIT_RAD",
    "HandTarget",
    "PostureTarget",
    "IKOptions",
    "HandResidual",
    "IKResult",
    "rotation_angle",
    "unit",
]

ORIENTATION_MODES = ("full", "axis", "none")
#: Rotation about a bar handle left to the IK (robots/g1/NOTES.md: free roll is a trap).
BAR_ROLL_LIMIT_RAD = math.radians(30.0)
#: The palm's spread axis (index on top) in the palm frame: along a bar, or a cup's axis.
_PALM_SPREAD_AXIS = (0.0, 0.0, 1.0)


def unit(v: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    """``v`` normalized; a zero or non-finite vector is refused naming ``what``."""
    a = np.asarray(v, float).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n < 1e-9:
        raise ValueError(f"{what} must be a finite non-zero 3-vector, got {a!r}")
    return a / n


def rotation_angle(R: np.ndarray) -> float:
    """Angle of a rotation matrix [rad]."""
    c = (float(np.trace(R)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


@dataclass(frozen=True)
class HandTarget:
    """Where one hand's tool point must go, and how much of its orientation matters.

    ``position_world`` is the target of the *tool point* ``p_palm_tool`` (a point fixed in
    the palm frame, e.g. the robot's cup grasp point), in world coordinates [m].

    Orientation, by ``orientation``:

    * ``"full"`` – the palm frame must have rotation ``R_world_palm`` (up to a roll of at
      most ``roll_limit_rad`` about the palm axis ``roll_axis_palm``, when given);
    * ``"axis"`` – only the palm axis ``axis_palm`` must point along ``axis_world`` (e.g.
      a cup's axis; rotation about it is left to the posture);
    * ``"none"`` – position only.

    ``slide_axis_world`` with ``slide_range_m`` (lo, hi) lets the tool point slide along a
    line through ``position_world`` (a bar handle between its ends).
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
    roll_axis_palm: np.ndarray | None = None
    roll_limit_rad: float = 0.0
    slide_axis_world: np.ndarray | None = None
    slide_range_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise ValueError(f"side must be one of ('right', 'left'), got {self.side!r}")
        if self.orientation not in ORIENTATION_MODES:
            raise ValueError(f"orientation must be one of {ORIENTATION_MODES}, got {self.orientation!r}")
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
            object.__setattr__(self, "axis_palm", unit(self.axis_palm, "axis_palm"))
            object.__setattr__(self, "axis_world", unit(self.axis_world, "axis_world"))
        if self.roll_axis_palm is not None:
            if self.orientation != "full":
                raise ValueError("roll_axis_palm needs orientation='full'")
            if not (0.0 <= self.roll_limit_rad <= math.pi):
                raise ValueError(f"roll_limit_rad must be in [0, pi], got {self.roll_limit_rad}")
            object.__setattr__(self, "roll_axis_palm", unit(self.roll_axis_palm, "roll_axis_palm"))
        if self.slide_axis_world is not None:
            lo, hi = (float(x) for x in self.slide_range_m)
            if not lo <= hi:
                raise ValueError(f"slide_range_m must be (lo, hi) with lo ≤ hi, got {self.slide_range_m}")
            object.__setattr__(self, "slide_axis_world", unit(self.slide_axis_world, "slide_axis_world"))
            object.__setattr__(self, "slide_range_m", (lo, hi))

    @property
    def free_directions(self) -> tuple[str, ...]:
        """The freedoms this target leaves the IK, by name (for reports)."""
        out = []
        if self.orientation == "axis":
            out.append("rotation about the held axis")
        if self.roll_axis_palm is not None and self.roll_limit_rad > 0:
            out.append(f"roll about the bar ±{math.degrees(self.roll_limit_rad):.0f}°")
        if self.slide_axis_world is not None and self.slide_range_m[1] > self.slide_range_m[0]:
            out.append(f"slide along the bar {self.slide_range_m[0]:+.3f}…{self.slide_range_m[1]:+.3f} m")
        return tuple(out)

    @classmethod
    def from_pose(cls, side: str, T_world_tool: np.ndarray, p_palm_tool: Sequence[float] = (0.0, 0.0, 0.0), **kw: float) -> HandTarget:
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
        """Position + one palm axis (default: the palm normal, y on the right hand, −y on the
        left) along ``axis_world``."""
        default = (0.0, 1.0, 0.0) if side == "right" else (0.0, -1.0, 0.0)
        return cls(
            side,
            np.asarray(position_world, float),
            "axis",
            axis_palm=np.asarray(axis_palm if axis_palm is not None else default, float),
            axis_world=np.asarray(axis_world, float),
            p_palm_tool=tuple(p_palm_tool),
            **kw,
        )

    @classmethod
    def cylinder(cls, side: str, position_world: Sequence[float], axis_world: Sequence[float], p_palm_tool: Sequence[float], **kw: float) -> HandTarget:
        """A cylinder's grasp: the tool point on its axis, the palm's spread axis along it,
        the yaw about it free."""
        return cls.palm_axis(side, position_world, axis_world, axis_palm=_PALM_SPREAD_AXIS, p_palm_tool=p_palm_tool, **kw)

    @classmethod
    def bar(
        cls,
        side: str,
        T_world_tool: np.ndarray,
        p_palm_tool: Sequence[float],
        slide_range_m: tuple[float, float] = (0.0, 0.0),
        roll_limit_rad: float = BAR_ROLL_LIMIT_RAD,
        **kw: float,
    ) -> HandTarget:
        """A bar handle's grasp: the nominal tool pose ``T_world_tool`` with the palm's spread
        axis along the bar; roll about the bar free within ±``roll_limit_rad`` and sliding
        along it within ``slide_range_m`` [m] of the nominal point."""
        T = np.asarray(T_world_tool, float)
        bar_world = T[:3, :3] @ np.asarray(_PALM_SPREAD_AXIS)
        return cls(
            side,
            T[:3, 3],
            "full",
            R_world_palm=T[:3, :3],
            p_palm_tool=tuple(p_palm_tool),
            roll_axis_palm=np.asarray(_PALM_SPREAD_AXIS, float),
            roll_limit_rad=roll_limit_rad,
            slide_axis_world=bar_world,
            slide_range_m=slide_range_m,
            **kw,
        )

    # -- the nearest pose the freedoms allow --
    def nearest_position(self, p_world_tool: np.ndarray) -> np.ndarray:
        """The target point nearest to ``p_world_tool`` [m] (on the bar when it may slide)."""
        if self.slide_axis_world is None:
            return self.position_world
        s = float((p_world_tool - self.position_world) @ self.slide_axis_world)
        lo, hi = self.slide_range_m
        return self.position_world + min(max(s, lo), hi) * self.slide_axis_world

    def nearest_rotation(self, R_world_palm: np.ndarray) -> np.ndarray:
        """The allowed palm rotation nearest to ``R_world_palm`` (``"full"`` targets): the
        nominal one turned about the roll axis by the current twist, clipped to the limit."""
        assert self.R_world_palm is not None
        if self.roll_axis_palm is None or self.roll_limit_rad <= 0.0:
            return self.R_world_palm
        R_rel = self.R_world_palm.T @ R_world_palm
        a = self.roll_axis_palm
        # twist angle about a (swing-twist decomposition of R_rel)
        w = math.sqrt(max(0.0, 1.0 + float(np.trace(R_rel)))) / 2.0
        v = np.array([R_rel[2, 1] - R_rel[1, 2], R_rel[0, 2] - R_rel[2, 0], R_rel[1, 0] - R_rel[0, 1]]) / (4.0 * w if w > 1e-9 else 1.0)
        twist = 2.0 * math.atan2(float(v @ a), w) if w > 1e-9 else 0.0
        twist = (twist + math.pi) % (2 * math.pi) - math.pi
        twist = min(max(twist, -self.roll_limit_rad), self.roll_limit_rad)
        K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        R_twist = np.eye(3) + math.sin(twist) * K + (1 - math.cos(twist)) * K @ K
        return self.R_world_palm @ R_twist


@dataclass(frozen=True)
class PostureTarget:
    """The demonstrated arm posture of one side: directions in the body frame (x fwd, y left, z up).

    ``upper_arm`` and ``forearm`` are 26-direction codes, or unit 3-vectors in the body frame
    (a direction interpolated between codes along a task, issue 14).  ``side`` is the robot's
    arm that mimics it.  ``weight`` scales both segment-direction tasks.
    """

    side: str
    upper_arm: Direction | str | tuple[float, float, float]
    forearm: Direction | str | tuple[float, float, float]
    weight: float = 1.0

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise ValueError(f"side must be one of ('right', 'left'), got {self.side!r}")
        for name in ("upper_arm", "forearm"):
            v = getattr(self, name)
            if isinstance(v, (str, Direction)):
                object.__setattr__(self, name, Direction(v))
            else:
                object.__setattr__(self, name, tuple(float(x) for x in unit(v, name)))

    def direction_body(self, which: int, pole_offset_deg: float) -> np.ndarray:
        """Unit direction of segment ``which`` (0 upper arm, 1 forearm) in the body frame."""
        v = self.upper_arm if which == 0 else self.forearm
        return direction_vector(v, pole_offset_deg) if isinstance(v, Direction) else np.asarray(v, float)

    def codes(self) -> tuple[Direction | None, Direction | None]:
        """The codes (None for a segment given as a vector)."""
        return tuple(v if isinstance(v, Direction) else None for v in (self.upper_arm, self.forearm))  # type: ignore[return-value]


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
    #: the waist's pull toward upright while a posture target is on (at least this; 0: the
    #: plain ``waist_regularization``): the posture should shape the arm's redundancy, and a
    #: light waist lets the torso-relative posture turn the torso instead (measured on a door
    #: with path options' 1e-2: waist yaw -0.45 rad, the torso into the swinging panel;
    #: issue 14 — the articulation drives set it, :data:`lfo_bt.skills.articulation.POSTURE_WAIST_WEIGHT`)
    posture_waist_regularization: float = 0.0
    arm_regularization: float = 1e-5  # pulls arms toward the start configuration
    damping: float = 1e-6  # placo regularization of the step
    self_collision: bool = True
    self_collision_margin: float = 0.01  # distance the QP keeps between checked pairs [m];
    #                                     box–box contacts settle ~5 mm inside it (linearized)
    self_collision_trigger: float = 0.04  # distance at which the constraint activates [m]
    joint_limit_margin: float = 0.01  # kept inside the URDF limits [rad]
    move_other_arm: bool = False  # an arm without hand target or posture keeps its pose
    lock_waist: bool = False  # keep the 3 waist joints where they are
    #: the waist may use this share of its range about upright (a stance check leaves the
    #: motion room: a reach that needs the waist at its stops is a stance too far away)
    waist_range_share: float = 1.0
    move_base: bool = False  # on a mobile mount: let the IK move the planar base
    #: pulls the base toward where it started (x, y [m], yaw [rad]) relative to the hand task:
    #: tried first, heavy, so a reach the arm can make does not walk (robots/g1/NOTES.md:
    #: weights ≥ 1 keep the base within centimetres).
    base_regularization: float = 1.0
    #: the base's weight when the heavy one leaves the hand short (the arm alone cannot
    #: reach): the 1e-2 that let the door open to 110° in NOTES
    base_regularization_reach: float = 1e-2
    base_max_step_m: float = 0.03  # largest base change per QP step [m] (and rad for yaw)
    #: a start with every hand within this of its target [m] (and orientation within
    #: ``warm_start_within_rad``) skips "reach" and is landed by "polish" alone: a warm start
    #: next to the answer (a path's previous waypoint) has the arm's shape already, and "reach"
    #: would pull the hand off toward the posture only for "polish" to bring it back.  0: never.
    warm_start_within_m: float = 0.0
    warm_start_within_rad: float = math.radians(6.0)
    restarts: int = 3  # extra tries from canonical arm seeds when the hand misses (≤ 3)
    raise_on_failure: bool = True


@dataclass(frozen=True)
class HandResidual:
    """How far one hand ended from its target (from the nearest pose its freedoms allow)."""

    position_error: float  # tool point distance to its target [m]
    orientation_error: float  # angle to the target orientation / axis [rad] (0 for "none")
    p_world_tool: np.ndarray  # where the tool point is [m]


@dataclass(frozen=True)
class IKResult:
    """Joint solution and residuals of one IK solve."""

    q: dict[str, float]  # controlled joints → [rad]
    q_array: np.ndarray  # same, ordered as the model's controlled joints
    hands: dict[str, HandResidual]
    postures: dict[str, tuple[Direction, Direction]]  # side → achieved (upper arm, forearm)
    posture_match: dict[str, bool]  # side → both codes equal the demonstrated ones
    iterations: int
    converged: bool  # steps became small before max_iterations
    reached: bool  # every hand within tolerance
    messages: list[str] = field(default_factory=list)
    base_q: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (x [m], y [m], yaw [rad]) on a mobile mount
    #: measures :attr:`min_collision_distance` at the solution when first asked
    collision_distance: Callable[[], float] = field(default=lambda: math.inf, repr=False, compare=False)

    @functools.cached_property
    def min_collision_distance(self) -> float:
        """Smallest distance between the checked self-collision pairs at the solution [m]
        (inf without collision model).  Measured when first read, not by every solve: it
        costs as much as a QP step, and a path's waypoints never read it."""
        return float(self.collision_distance())
