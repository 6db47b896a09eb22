"""The kitchen scene: the G1 at a table, a shelf, a cabinet with a drawer and a fridge.

A scene plugin (entry point ``kitchen = "scenes.kitchen:plugin"``): :class:`KitchenScene`
builds the compiled model, gives the environment model of a reset (areas shifted with the
furniture), and performs the reset itself.  Geometry lives in :mod:`scenes.kitchen.layout`,
MJCF assembly in :mod:`scenes.kitchen.furniture`, the robot in :mod:`scenes.g1`.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import mujoco

from lfo_bt import hookimpl
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.scene import BuiltScene
from scenes.g1 import BASE_JOINTS, build_g1_spec
from scenes.kitchen.furniture import add_kitchen
from scenes.kitchen.layout import KitchenLayout, environment_model, sample_layout

__all__ = ["KitchenScene", "build_kitchen_spec", "build_kitchen", "plugin"]


def build_kitchen_spec(seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed") -> tuple[mujoco.MjSpec, KitchenLayout]:
    """The kitchen ``MjSpec`` (robot included, on ``mount``) for one reset, and its layout."""
    layout = sample_layout(seed, randomize)
    env = environment_model(layout)
    spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount)
    spec.modelname = "lfo_bt_kitchen"
    add_kitchen(spec, layout)
    return spec, layout


def build_kitchen(seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed") -> BuiltScene:
    """Build and compile the kitchen; ``randomize`` uses ``seed`` for object and furniture offsets."""
    t0 = time.perf_counter()
    spec, layout = build_kitchen_spec(seed, randomize, timestep, mount)
    model = spec.compile()
    return BuiltScene("kitchen", spec, model, layout, environment_model(layout), time.perf_counter() - t0)


class KitchenScene:
    """The kitchen as a :class:`lfo_bt.scene.Scene`.

    ``layout`` overrides fields of every sampled :class:`KitchenLayout` (e.g.
    ``KitchenScene(cabinet_offset=(0.08, 0, 0), robot_start=(0, 0, 0.26))`` in a user's scene
    file): a kitchen arranged differently, for tests and for a user's own kitchen.
    """

    name = "kitchen"

    def __init__(self, **layout: Any):
        self.overrides = layout

    def layout(self, seed: int | None = None, randomize: bool = False) -> KitchenLayout:
        lay = sample_layout(seed, randomize)
        return replace(lay, **self.overrides) if self.overrides else lay

    def environment(self, seed: int | None = None, randomize: bool = False) -> EnvironmentModel:
        return environment_model(self.layout(seed, randomize))

    def build(self, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed") -> BuiltScene:
        t0 = time.perf_counter()
        layout = self.layout(seed, randomize)
        env = environment_model(layout)
        spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount)
        spec.modelname = "lfo_bt_kitchen"
        add_kitchen(spec, layout)
        model = spec.compile()
        return BuiltScene("kitchen", spec, model, layout, env, time.perf_counter() - t0)

    def reset(self, model: Any, data: Any, seed: int | None = None, randomize: bool = False) -> tuple[EnvironmentModel, KitchenLayout]:
        """Furniture offsets (static bodies' ``body_pos``), then ``mj_resetData``, then the cup and
        the sponge on their free joints."""
        layout = self.layout(seed, randomize)
        offsets = {
            "table": layout.table_offset,
            "shelf": tuple(a + b for a, b in zip(layout.table_offset, layout.shelf_offset)),
            "cabinet": layout.cabinet_offset,
            "fridge": layout.cabinet_offset,
        }
        for name, off in offsets.items():
            model.body_pos[model.body(name).id] = off
        # the cup and the sponge: their free joints' reference pose (qpos0, and the body pose a
        # fresh build would have), so that after mj_setConst a reset model is the model a fresh
        # build of this seed compiles, constant for constant (eval workers reset; `run` builds)
        for name, (p, yaw) in {"cup": (layout.cup_position(), layout.cup_yaw), "sponge": (layout.sponge_position(), layout.sponge_yaw)}.items():
            bid = model.body(name).id
            qa = int(model.jnt_qposadr[model.body_jntadr[bid]])
            quat = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
            model.body_pos[bid], model.body_quat[bid] = p, quat
            model.qpos0[qa:qa + 3], model.qpos0[qa + 3:qa + 7] = p, quat
        mujoco.mj_setConst(model, data)
        mujoco.mj_resetData(model, data)
        # a walking robot starts where the layout says: its base joints carry it there
        if all(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) >= 0 for n in BASE_JOINTS):
            for n, v in zip(BASE_JOINTS, layout.robot_start):
                data.qpos[model.jnt_qposadr[model.joint(n).id]] = v
        return environment_model(layout), layout


class _Plugin:
    @hookimpl
    def lfo_bt_register_scenes(self, register: Any) -> None:
        register("kitchen", KitchenScene())


plugin = _Plugin()
