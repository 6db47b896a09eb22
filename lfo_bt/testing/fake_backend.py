"""A kinematic fake of a robot in a scene: the whole :class:`lfo_bt.backend.Backend` protocol
without physics, so a task plugin's behaviour and postcondition can be tested tick by tick in
milliseconds.

**This is a test double, not the simulator.**  The MuJoCo backend moves objects only through
contact; this fake moves them by *rules* — scripted contacts — which are written down here so
a test's expectation can be checked against them, and so nobody mistakes a pass on the fake
for a pass in physics.  What it models:

* **Joints** track their targets with a first-order lag of time constant ``joint_lag_s``
  (default :data:`JOINT_LAG_S`; 0 = immediately), clipped to the URDF limits.  Velocities are
  the finite difference over the control period.  One :meth:`FakeBackend.step` is one control
  period (``1 / control_rate`` s); nothing happens between steps.
* **Palms** come from forward kinematics of the measured joints
  (:mod:`lfo_bt.motion.kinematics`, the pelvis fixed at the environment's robot mount).
* **Hands** close and open through :meth:`FakeBackend.set_hand` (or their finger targets: the
  hand's closure is the mean share of its fingers' travel).  Finger angles are the closure
  times :data:`FINGER_RANGE_SHARE` of each finger joint's URDF range on its longer side (a
  symmetric joint, thumb_0, stays at 0): no task reads them, only their speed.
* **Grasp (scripted contact).**  When a hand's measured closure crosses
  :data:`CONTACT_CLOSURE` while closing, and an object's centre — or any point of a handle's
  bar — lies within ``grasp_tolerance_m`` of the hand's *pinch zone* (:data:`PINCH_ZONE_M`,
  a palm-frame box between thumb and fingers that holds the cup, bar and flat-object grasp
  points of :mod:`lfo_bt.skills.grasping`), the hand grips the nearest such thing: its
  fingers stall at :data:`CONTACT_CLOSURE`, and it reports thumb *and* finger contact with the
  body and a grip force of :data:`GRIP_FORCE_N` × (commanded closure past contact) / (1 −
  contact).  Nothing within tolerance: the fingers close on air.
* **A gripped object follows the palm rigidly** (its pose in the palm frame fixed at the
  grasp) — except that it cannot go below the surface it is over: there it stops, and the
  surface pushes back with ``surface_stiffness_n_per_m`` × the depth the palm would have put
  it below (``object_contacts``, the force NC-PC feels and PC-PC regulates).
* **Opening** the hand below ``CONTACT_CLOSURE − RELEASE_CLOSURE_MARGIN`` lets go: the object
  falls under gravity (straight down, no spin) onto the highest surface below its bottom;
  landing tilted less than :data:`SETTLE_UPRIGHT_RAD` it settles upright (its yaw kept), more
  and it stays as it lands.  A resting object presses on its surface with its weight
  (``object_mass_kg`` × g).
* **A gripped handle drives its joint**: the hand's motion is projected onto the joint's arc
  (revolute: the angle of the pinch point about the hinge) or rail (prismatic: its travel
  along the axis), relative to where it was gripped, and the value is clipped to the joint's
  range.  When the hand leaves the handle by more than :data:`HANDLE_SLIP_M` (in the part's
  own frame — a locked door, a stop, a wrong arc), the grip slips off.
* **Surfaces** are, by default, the bottom faces of the environment's areas (an area is the
  box *above* a furniture top: the kitchen's ``table-top`` sits on the table) except handle
  areas, plus the floor at z = 0; pass ``surfaces=`` for others.  An object's *rest height*
  (centre above its surface) is measured at reset from where it starts.

What it does **not** model: collisions of the robot with anything (an open hand passes
through objects, the arm through furniture; an open hand never touches anything), objects
sliding or tipping in the hand, object–object contact, friction, the drawer carrying what
lies in it, sideways contact with furniture (an object moved into a shelf's side passes
through it, or — less than :data:`SURFACE_CAPTURE_M` below its top — is lifted onto it),
torque limits, and time between control periods.  The object is a point with a
rest height: its bottom is ``rest`` below its centre whatever its tilt.

**Test hooks** (never called by a task; they are the disturbances a test scripts):
:meth:`FakeBackend.lock` an articulation (it stops following the hand), :meth:`miss_next_grasp`
(the next closing hand finds nothing), :meth:`remove_object`, :meth:`move_object` (someone
moved it), :meth:`remove_surface` (the table is gone), :meth:`knock_out` (at a time, the
object leaves the hand and falls).  :meth:`holding` says what a hand grips, for assertions.
A hook changes the world at once; a :class:`lfo_bt.decoder.context.DecoderContext`, which
reads the world once per control period, sees it from its next period on.

:meth:`FakeBackend.render` draws a small top-down PNG (areas, objects, palms, handles);
recording is a no-op (:meth:`stop_recording` returns None).  Registered as backend ``fake``
(entry point ``fake = "lfo_bt.testing.fake_backend"``): ``lfo-bt run FILE --backend fake``
runs a task model on it in a second or two.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from lfo_bt import hookimpl
from lfo_bt.backend import ArticulationState, HandContact, HandSide, ObjectPose, WorldState, hand_closure
from lfo_bt.model.environment import Area, Articulation, EnvironmentModel
from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, HAND_JOINTS, PALM_FRAME, SIDES, joint_limits, load_kinematics, pose_matrix

__all__ = [
    "FakeBackend",
    "Surface",
    "default_surfaces",
    "JOINT_LAG_S",
    "PINCH_ZONE_M",
    "GRASP_TOLERANCE_M",
    "CONTACT_CLOSURE",
    "RELEASE_CLOSURE_MARGIN",
    "GRIP_FORCE_N",
    "SURFACE_STIFFNESS_N_PER_M",
    "SURFACE_CAPTURE_M",
    "OBJECT_MASS_KG",
    "HANDLE_SLIP_M",
    "SETTLE_UPRIGHT_RAD",
    "FINGER_RANGE_SHARE",
    "GRAVITY_M_S2",
    "lfo_bt_register_backends",
]

GRAVITY_M_S2 = 9.81
JOINT_LAG_S = 0.02  #: [s] time constant of the joints' first-order lag behind their targets
#: The pinch zone of the *right* hand: a palm-frame box (x along the fingers, y the palm
#: normal the fingers curl toward, z the spread axis) [m]; the left hand's mirrors y.  It holds
#: the cup point (0.085, 0.052, 0), the bar point (0.08, 0.035, 0) and the flat-object point
#: (0.095, 0.043, ±0.02) of the grasp skills.
PINCH_ZONE_M: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] = ((0.06, 0.11), (0.025, 0.06), (-0.03, 0.03))
GRASP_TOLERANCE_M = 0.01  #: [m] an object's centre (a bar's nearest point) this near the pinch zone is gripped
CONTACT_CLOSURE = 0.5  #: closure at which closing fingers meet a gripped object, and stall
RELEASE_CLOSURE_MARGIN = 0.05  #: the hand lets go when its fingers open this far below contact
GRIP_FORCE_N = 10.0  #: [N] grip force at full commanded closure
SURFACE_STIFFNESS_N_PER_M = 2000.0  #: [N/m] a surface's push on an object pressed into it (5 N at 2.5 mm)
#: [m] an object whose bottom is at most this far below a surface is on it (pressed); deeper,
#: the surface is taken to be above it (it was moved under a shelf, not onto it)
SURFACE_CAPTURE_M = 0.05
OBJECT_MASS_KG = 0.2  #: [kg] every free object's mass (its weight is what it presses a surface with at rest)
HANDLE_SLIP_M = 0.06  #: [m] the hand slips off a handle it has left by this much
#: [N/m] a stuck handle's pull on the hand per metre the hand has left it (:meth:`FakeBackend.stick`)
HANDLE_STIFFNESS_N_PER_M = 3000.0
SETTLE_UPRIGHT_RAD = 0.5  #: an object landing tilted less than this settles upright
FINGER_RANGE_SHARE = 0.9  #: a closed finger sits at this share of its joint's range (off the stop)
DEFAULT_REST_M = 0.04  #: [m] rest height of an object whose start position the environment does not give
_HANDLE_SAMPLES = 13  #: points along a handle's bar checked against the pinch zone
_LANDED_M = 1e-4


@dataclass(frozen=True)
class Surface:
    """A horizontal support: its top at ``height_m`` [m, world] over the ``footprint``
    (x_min, x_max, y_min, y_max) [m, world]; ``None`` is everywhere (the floor)."""

    name: str
    height_m: float
    footprint: tuple[float, float, float, float] | None = None
    #: when given, the footprint is this area's own (turned) box instead of ``footprint``
    area: Area | None = None

    def under(self, p: Sequence[float]) -> bool:
        if self.area is not None:
            q = self.area.local((p[0], p[1], self.area.center[2]))
            return bool(abs(q[0]) <= self.area.size[0] / 2 and abs(q[1]) <= self.area.size[1] / 2)
        if self.footprint is None:
            return True
        x0, x1, y0, y1 = self.footprint
        return x0 <= p[0] <= x1 and y0 <= p[1] <= y1


@dataclass
class _Object:
    name: str
    body: str
    position: np.ndarray
    rotation: np.ndarray  # 3×3
    rest_m: float  # centre above the surface it stands on [m]
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    present: bool = True


@dataclass
class _Joint:
    art: Articulation
    body: str
    value: float
    velocity: float = 0.0
    locked: bool = False
    breakaway_N: float = 0.0  #: > 0: stuck until the hand pulls harder than this (:meth:`FakeBackend.stick`)
    pull: np.ndarray = field(default_factory=lambda: np.zeros(3))  #: the hand's force on the stuck handle [N, world]


@dataclass
class _Grip:
    """What a hand holds: an object (its pose in the palm frame) or a handle (the palm-frame
    point pinching it, where that was in the world and the joint's value then)."""

    name: str
    kind: Literal["object", "handle"]
    body: str
    T_palm_object: np.ndarray | None = None
    p_palm: np.ndarray | None = None
    p0_world: np.ndarray | None = None
    value0: float = 0.0


def _quaternion(R: np.ndarray) -> np.ndarray:
    """[w, x, y, z] of a rotation matrix (Shepperd's method)."""
    t = float(np.trace(R))
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.asarray(q, float)
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _articulation_body(art: Articulation) -> str:
    """The body a hand touches holding ``art`` (the rule of ``DecoderContext.body_of``)."""
    return getattr(art, "body", None) or art.name.replace("-", "_")


def default_surfaces(env: EnvironmentModel) -> list[Surface]:
    """The bottom face of every area that is not a handle's, and the floor."""
    handles = {a.handle_area for a in env.articulations}
    out = []
    for a in env.areas:
        if a.name in handles:
            continue
        (cx, cy, cz), (sx, sy, sz) = a.center, a.size
        out.append(Surface(a.name, cz - sz / 2, (cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2), area=a if a.yaw else None))
    out.append(Surface("floor", 0.0, None))
    return out


class FakeBackend:
    """The G1 in an environment model, kinematically.  See the module docstring for what it
    models and what it does not; it satisfies :class:`lfo_bt.backend.Backend`.

    ``environment``: an :class:`EnvironmentModel`, or a scene name / file for
    :func:`lfo_bt.scene.load_environment` (then :meth:`reset` with ``randomize`` asks the scene
    for that reset's environment).  ``articulation_values`` [rad or m] start doors and drawers
    off their closed stop; ``object_positions`` [m] start objects elsewhere than the
    environment says.
    """

    name = "fake"

    def __init__(
        self,
        environment: EnvironmentModel | str = "kitchen",
        *,
        seed: int | None = None,
        randomize: bool = False,
        control_rate: float = 125.0,
        joint_lag_s: float = JOINT_LAG_S,
        surfaces: Sequence[Surface] | None = None,
        grasp_tolerance_m: float = GRASP_TOLERANCE_M,
        surface_stiffness_n_per_m: float = SURFACE_STIFFNESS_N_PER_M,
        object_mass_kg: float = OBJECT_MASS_KG,
        articulation_values: Mapping[str, float] | None = None,
        object_positions: Mapping[str, Sequence[float]] | None = None,
    ):
        if control_rate <= 0 or joint_lag_s < 0:
            raise ValueError(f"control_rate must be > 0 and joint_lag_s ≥ 0, got {control_rate}, {joint_lag_s}")
        self._scene_name: str | None = None
        if isinstance(environment, EnvironmentModel):
            self.environment = environment
        else:
            from lfo_bt.scene import load_environment

            self._scene_name = str(environment)
            self.environment = load_environment(self._scene_name)
        self._nominal = self.environment
        self.scene = self.environment.scene
        self.control_rate = float(control_rate)
        self.dt = 1.0 / self.control_rate
        self.joint_lag_s = float(joint_lag_s)
        self._custom_surfaces = list(surfaces) if surfaces is not None else None
        self.grasp_tolerance_m = float(grasp_tolerance_m)
        self.surface_stiffness_n_per_m = float(surface_stiffness_n_per_m)
        self.object_mass_kg = float(object_mass_kg)
        self._start_values = dict(articulation_values or {})
        self._start_positions = {k: np.asarray(v, float) for k, v in (object_positions or {}).items()}
        self._kin = load_kinematics(with_collisions=False)
        mount = self.environment.robot
        self._kin.set_T_world_base(pose_matrix(mount.base_position, mount.base_quaternion))
        self._joint_names: tuple[str, ...] = CONTROLLED_JOINTS + HAND_JOINTS["right"] + HAND_JOINTS["left"]
        lim = joint_limits(self._joint_names)
        self._lower = {n: lim[n].lower for n in self._joint_names}
        self._upper = {n: lim[n].upper for n in self._joint_names}
        self._closed: dict[str, dict[str, float]] = {}
        for s in SIDES:
            self._closed[s] = {}
            for j in HAND_JOINTS[s]:
                lo, hi = self._lower[j], self._upper[j]
                if abs(abs(lo) - abs(hi)) < 1e-6:
                    continue  # a symmetric joint tilts the thumb's plane; it does not close
                self._closed[s][j] = FINGER_RANGE_SHARE * (lo if abs(lo) > abs(hi) else hi)
        self.reset(seed, randomize)

    # --- protocol -------------------------------------------------------------------------
    def joint_names(self) -> tuple[str, ...]:
        return self._joint_names

    def reset(self, seed: int | None = None, randomize: bool = False) -> WorldState:
        """Everything at its start: joints at 0 (within limits), hands open, objects where the
        environment (or ``object_positions``) puts them, articulations at their closed stop
        (or ``articulation_values``), no hooks armed."""
        if randomize or seed is not None:
            if self._scene_name is None:
                if randomize:
                    raise ValueError("FakeBackend: randomize needs a scene (pass its name); an environment model given directly is its one reset")
            else:
                from lfo_bt.scene import get_scene

                self._nominal = get_scene(self._scene_name).environment(seed=seed, randomize=randomize)
        env = self._nominal
        self.surfaces: list[Surface] = list(self._custom_surfaces) if self._custom_surfaces is not None else default_surfaces(env)
        self._t = 0.0
        self._q = {n: min(max(0.0, self._lower[n]), self._upper[n]) for n in self._joint_names}
        self._dq = {n: 0.0 for n in self._joint_names}
        self._target = dict(self._q)
        self._closure = {s: 0.0 for s in SIDES}  # measured
        self._grip: dict[str, _Grip | None] = {s: None for s in SIDES}
        self._miss: dict[str, int] = {s: 0 for s in SIDES}
        self._knocks: list[tuple[float, str]] = []
        self._objects: dict[str, _Object] = {}
        infos = []
        for o in env.objects:
            p = self._start_positions.get(o.name)
            if p is None and o.position is not None:
                p = np.asarray(o.position, float)
            if p is None:
                a = env.area(o.area)
                p = np.array([a.center[0], a.center[1], a.center[2] - a.size[2] / 2 + DEFAULT_REST_M])
            s = self._support(p, p[2] - SURFACE_CAPTURE_M)  # the highest surface below its centre
            rest = float(p[2] - s.height_m) if p[2] - s.height_m > 1e-3 else DEFAULT_REST_M
            pos = p.copy()
            pos[2] = s.height_m + rest
            self._objects[o.name] = _Object(o.name, o.body, pos, np.eye(3), rest)
            infos.append(o.model_copy(update={"position": tuple(float(x) for x in pos)}))
        self._joints: dict[str, _Joint] = {}
        for a in env.articulations:
            v = float(np.clip(self._start_values.get(a.name, a.range[0]), *a.range))
            self._joints[a.name] = _Joint(a, _articulation_body(a), v)
        self.environment = env.model_copy(update={"objects": infos})
        self._update_palms()
        return self.world()

    def world(self) -> WorldState:
        objects = {o.name: ObjectPose(o.position.copy(), _quaternion(o.rotation), o.velocity.copy()) for o in self._objects.values() if o.present}
        arts = {n: ArticulationState(n, j.art.kind, j.value, j.velocity, tuple(j.art.range)) for n, j in self._joints.items()}
        return WorldState(
            time=self._t,
            joint_positions=dict(self._q),
            joint_velocities=dict(self._dq),
            joint_targets=dict(self._target),
            objects=objects,
            articulations=arts,
            hands={s: self._hand_contact(s) for s in SIDES},
            palms={s: T.copy() for s, T in self._palms.items()},
            object_contacts=self._object_contacts(),
        )

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        for n, v in targets.items():
            if n not in self._target:
                raise KeyError(f"no actuated joint {n!r}; joints: {', '.join(self._joint_names[:5])}, ... ({len(self._joint_names)} in all)")
            self._target[n] = min(max(float(v), self._lower[n]), self._upper[n])

    def set_hand(self, side: HandSide, closure: float | str) -> None:
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', not {side!r}")
        c = hand_closure(closure)
        self.set_joint_targets({j: c * v for j, v in self._closed[side].items()})

    def step(self, n: int = 1) -> WorldState:
        self.advance(n)
        return self.world()

    def advance(self, n: int = 1) -> None:
        """Like :meth:`step` without building a :class:`WorldState`."""
        for _ in range(int(n)):
            self._advance_one()

    def wait(self, seconds: float) -> WorldState:
        return self.step(max(1, int(round(seconds * self.control_rate))))

    def render(self, path: str | Path | None = None, camera: str | None = None, width: int = 320, height: int = 240) -> bytes:
        """A top-down sketch (x up the image, y to the left): areas, objects (filled dots),
        handles (squares), palms (crosses; a gripping palm in red).  ``camera`` is ignored."""
        from PIL import Image, ImageDraw

        width, height = max(16, int(width)), max(16, int(height))
        env = self.environment
        pts = [c for a in env.areas for c in a.footprint()]
        pts.append(np.asarray(env.robot.base_position)[:2])
        P = np.asarray(pts)
        lo, hi = P.min(axis=0) - 0.1, P.max(axis=0) + 0.1
        scale = min(height / (hi[0] - lo[0]), width / (hi[1] - lo[1]))

        def px(p) -> tuple[float, float]:  # world (x, y) → image (column, row)
            return (width / 2 - (p[1] - (lo[1] + hi[1]) / 2) * scale, height / 2 - (p[0] - (lo[0] + hi[0]) / 2) * scale)

        img = Image.new("RGB", (width, height), (250, 250, 245))
        draw = ImageDraw.Draw(img)
        for a in env.areas:
            draw.polygon([px(c) for c in a.footprint()], outline=(150, 150, 150))
        for j in self._joints.values():
            c, r = px(self._bar(j, j.value)[_HANDLE_SAMPLES // 2])
            draw.rectangle([c - 3, r - 3, c + 3, r + 3], fill=(90, 90, 200))
        for o in self._objects.values():
            if o.present:
                c, r = px(o.position)
                draw.ellipse([c - 4, r - 4, c + 4, r + 4], fill=(200, 60, 40))
        for s, T in self._palms.items():
            c, r = px(T[:3, 3])
            colour = (220, 0, 0) if self._grip[s] else (0, 0, 0)
            draw.line([c - 5, r, c + 5, r], fill=colour, width=2)
            draw.line([c, r - 5, c, r + 5], fill=colour, width=2)
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        png = buf.getvalue()
        if path is not None:
            Path(path).write_bytes(png)
        return png

    def start_recording(self, path: str | Path, fps: float = 30.0, camera: str | None = None, width: int = 640, height: int = 480) -> None:
        """No video on the fake: nothing is recorded (``stop_recording`` returns None)."""

    def stop_recording(self) -> Path | None:
        return None

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> "FakeBackend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- test hooks -----------------------------------------------------------------------
    def lock(self, articulation: str, locked: bool = True) -> None:
        """Lock (or unlock) a door or drawer: it no longer follows a hand pulling its handle."""
        self._articulation(articulation).locked = locked

    def stick(self, articulation: str, breakaway_N: float) -> None:
        """Make a door or drawer stuck (a latch, a seized hinge): it does not move until the
        hand pulls on its handle harder than ``breakaway_N`` [N], and until then the hand feels
        :data:`HANDLE_STIFFNESS_N_PER_M` × how far it has left the handle
        (``HandContact.net_force_by_body``).  0 unsticks it."""
        self._articulation(articulation).breakaway_N = float(breakaway_N)

    def miss_next_grasp(self, side: HandSide | None = None) -> None:
        """The next closing of ``side`` (default: either hand) finds nothing to grip."""
        for s in (side,) if side else SIDES:
            self._miss[s] += 1

    def remove_object(self, name: str) -> None:
        """Take an object out of the world (out of a hand too): it is no longer in ``objects``."""
        obj = self._object(name)
        obj.present = False
        for s in SIDES:
            g = self._grip[s]
            if g is not None and g.name == name:
                self._grip[s] = None

    def move_object(self, name: str, position: Sequence[float]) -> None:
        """Someone put the object elsewhere [m, world] (it drops onto the surface below)."""
        obj = self._object(name)
        for s in SIDES:
            g = self._grip[s]
            if g is not None and g.name == name:
                self._grip[s] = None
        obj.position = np.asarray(position, float).copy()
        obj.velocity = np.zeros(3)

    def remove_surface(self, name: str) -> None:
        """Take a surface away (the table is gone): what rested on it falls to the next one below."""
        if not any(s.name == name for s in self.surfaces):
            raise KeyError(f"no surface {name!r}; surfaces: {', '.join(s.name for s in self.surfaces)}")
        self.surfaces = [s for s in self.surfaces if s.name != name]

    def knock_out(self, side: HandSide, at_s: float) -> None:
        """At robot time ``at_s`` [s], whatever the ``side`` hand holds leaves it (and falls)."""
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', not {side!r}")
        self._knocks.append((float(at_s), side))

    def holding(self, side: HandSide) -> str | None:
        """What the hand grips now (object or articulation name) — the fake's own truth, for
        a test's assertions."""
        g = self._grip[side]
        return g.name if g else None

    # --- the rules ------------------------------------------------------------------------
    def _object(self, name: str) -> _Object:
        if name not in self._objects:
            raise KeyError(f"no object {name!r}; objects: {', '.join(self._objects)}")
        return self._objects[name]

    def _articulation(self, name: str) -> _Joint:
        if name not in self._joints:
            raise KeyError(f"no articulation {name!r}; articulations: {', '.join(self._joints)}")
        return self._joints[name]

    def _support(self, p: Sequence[float], bottom: float) -> Surface:
        """The highest surface under ``p`` whose top is not more than SURFACE_CAPTURE_M above ``bottom``."""
        best: Surface | None = None
        for s in self.surfaces:
            if s.under(p) and s.height_m <= bottom + SURFACE_CAPTURE_M and (best is None or s.height_m > best.height_m):
                best = s
        return best or Surface("floor", 0.0, None)

    def _update_palms(self) -> None:
        self._kin.set_q({n: self._q[n] for n in CONTROLLED_JOINTS})
        self._palms = {s: self._kin.T_world_frame(PALM_FRAME[s]) for s in SIDES}

    def _commanded_closure(self, side: str) -> float:
        c = self._closed[side]
        return float(np.clip(np.mean([self._target[j] / v for j, v in c.items()]), 0.0, 1.0))

    def _zone_distance(self, side: str, p_world: np.ndarray) -> tuple[float, np.ndarray]:
        """Distance [m] of a world point from the hand's pinch zone, and the zone point nearest it (palm frame)."""
        T = self._palms[side]
        p = T[:3, :3].T @ (np.asarray(p_world, float) - T[:3, 3])
        (x0, x1), (y0, y1), (z0, z1) = PINCH_ZONE_M
        if side == "left":
            y0, y1 = -y1, -y0
        near = np.clip(p, [x0, y0, z0], [x1, y1, z1])
        return float(np.linalg.norm(p - near)), near

    def _bar(self, j: _Joint, value: float) -> np.ndarray:
        """Points along the handle's bar at joint ``value`` [world]: the vertical axis of its
        handle area (where the bar is when closed), carried along the joint."""
        area = self._nominal.area(j.art.handle_area)
        c = np.asarray(area.center, float)
        zs = np.linspace(c[2] - area.size[2] / 2, c[2] + area.size[2] / 2, _HANDLE_SAMPLES)
        pts = np.column_stack([np.full_like(zs, c[0]), np.full_like(zs, c[1]), zs])
        return self._carry(j, pts, value)

    @staticmethod
    def _carry(j: _Joint, pts: np.ndarray, value: float) -> np.ndarray:
        a = np.asarray(j.art.axis, float)
        if j.art.kind == "prismatic":
            return pts + a * value
        o = np.asarray(j.art.anchor, float)
        return o + (pts - o) @ _rotation_about(a, value).T

    def _try_grasp(self, side: str) -> _Grip | None:
        """What a hand closing now grips: the nearest object or handle within tolerance of its pinch zone."""
        if self._miss[side] > 0:
            self._miss[side] -= 1
            return None
        held = {g.name for g in self._grip.values() if g is not None}
        best: tuple[float, _Grip] | None = None
        T = self._palms[side]
        for o in self._objects.values():
            if not o.present or o.name in held:
                continue
            d, _ = self._zone_distance(side, o.position)
            if d <= self.grasp_tolerance_m and (best is None or d < best[0]):
                T_obj = np.eye(4)
                T_obj[:3, :3], T_obj[:3, 3] = o.rotation, o.position
                best = (d, _Grip(o.name, "object", o.body, T_palm_object=np.linalg.inv(T) @ T_obj))
        for j in self._joints.values():
            if j.art.name in held:
                continue
            for p in self._bar(j, j.value):
                d, near = self._zone_distance(side, p)
                if d <= self.grasp_tolerance_m and (best is None or d < best[0]):
                    best = (d, _Grip(j.art.name, "handle", j.body, p_palm=near, p0_world=T[:3, :3] @ near + T[:3, 3], value0=j.value))
        return best[1] if best else None

    def _let_go(self, side: str) -> None:
        g = self._grip[side]
        self._grip[side] = None
        if g is not None and g.kind == "object":
            self._objects[g.name].velocity = np.zeros(3)

    def _advance_one(self) -> None:
        dt = self.dt
        self._t += dt
        alpha = 1.0 if self.joint_lag_s <= 0 else 1.0 - math.exp(-dt / self.joint_lag_s)
        for n in CONTROLLED_JOINTS:
            q = self._q[n] + alpha * (self._target[n] - self._q[n])
            self._dq[n] = (q - self._q[n]) / dt
            self._q[n] = q
        self._update_palms()
        for t_knock, side in list(self._knocks):
            if self._t + 1e-9 >= t_knock:
                self._knocks.remove((t_knock, side))
                self._let_go(side)
        for side in SIDES:
            self._advance_hand(side, alpha)
        for side in SIDES:
            g = self._grip[side]
            if g is not None and g.kind == "handle":
                self._drive(side, g)
        held = {g.name: s for s, g in self._grip.items() if g is not None and g.kind == "object"}
        for o in self._objects.values():
            if not o.present:
                continue
            if o.name in held:
                self._carry_held(o, self._grip[held[o.name]])  # type: ignore[arg-type]
            else:
                self._fall(o)

    def _advance_hand(self, side: str, alpha: float) -> None:
        before = self._closure[side]
        c = before + alpha * (self._commanded_closure(side) - before)
        g = self._grip[side]
        if g is None and before < CONTACT_CLOSURE <= c:
            g = self._try_grasp(side)
            self._grip[side] = g
        if g is not None:
            if c < CONTACT_CLOSURE - RELEASE_CLOSURE_MARGIN:
                self._let_go(side)
            else:
                c = min(c, CONTACT_CLOSURE)  # the fingers stall on what they hold
        self._closure[side] = c
        for j in HAND_JOINTS[side]:
            q = c * self._closed[side].get(j, 0.0)
            self._dq[j] = (q - self._q[j]) / self.dt
            self._q[j] = q

    def _drive(self, side: str, g: _Grip) -> None:
        """A gripped handle: the hand's motion projected onto the joint, within its range."""
        j = self._joints[g.name]
        assert g.p_palm is not None and g.p0_world is not None
        T = self._palms[side]
        p = T[:3, :3] @ g.p_palm + T[:3, 3]
        a = np.asarray(j.art.axis, float)
        lo, hi = j.art.range
        value = j.value
        if j.art.kind == "prismatic":
            if not j.locked:
                value = float(np.clip(g.value0 + float(a @ (p - g.p0_world)), lo, hi))
            slip = float(np.linalg.norm((p - a * (value - g.value0)) - g.p0_world))
        else:
            o = np.asarray(j.art.anchor, float)
            w0, w = g.p0_world - o, p - o
            w0, w = w0 - a * (w0 @ a), w - a * (w @ a)
            if not j.locked:
                dphi = math.atan2(float(a @ np.cross(w0, w)), float(w0 @ w))
                value = float(np.clip(g.value0 + dphi, lo, hi))
            back = _rotation_about(a, -(value - g.value0)) @ (p - o)
            slip = float(np.linalg.norm(back - (g.p0_world - o)))
        j.pull = np.zeros(3)
        if j.breakaway_N > 0.0 and not j.locked:  # stuck: the handle stays, the hand strains on it
            if j.art.kind == "prismatic":
                handle = g.p0_world + a * (j.value - g.value0)
            else:
                handle = o + _rotation_about(a, j.value - g.value0) @ (g.p0_world - o)
            pull = HANDLE_STIFFNESS_N_PER_M * (p - handle)
            if float(np.linalg.norm(pull)) <= j.breakaway_N:
                value, j.pull = j.value, pull
                slip = float(np.linalg.norm(p - handle))
            else:
                j.breakaway_N = 0.0  # broke free
        j.velocity = (value - j.value) / self.dt
        j.value = value
        if slip > HANDLE_SLIP_M:
            self._grip[side] = None
            j.velocity = 0.0

    def _carry_held(self, o: _Object, g: _Grip) -> None:
        """A gripped object follows the palm, but stops on the surface it is pressed on."""
        assert g.T_palm_object is not None
        T = self._palms[self._side_of(g)] @ g.T_palm_object
        p = T[:3, 3].copy()
        s = self._support(p, p[2] - o.rest_m)
        p[2] = max(p[2], s.height_m + o.rest_m)
        o.velocity = (p - o.position) / self.dt
        o.position, o.rotation = p, T[:3, :3].copy()

    def _side_of(self, g: _Grip) -> str:
        return next(s for s in SIDES if self._grip[s] is g)

    def _fall(self, o: _Object) -> None:
        """A free object falls straight down onto the surface below, and settles there."""
        s = self._support(o.position, o.position[2] - o.rest_m)
        rest_z = s.height_m + o.rest_m
        if o.position[2] <= rest_z + _LANDED_M and o.velocity[2] <= 0.0:
            if o.position[2] != rest_z or np.any(o.velocity):
                self._land(o, rest_z)
            return
        vz = o.velocity[2] - GRAVITY_M_S2 * self.dt
        z = o.position[2] + vz * self.dt
        if z <= rest_z:
            self._land(o, rest_z)
            return
        o.velocity = np.array([0.0, 0.0, vz])
        o.position = np.array([o.position[0], o.position[1], z])

    @staticmethod
    def _land(o: _Object, z: float) -> None:
        o.position = np.array([o.position[0], o.position[1], z])
        o.velocity = np.zeros(3)
        tilt = math.acos(max(-1.0, min(1.0, float(o.rotation[2, 2]))))
        if 0.0 < tilt < SETTLE_UPRIGHT_RAD:
            x = o.rotation[:, 0]
            yaw = math.atan2(x[1], x[0]) if abs(x[2]) < 0.99 else math.atan2(-o.rotation[0, 1], o.rotation[1, 1])
            o.rotation = _rotation_about(np.array([0.0, 0.0, 1.0]), yaw)

    def _hand_contact(self, side: str) -> HandContact:
        g = self._grip[side]
        closure = self._commanded_closure(side)
        if g is None:
            return HandContact(side, 0.0, frozenset(), {}, frozenset(), frozenset(), closure)  # type: ignore[arg-type]
        f = GRIP_FORCE_N * max(0.0, closure - CONTACT_CLOSURE) / (1.0 - CONTACT_CLOSURE)
        b = frozenset({g.body})
        return HandContact(side, f, b, {g.body: f}, b, b, closure, net_force_by_body={g.body: self._hand_net_force(g)})  # type: ignore[arg-type]

    def _hand_net_force(self, g: _Grip) -> np.ndarray:
        """The hand's net force on what it grips [N, world]: a stuck handle's pull; an object off
        its surface its weight held up; pressed into it, the push down (the surface bears the
        weight: :meth:`_object_contacts`)."""
        if g.kind == "handle":
            return self._joints[g.name].pull.copy()
        o = self._objects[g.name]
        s = self._support(o.position, o.position[2] - o.rest_m)
        if o.position[2] - o.rest_m > s.height_m + _LANDED_M:
            return np.array([0.0, 0.0, self.object_mass_kg * GRAVITY_M_S2])
        return np.array([0.0, 0.0, -self._press_depth(o, g) * self.surface_stiffness_n_per_m])

    def _press_depth(self, o: _Object, g: _Grip) -> float:
        """How far below its surface the palm would put a gripped object [m] (≥ 0)."""
        assert g.T_palm_object is not None
        s = self._support(o.position, o.position[2] - o.rest_m)
        free_z = float((self._palms[self._side_of(g)] @ g.T_palm_object)[2, 3])
        return max(0.0, s.height_m + o.rest_m - free_z)

    def _object_contacts(self) -> dict[str, dict[str, float]]:
        """Per present object, the surface it presses and how hard [N]: its weight, plus, held,
        the stiffness × the depth the palm would put it below the surface."""
        out: dict[str, dict[str, float]] = {}
        held = {g.name: s for s, g in self._grip.items() if g is not None and g.kind == "object"}
        for o in self._objects.values():
            if not o.present:
                continue
            out[o.name] = {}
            s = self._support(o.position, o.position[2] - o.rest_m)
            on = o.position[2] - o.rest_m <= s.height_m + _LANDED_M
            if not on:
                continue
            weight = self.object_mass_kg * GRAVITY_M_S2
            if o.name in held:
                g = self._grip[held[o.name]]
                assert g is not None
                out[o.name][s.name] = weight + self.surface_stiffness_n_per_m * self._press_depth(o, g)
            else:
                out[o.name][s.name] = weight
        return out


@hookimpl
def lfo_bt_register_backends(register) -> None:
    """Offer the fake as backend ``fake`` (``lfo-bt run FILE --backend fake``)."""
    register("fake", FakeBackend)
