"""State estimation: what the decoder believes about objects and articulations when its
perception is noisy — re-estimated on contact, servoed on what the hand feels.

A camera tracker reports an object's pose, a door's angle and a drawer's travel with an
error (:mod:`lfo_bt.perception` models one).  The robot's own joints are exact, and so is
everything derived from them: the palm's pose (forward kinematics of the measured joints)
and what the hand touches.  :class:`WorldEstimator` turns each perceived
:class:`~lfo_bt.backend.WorldState` into the decoder's belief, the one every behaviour, guard
and postcondition reads through ``DecoderContext.world()``:

* **Held, felt.**  While a hand grips a handle (it is the held object, the hand touches its
  body, and the hand has not started opening), the articulation's value is computed from the
  hand: the measured tool point (palm forward kinematics and the handle's grasp point) put
  through the joint's geometry from the environment model — the travel along a drawer's rail
  from the closed handle position, the angle about a door's hinge from the closed handle's
  bearing (:func:`felt_articulation_value`).  While a hand grips a free object, its pose is the
  measured palm pose times the object's pose in the palm: its centre at the grasp's tool point
  (where the closed hand holds it), its orientation the one believed when the grip closed.
* **Let go, remembered.**  When the hand opens, the last felt value or pose is kept: a part
  or an object left at rest does not move by itself.  The memory is dropped when the thing
  moves (its reported velocity exceeds :data:`MOVING_M_S` / :data:`MOVING_RAD_S`) or the
  reading leaves it by more than the gate (:data:`GATE_SIGMAS` σ of the perception, at least
  the floors below): then it is seen again.
* **Seen, averaged.**  Otherwise the belief is the mean of the readings since the thing last
  moved (or jumped outside the gate): averaging a resting object's readings over the
  approach takes the drifting part of a tracker's error down toward its bias.  An
  articulation's reading is clipped to its stops (a joint cannot be beyond them).

Velocities pass through as reported.  With exact perception (a backend that reports no
perception σ, ``perception_sigma_m``: MuJoCo, the fake backend, the DDS ground-truth source)
the decoder does not estimate at all and reads the world as given — a filter that trusts a
noiseless sensor fully is the identity, and today's behaviour stays bit-for-bit the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from lfo_bt.backend import ArticulationState, ObjectPose, WorldState
from lfo_bt.model.environment import Articulation
from lfo_bt.motion.ik import GRASP_POINT_BAR, PALM_NORMAL
from lfo_bt.motion.ik_targets import rotation_angle

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = [
    "WorldEstimator",
    "perception_sigma",
    "felt_articulation_value",
    "GATE_SIGMAS",
    "MOVING_M_S",
    "MOVING_RAD_S",
]

GATE_SIGMAS = 5.0  #: a reading this many perception σ from the belief is a real change, not noise
GATE_FLOOR_M = 0.02  #: the position gate is at least this [m]
GATE_FLOOR_RAD = 0.2  #: the orientation / door-angle gate is at least this [rad]
ANGLE_PER_METRE = 10.0  #: the tracker's angle σ per metre of its position σ [rad/m] (lfo_bt.perception)
MOVING_M_S = 0.03  #: an object (or a drawer) faster than this is moving: its memory and mean restart [m/s]
MOVING_RAD_S = 0.1  #: a door faster than this is moving [rad/s]
#: A grip ends (the felt estimate freezes) once the commanded closure falls this far below the
#: highest closure of the grip: the hand has started to open, and may back out of the object.
OPENING = 0.02
#: A part at rest believed within this many perception σ of one of its stops is believed on it.
STOP_SIGMAS = 2.0
#: A free object at rest believed within the orientation gate of upright is believed upright
#: (its stable pose on a surface; its yaw is kept).


#: Where the closed Dex3 hand holds a bar handle, in the palm frame [m]: the fingers pull the
#: bar from :data:`lfo_bt.motion.ik.GRASP_POINT_BAR` (where the hand reaches it) 2.4 cm toward
#: the palm and 0.3 cm toward the thumb as they close (measured in MuJoCo on the kitchen's
#: drawer and fridge door, noise-free: 1.8–2.6 cm over a pull, so the felt joint value is
#: good to about ±5 mm of drawer travel and ±0.03 rad of door angle).
HELD_BAR_POINT: dict[str, tuple[float, float, float]] = {
    side: (GRASP_POINT_BAR[side][0] - 0.024, GRASP_POINT_BAR[side][1] - math.copysign(0.003, PALM_NORMAL[side][1]), GRASP_POINT_BAR[side][2])
    for side in ("right", "left")
}


def perception_sigma(backend: Any) -> float:
    """The position σ [m] the backend's perception reports for its readings (0: exact)."""
    try:
        return float(getattr(backend, "perception_sigma_m", 0.0) or 0.0)
    except (TypeError, ValueError):
        return 0.0


def felt_articulation_value(art: Articulation, closed_point: np.ndarray, tool_point: np.ndarray) -> float:
    """The joint value [m or rad] that carries ``closed_point`` (a point of the moving part,
    where it is with the joint on its closed stop [m, world]) to the hand's ``tool_point``
    [m, world] — along the rail for a drawer, about the hinge for a door (the bearing from
    the axis, closed vs now)."""
    a = np.asarray(art.axis, float)
    a = a / np.linalg.norm(a)
    if art.kind == "prismatic":
        return float((np.asarray(tool_point, float) - closed_point) @ a)
    o = np.asarray(art.anchor, float)
    r0 = np.asarray(closed_point, float) - o
    r1 = np.asarray(tool_point, float) - o
    r0 = r0 - (r0 @ a) * a
    r1 = r1 - (r1 @ a) * a
    return float(math.atan2(float(np.cross(r0, r1) @ a), float(r0 @ r1)))


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def _upright(q: np.ndarray) -> np.ndarray:
    """The orientation with the same heading (the x axis's yaw) and no tilt."""
    R = ObjectPose(np.zeros(3), q).rotation
    yaw = math.atan2(R[1, 0], R[0, 0]) if abs(R[2, 0]) < 0.99 else math.atan2(-R[0, 1], R[1, 1])
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


@dataclass
class _Mean:
    """The running mean of a resting thing's readings (position and quaternion, or a value)."""

    n: int
    value: np.ndarray  # position, or [joint value]
    quat_sum: np.ndarray | None = None

    def add(self, x: np.ndarray, q: np.ndarray | None = None) -> None:
        self.n += 1
        self.value = self.value + (x - self.value) / self.n
        if q is not None and self.quat_sum is not None:
            self.quat_sum = self.quat_sum + (q if float(q @ self.quat_sum) >= 0 else -q)

    @property
    def quat(self) -> np.ndarray:
        assert self.quat_sum is not None
        return self.quat_sum / np.linalg.norm(self.quat_sum)


@dataclass
class _Grip:
    """A grip in progress: the object's pose in the palm, the highest closure seen."""

    side: str
    closure: float
    T_palm_obj: np.ndarray | None = None  # a free object's pose in the palm frame
    closed_point: np.ndarray | None = None  # a handle's: its grasp point with the joint closed
    opened: bool = False  # the hand has started to let go


class WorldEstimator:
    """The decoder's belief about objects and articulations (see the module docstring).

    Call it with every perceived world (``DecoderContext.world()`` does); calls at the same
    robot time add no new sample.  ``sigma_m``: the perception's position σ [m]."""

    def __init__(self, ctx: DecoderContext, sigma_m: float):
        self.ctx = ctx
        self.sigma_m = float(sigma_m)
        self.gate_m = max(GATE_FLOOR_M, GATE_SIGMAS * self.sigma_m)
        self.gate_rad = max(GATE_FLOOR_RAD, GATE_SIGMAS * self.sigma_m * ANGLE_PER_METRE)
        self._t: float | None = None
        self._obj_mean: dict[str, _Mean] = {}
        self._art_mean: dict[str, _Mean] = {}
        self._grips: dict[str, _Grip] = {}  # by object / articulation name
        self._felt_obj: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # last felt (position, quaternion)
        self._felt_art: dict[str, float] = {}  # last felt joint value
        self._last: WorldState | None = None
        self._held: tuple = ()

    def stale(self) -> bool:
        """Whether a hand took or let go of something since the last belief (believe again,
        even within the same instant: what it grips is felt from now on)."""
        return self._held_now() != self._held

    def _held_now(self) -> tuple:
        return tuple(sorted((k, v) for k, v in self.ctx.held.items() if v is not None))

    # --- grips ----------------------------------------------------------------------------
    def _gripping(self, w: WorldState, name: str) -> str | None:
        """The side that grips ``name`` now, or None.  A grip ends for good once the hand
        starts opening (what it held stays where it was felt last, however the open hand then
        moves), and is forgotten when no hand holds ``name`` any more."""
        ctx = self.ctx
        grip = self._grips.get(name)
        body = ctx.body_of(name)
        for side, held in ctx.held.items():
            if held != name or side not in w.hands or side not in w.palms:
                continue
            hand = w.hands[side]
            if grip is not None and grip.side == side:
                if grip.opened or hand.closure < grip.closure - OPENING:
                    grip.opened = True
                    return None
                # held, not opening: it moves with the hand even through a flicker of contact
                # (a hand that really lost it fails the holding guard)
                grip.closure = max(grip.closure, hand.closure)
                return side
            if body in hand.bodies:
                return side  # a new grip (the caller starts it)
        if grip is not None and name not in ctx.held.values():
            del self._grips[name]
        return None

    def _tool_point(self, w: WorldState, side: str, name: str) -> np.ndarray:
        """Where the gripped thing's reference point is, from the measured palm pose [m, world]:
        a free object's centre at the grasp's tool point, a bar at :data:`HELD_BAR_POINT`."""
        from lfo_bt.skills.grasping import grasp_point

        T = np.asarray(w.palms[side], float)
        p = HELD_BAR_POINT[side] if self.ctx.is_articulation(name) else grasp_point(self.ctx, side, name)
        return T[:3, :3] @ np.asarray(p, float) + T[:3, 3]

    # --- the belief -----------------------------------------------------------------------
    def __call__(self, w: WorldState) -> WorldState:
        held = self._held_now()
        if self._last is not None and self._last.time == w.time and held == self._held:
            # the same instant read again (a command reset the context's cache): only the
            # joint targets and hand closures may differ, the belief about things does not
            return replace(w, objects=self._last.objects, articulations=self._last.articulations)
        self._t, self._held = w.time, held  # (a grasp taken or let go this instant: believe again)
        objects = {n: self._object(w, n, p) for n, p in w.objects.items()}
        arts = {n: self._articulation(w, n, a) for n, a in w.articulations.items()}
        out = replace(w, objects=objects, articulations=arts)
        self._last = out
        return out

    def _object(self, w: WorldState, name: str, seen: ObjectPose) -> ObjectPose:
        side = self._gripping(w, name)
        grip = self._grips.get(name)
        if side is not None:
            T_palm = np.asarray(w.palms[side], float)
            closure = w.hands[side].closure
            if grip is None or grip.side != side or grip.T_palm_obj is None:
                # the grip closes: the object's centre is where the closed hand holds it; its
                # orientation is the one believed a moment ago
                p_before, q_before = self._believed_object(name, seen)
                T_wo = np.eye(4)
                T_wo[:3, :3] = ObjectPose(p_before, q_before).rotation
                T_wo[:3, 3] = self._tool_point(w, side, name)
                grip = self._grips[name] = _Grip(side, closure, np.linalg.inv(T_palm) @ T_wo)
            T = T_palm @ grip.T_palm_obj
            pose = ObjectPose(T[:3, 3].copy(), _quat_from_matrix(T[:3, :3]), seen.linear_velocity)
            self._felt_obj[name] = (pose.position, pose.quaternion)
            self._obj_mean.pop(name, None)
            return pose
        p, q = np.asarray(seen.position, float), np.asarray(seen.quaternion, float)
        moving = float(np.linalg.norm(seen.linear_velocity)) > MOVING_M_S
        felt = self._felt_obj.get(name)
        if felt is not None:
            R_off = ObjectPose(felt[0], felt[1]).rotation.T @ seen.rotation
            if moving or float(np.linalg.norm(p - felt[0])) > self.gate_m or rotation_angle(R_off) > self.gate_rad:
                del self._felt_obj[name]  # it moved: see it again
            else:
                return ObjectPose(felt[0], felt[1], seen.linear_velocity)
        m = self._obj_mean.get(name)
        if m is None or moving or float(np.linalg.norm(p - m.value)) > self.gate_m:
            m = self._obj_mean[name] = _Mean(1, p.copy(), q.copy())
        else:
            m.add(p, q)
        quat = m.quat
        if not moving and ObjectPose(m.value, quat).tilt <= self.gate_rad:
            quat = _upright(quat)  # at rest on a surface, an object stands in its stable pose
        return ObjectPose(m.value.copy(), quat, seen.linear_velocity)

    def _believed_object(self, name: str, seen: ObjectPose) -> tuple[np.ndarray, np.ndarray]:
        """The pose believed a moment ago (the last estimate), else the reading."""
        if self._last is not None and name in self._last.objects:
            b = self._last.objects[name]
            return np.asarray(b.position, float), np.asarray(b.quaternion, float)
        return np.asarray(seen.position, float), np.asarray(seen.quaternion, float)

    def _articulation(self, w: WorldState, name: str, seen: ArticulationState) -> ArticulationState:
        from lfo_bt.skills import grasping  # (grasping imports the decoder context, which builds this)

        ctx = self.ctx
        art = ctx.environment.articulation(name)
        lo, hi = seen.range
        side = self._gripping(w, name)
        if side is not None:
            grip = self._grips.get(name)
            closure = w.hands[side].closure
            tool = self._tool_point(w, side, name)
            if grip is None or grip.side != side or grip.closed_point is None:
                # the grip closes: from now on the part is where the hand holds its bar
                grip = self._grips[name] = _Grip(side, closure, closed_point=grasping.closed_handle_point(ctx, art))
            value = float(np.clip(felt_articulation_value(art, grip.closed_point, tool), lo, hi))
            self._felt_art[name] = value
            self._art_mean.pop(name, None)
            return replace(seen, value=value)
        gate = self.gate_rad if seen.kind == "revolute" else self.gate_m
        moving = abs(seen.velocity) > (MOVING_RAD_S if seen.kind == "revolute" else MOVING_M_S)
        v = float(np.clip(seen.value, lo, hi))
        felt = self._felt_art.get(name)
        if felt is not None:
            if moving or abs(v - felt) > gate:
                del self._felt_art[name]
            else:
                return replace(seen, value=felt)
        m = self._art_mean.get(name)
        if m is None or moving or abs(v - float(m.value[0])) > gate:
            m = self._art_mean[name] = _Mean(1, np.array([v]))
        else:
            m.add(np.array([v]))
        value = float(m.value[0])
        sigma = self.sigma_m * (ANGLE_PER_METRE if seen.kind == "revolute" else 1.0)
        if not moving:  # a part at rest this near a stop rests on it (where doors and drawers are left)
            for stop in (lo, hi):
                if abs(value - stop) <= STOP_SIGMAS * sigma:
                    value = stop
        return replace(seen, value=value)
