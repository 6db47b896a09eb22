"""The backend protocol: what a decoder leaf may ask of a simulated or a real robot.

Why a protocol and not a base class: the MuJoCo backend and, later, a hardware driver
share no code, only this contract.  A leaf reads the world (:meth:`Backend.world`),
streams joint targets at the backend's fixed control rate (:meth:`Backend.set_joint_targets`
then :meth:`Backend.step`), and commands the hands (:meth:`Backend.set_hand`).  Guards read
:class:`WorldState` — real joint, object and contact state — never a timer.

Contract every backend keeps:

* Objects and furniture move only through contact: no welds, no pose writes after
  :meth:`Backend.reset`.
* Joint targets are held until changed (a position-controlled robot keeps its pose).
* One :meth:`Backend.step` is one control period, ``1 / control_rate`` seconds of robot
  time (the backend may run several physics substeps inside it).

Mobile robots (:class:`MobileBase`): a robot on a planar base is driven the way the real
G1's locomotion controller is — by a planar velocity command (forward, left, turn) in the
robot's own heading frame, held until changed, clipped to the walking limits and ramped by
the acceleration limits inside the backend.  :attr:`WorldState.base` reports where the base
is (odometry); a fixed mount reports its fixed pose and refuses velocity commands.

Units: metres, radians, seconds, newtons; positions in the world frame; quaternions
``[w, x, y, z]``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from lfo_bt.errors import TaskFailure
from lfo_bt.model.environment import EnvironmentModel

__all__ = [
    "HandSide",
    "HAND_CLOSURES",
    "ObjectPose",
    "ArticulationState",
    "HandContact",
    "BaseState",
    "WorldState",
    "Backend",
    "MobileBase",
    "hand_closure",
    "RobotFault",
]

HandSide = Literal["left", "right"]

#: Named hand closures [0 open .. 1 closed]; a float between is accepted as well.
HAND_CLOSURES: dict[str, float] = {"open": 0.0, "relaxed": 0.2, "pregrasp": 0.1, "closed": 1.0}


def hand_closure(closure: float | str) -> float:
    """A closure given by name or number, checked and clipped to 0..1."""
    if isinstance(closure, str):
        if closure not in HAND_CLOSURES:
            raise ValueError(f"unknown hand closure {closure!r}; named closures: {', '.join(HAND_CLOSURES)}")
        return HAND_CLOSURES[closure]
    c = float(closure)
    if not math.isfinite(c):
        raise ValueError(f"hand closure must be finite, got {closure!r}")
    return min(max(c, 0.0), 1.0)


class RobotFault(TaskFailure):
    """The robot can no longer be commanded: its state went stale, a message failed its CRC,
    or a soft e-stop braked it.  Raised by :meth:`Backend.step` / ``advance`` of a hardware
    backend, which has already stopped the robot its own way; the caller must not try a stop
    of its own (it would command a robot it cannot see).  Why in the protocol: a simulator
    never fails between two steps, a robot does, and the control loop has to tell the two
    kinds of failure apart.  :meth:`Backend.world` keeps answering with the last state known.
    """


@dataclass(frozen=True)
class ObjectPose:
    """Pose of a free object: position [m, world] and orientation quaternion [w, x, y, z]."""

    position: np.ndarray
    quaternion: np.ndarray
    linear_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))  # [m/s, world]

    @property
    def rotation(self) -> np.ndarray:
        """3×3 rotation matrix (object axes in world coordinates)."""
        w, x, y, z = self.quaternion
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )

    @property
    def tilt(self) -> float:
        """Angle between the object's z axis and the world's vertical [rad] (0 = upright)."""
        return math.acos(max(-1.0, min(1.0, float(self.rotation[2, 2]))))


@dataclass(frozen=True)
class ArticulationState:
    """A door angle [rad] or drawer travel [m] with its stops."""

    name: str
    kind: Literal["revolute", "prismatic"]
    value: float  # [rad] or [m], 0 = closed stop
    velocity: float  # [rad/s] or [m/s]
    range: tuple[float, float]  # (closed stop, open stop)

    @property
    def fraction_open(self) -> float:
        """Opening as a fraction of the travel between the stops (0 closed .. 1 fully open)."""
        lo, hi = self.range
        return (self.value - lo) / (hi - lo) if hi > lo else 0.0


@dataclass(frozen=True)
class HandContact:
    """What one hand touches now.

    ``force`` is the sum of the normal-force magnitudes of every contact between the
    hand (palm, fingers, wrist-yaw link) and anything else [N]; ``bodies`` are the names
    of the bodies touched; ``finger_bodies`` those touched by a finger or thumb link (a
    grasp needs both thumb and opposing fingers: see ``thumb_and_finger``).
    """

    side: HandSide
    force: float  # [N]
    bodies: frozenset[str]
    force_by_body: Mapping[str, float]  # [N] per touched body
    thumb_bodies: frozenset[str]  # bodies touched by a thumb link
    finger_bodies: frozenset[str]  # bodies touched by an index/middle link
    closure: float  # commanded closure 0..1
    #: [N] per touched body, split by the hand part that touches it (a backend that cannot tell
    #: leaves them empty): the thumb's links, the opposing fingers' links, the palm and wrist
    thumb_force_by_body: Mapping[str, float] = field(default_factory=dict)
    finger_force_by_body: Mapping[str, float] = field(default_factory=dict)
    palm_force_by_body: Mapping[str, float] = field(default_factory=dict)
    #: [N, world frame] per touched body, the net force the hand exerts *on* it: the vector sum
    #: of every hand–body contact force, normal and friction (a backend that cannot tell leaves
    #: it empty).  What the force skills read for "the hand's force along an axis"
    #: (:func:`lfo_bt.skills.force.hand_force_along`).
    net_force_by_body: Mapping[str, np.ndarray] = field(default_factory=dict)

    def touches(self, body: str) -> bool:
        return body in self.bodies

    def thumb_and_finger(self, body: str) -> bool:
        """Whether ``body`` is pinched: touched by the thumb and by an opposing finger."""
        return body in self.thumb_bodies and body in self.finger_bodies

    def squeeze_N(self, body: str) -> float:
        """The opposing force on ``body`` [N]: the thumb's normal force against that of the
        fingers and palm, the smaller of the two (what is pressed from both sides — the rest
        pushes the object one way and is not grip).  0 when either side does not touch it."""
        thumb = self.thumb_force_by_body.get(body, 0.0)
        other = self.finger_force_by_body.get(body, 0.0) + self.palm_force_by_body.get(body, 0.0)
        return min(thumb, other)


@dataclass(frozen=True)
class BaseState:
    """Where the robot's planar base is: the pelvis's planar pose and velocity in the world.

    ``pose`` is (x [m], y [m], yaw [rad]) of the pelvis in the world; ``velocity`` its rate
    (vx [m/s], vy [m/s], yaw rate [rad/s], world frame); ``command`` the velocity command
    being executed (forward [m/s], left [m/s], turn [rad/s], in the robot's heading frame),
    after the walking limits; ``height`` the pelvis height [m].
    """

    mount: Literal["mobile", "fixed"]
    pose: np.ndarray
    velocity: np.ndarray
    command: np.ndarray
    height: float

    def T_world_pelvis(self) -> np.ndarray:
        """4×4 pose of the pelvis (upright) in the world."""
        x, y, yaw = (float(v) for v in self.pose)
        c, s = math.cos(yaw), math.sin(yaw)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        T[:3, 3] = (x, y, self.height)
        return T


@dataclass(frozen=True)
class WorldState:
    """A snapshot of everything a guard or an on-site parameter may read."""

    time: float  # [s] since reset
    joint_positions: Mapping[str, float]  # [rad], by URDF joint name
    joint_velocities: Mapping[str, float]  # [rad/s]
    joint_targets: Mapping[str, float]  # [rad], last commanded
    objects: Mapping[str, ObjectPose]  # by environment-model object name
    articulations: Mapping[str, ArticulationState]  # by environment-model articulation name
    hands: Mapping[str, HandContact]  # "left", "right"
    palms: Mapping[str, np.ndarray] = field(default_factory=dict)  # side -> 4×4 T_world_palm (measured)
    #: per free object, what else than a hand it touches: {object: {body: normal force [N]}}
    #: (a sponge pressed on the table, a cup standing on the shelf)
    object_contacts: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    #: the planar base (None for a backend that does not report one)
    base: BaseState | None = None

    def q(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        """Joint positions [rad] in the order of ``names``."""
        return np.array([self.joint_positions[n] for n in names])


@runtime_checkable
class Backend(Protocol):
    """A robot in a scene.  Implemented by ``plugins.mujoco_backend`` (simulation)."""

    name: str
    scene: str
    control_rate: float  # [Hz]
    environment: EnvironmentModel  # areas, objects, articulations of the current reset

    def reset(self, seed: int | None = None, randomize: bool = False) -> WorldState:
        """Put robot, furniture and objects in their start state (seeded randomization)."""
        ...

    def world(self) -> WorldState:
        """The current state (cheap; no time passes)."""
        ...

    def joint_names(self) -> tuple[str, ...]:
        """Every commandable joint (waist, arms, fingers), URDF names."""
        ...

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        """Position targets [rad] for some joints; others keep theirs.  Applied from the
        next :meth:`step` on."""
        ...

    def set_hand(self, side: HandSide, closure: float | str) -> None:
        """Command a hand's closure (0 open .. 1 closed, or a name in :data:`HAND_CLOSURES`).
        Fingers stop where they meet an object; their torque limit caps the squeeze."""
        ...

    def step(self, n: int = 1) -> WorldState:
        """Advance ``n`` control periods and return the state after them."""
        ...

    def advance(self, n: int = 1) -> None:
        """Like :meth:`step` without building the :class:`WorldState` (streaming a trajectory
        reads the world only where a guard needs it)."""
        ...

    def wait(self, seconds: float) -> WorldState:
        """Hold the current targets for ``seconds`` [s] (rounded to control periods)."""
        ...

    def render(self, path: str | Path | None = None, camera: str | None = None, width: int = 640, height: int = 480) -> bytes:
        """A PNG of the scene (offscreen); written to ``path`` if given."""
        ...

    def start_recording(self, path: str | Path, fps: float = 30.0, camera: str | None = None, width: int = 640, height: int = 480) -> None:
        """Record an MP4 of every following step until :meth:`stop_recording`."""
        ...

    def stop_recording(self) -> Path | None:
        """Finish the video; returns its path (None if not recording)."""
        ...

    def close(self) -> None:
        """Release renderers and files."""
        ...

    # Optional (a hardware backend): ``report() -> dict`` — what the run report should say
    # about the link and the safety layer (clipped commands, lost packets, the stop); the
    # decoder puts it under ``report["backend"]``.  ``step``/``advance`` may raise
    # :class:`RobotFault`.

@runtime_checkable
class MobileBase(Protocol):
    """A backend whose robot stands on a planar base (``plugins.mujoco_backend`` is one).

    The command is the one a walking robot's locomotion controller takes; the backend keeps
    the walking limits (velocity, acceleration) itself, as that controller does.
    """

    mount: str  # "mobile" or "fixed"

    def set_base_velocity(self, forward: float, left: float, turn: float) -> None:
        """Walk at ``forward`` / ``left`` [m/s] in the robot's heading frame, turning at
        ``turn`` [rad/s]; held until changed, applied from the next step.  Values beyond the
        walking limits are clipped (the clipped command shows in :attr:`BaseState.command`).
        A fixed mount raises :class:`lfo_bt.errors.TaskFailure`."""
        ...

    def base_state(self) -> BaseState:
        """The base now (cheaper than :meth:`Backend.world`)."""
        ...
