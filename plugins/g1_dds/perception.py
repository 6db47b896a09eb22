"""Perception sources: what a real robot's joint states cannot tell the decoder.

A :class:`~lfo_bt.backend.WorldState` holds object poses, articulation values and hand
contacts besides the joints.  On hardware these come from perception (cameras, the Dex3
pressure sensors); the ``g1-dds`` backend asks a *perception source* for them, so the same
tree runs on MuJoCo, on the emulator and on a robot.

Sources are plugins: a module in the ``lfo_bt`` entry-point group implements the hook
:func:`lfo_bt_register_perception_sources` (spec below, added to the plugin manager by this
package) and calls ``register(name, factory)``; ``factory(link, **options)`` returns a
:class:`PerceptionSource`.  One source ships: ``ground-truth``.

**ground-truth** (:class:`GroundTruthSource`) reads the emulator's own simulator state,
published by ``lfo-bt emulate`` on two topics of ours (not Unitree's):

* ``rt/lfo_bt/ground_truth`` — :class:`GroundTruth_` at 125 Hz: the robot tick [ms] and a
  JSON payload with every free object's pose and velocity, every articulation's value, the
  hands' contacts (bodies touched, normal force per body, thumb/finger bodies) and what each
  object touches besides a hand, and (a mobile mount) the planar base's pose, velocity and
  executed command.  It is exact simulator state, i.e. perfect perception: a run on it says
  nothing about how a real perception pipeline would do.  On a robot the base pose would come
  from the robot's odometry or a localization system instead (not built).
* ``rt/lfo_bt/environment`` — :class:`Environment_`, latched: the scene's environment model
  (areas, objects, articulations, robot mount) of the emulator's layout.

Both carry a CRC-32 (zlib's) of their payload; a mismatch is refused like a bad LowState_.
"""

from __future__ import annotations

import json
import time
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pluggy

from lfo_bt.backend import ArticulationState, BaseState, HandContact, ObjectPose, WorldState
from lfo_bt.model.environment import EnvironmentModel

from plugins.g1_dds.idl_truth import Environment_, GroundTruth_

__all__ = [
    "TOPIC_GROUND_TRUTH",
    "TOPIC_ENVIRONMENT",
    "SceneState",
    "PerceptionSource",
    "GroundTruthSource",
    "encode_scene_state",
    "decode_scene_state",
    "payload_crc",
    "perception_sources",
    "PerceptionFault",
]

TOPIC_GROUND_TRUTH = "rt/lfo_bt/ground_truth"
TOPIC_ENVIRONMENT = "rt/lfo_bt/environment"

hookspec = pluggy.HookspecMarker("lfo_bt")


class PerceptionFault(Exception):
    """A perception message failed its CRC or could not be decoded."""


@dataclass(frozen=True)
class SceneState:
    """Everything but the joints: what a perception source reports at robot time ``tick_ms``."""

    tick_ms: int
    objects: Mapping[str, ObjectPose]
    articulations: Mapping[str, ArticulationState]
    hands: Mapping[str, HandContact]
    object_contacts: Mapping[str, Mapping[str, float]]
    #: the planar base (pose, velocity, command being executed); None when the source has none
    base: BaseState | None = None


class PerceptionSource(Protocol):
    """Supplies the scene around the robot."""

    name: str

    def environment(self, timeout_s: float) -> EnvironmentModel:
        """The environment model (areas, objects, articulations); waits up to ``timeout_s``."""
        ...

    def latest(self) -> SceneState | None:
        """The newest scene state, or None if none arrived yet (non-blocking)."""
        ...

    def close(self) -> None: ...


class _Specs:
    @hookspec
    def lfo_bt_register_perception_sources(self, register: Callable[[str, Callable[..., PerceptionSource]], None]) -> None:
        """Call ``register(name, factory)``; ``factory(link, **options)`` returns a PerceptionSource."""


def perception_sources() -> dict[str, Callable[..., PerceptionSource]]:
    """Every installed perception source, by name (through the ``lfo_bt`` plugin manager)."""
    from lfo_bt.plugins import get_registry

    pm = get_registry().pm
    if not hasattr(pm.hook, "lfo_bt_register_perception_sources") or pm.hook.lfo_bt_register_perception_sources.spec is None:
        pm.add_hookspecs(_Specs)
    found: dict[str, Callable[..., PerceptionSource]] = {}
    pm.hook.lfo_bt_register_perception_sources(register=lambda name, factory: found.setdefault(name, factory))
    return found


# --- payload ---------------------------------------------------------------------------------
def payload_crc(payload: str) -> int:
    return zlib.crc32(payload.encode("utf-8")) & 0xFFFFFFFF


def encode_scene_state(world: WorldState, tick_ms: int) -> GroundTruth_:
    """The simulator's world (without the joints) as a ground-truth message."""
    body = {
        "objects": {n: [p.position.tolist(), p.quaternion.tolist(), p.linear_velocity.tolist()] for n, p in world.objects.items()},
        "articulations": {n: [a.kind, a.value, a.velocity, list(a.range)] for n, a in world.articulations.items()},
        "hands": {
            s: {"force": h.force, "by_body": dict(h.force_by_body), "thumb": sorted(h.thumb_bodies), "finger": sorted(h.finger_bodies)}
            for s, h in world.hands.items()
        },
        "object_contacts": {n: dict(c) for n, c in world.object_contacts.items()},
    }
    if world.base is not None:
        b = world.base
        body["base"] = {"mount": b.mount, "pose": b.pose.tolist(), "velocity": b.velocity.tolist(), "command": b.command.tolist(),
                        "height": b.height}
    payload = json.dumps(body, separators=(",", ":"))
    return GroundTruth_(tick=int(tick_ms) & 0xFFFFFFFF, payload=payload, crc=payload_crc(payload))


def decode_scene_state(msg: GroundTruth_, closures: Mapping[str, float]) -> SceneState:
    if payload_crc(msg.payload) != msg.crc:
        raise PerceptionFault(f"CRC mismatch on {TOPIC_GROUND_TRUTH} (tick {msg.tick} ms): message refused")
    try:
        b = json.loads(msg.payload)
        objects = {n: ObjectPose(np.array(p), np.array(q), np.array(v)) for n, (p, q, v) in b["objects"].items()}
        arts = {n: ArticulationState(n, k, float(v), float(dv), (float(r[0]), float(r[1]))) for n, (k, v, dv, r) in b["articulations"].items()}
        hands = {}
        for s, h in b["hands"].items():
            hands[s] = HandContact(
                side=s, force=float(h["force"]), bodies=frozenset(h["by_body"]), force_by_body=dict(h["by_body"]),
                thumb_bodies=frozenset(h["thumb"]), finger_bodies=frozenset(h["finger"]), closure=float(closures.get(s, 0.0)),
            )
        contacts = {n: dict(c) for n, c in b["object_contacts"].items()}
        base = None
        if "base" in b:
            x = b["base"]
            if x["mount"] not in ("mobile", "fixed"):
                raise ValueError(f"base mount {x['mount']!r}")
            base = BaseState(x["mount"], np.array(x["pose"], float), np.array(x["velocity"], float), np.array(x["command"], float),
                             float(x["height"]))
            if base.pose.shape != (3,) or base.velocity.shape != (3,) or base.command.shape != (3,):
                raise ValueError("base pose, velocity and command need 3 numbers each")
    except (KeyError, TypeError, ValueError) as exc:
        raise PerceptionFault(f"undecodable message on {TOPIC_GROUND_TRUTH} (tick {msg.tick} ms): {exc}") from None
    return SceneState(int(msg.tick), objects, arts, hands, contacts, base)


def encode_environment(env: EnvironmentModel) -> Environment_:
    payload = env.model_dump_json()
    return Environment_(payload=payload, crc=payload_crc(payload))


# --- the ground-truth source -------------------------------------------------------------------
class GroundTruthSource:
    """Reads the emulator's ground truth (see the module docstring).  Not for a real robot."""

    name = "ground-truth"

    def __init__(self, link: Any, closures: Callable[[], Mapping[str, float]] = lambda: {}):
        from plugins.g1_dds.transport import LATCHED_QOS

        self._closures = closures
        self._truth = link.reader(TOPIC_GROUND_TRUTH, GroundTruth_)
        self._env = link.reader(TOPIC_ENVIRONMENT, Environment_, qos=LATCHED_QOS)
        self._latest: SceneState | None = None
        self.refused = 0

    def environment(self, timeout_s: float) -> EnvironmentModel:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for m in [m for m in self._env.take(4) if isinstance(m, Environment_)]:
                if payload_crc(m.payload) != m.crc:
                    raise PerceptionFault(f"CRC mismatch on {TOPIC_ENVIRONMENT}: environment model refused")
                return EnvironmentModel.model_validate_json(m.payload)
            time.sleep(0.01)
        raise TimeoutError(f"no environment model on {TOPIC_ENVIRONMENT} within {timeout_s:.1f} s")

    def latest(self) -> SceneState | None:
        msgs = [m for m in self._truth.take(64) if isinstance(m, GroundTruth_)]  # not a writer's goodbye
        for m in msgs:  # every message is checked, the newest is kept
            state = decode_scene_state(m, self._closures())
            if self._latest is None or state.tick_ms >= self._latest.tick_ms:
                self._latest = state
        return self._latest

    def close(self) -> None:
        pass
