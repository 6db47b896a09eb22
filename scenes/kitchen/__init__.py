"""The kitchen scene: the G1 at a table, a shelf, a cabinet with a drawer and a fridge.

``build_kitchen(seed, randomize)`` returns the compiled model together with the layout it
was built from and the matching environment model (areas shifted with the furniture).
Geometry lives in :mod:`scenes.kitchen.layout`, MJCF assembly in
:mod:`scenes.kitchen.furniture`, the robot in :mod:`scenes.g1`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco

from lfo_bt.model.environment import EnvironmentModel
from scenes.g1 import build_g1_spec
from scenes.kitchen.furniture import add_kitchen
from scenes.kitchen.layout import KitchenLayout, environment_model, sample_layout

__all__ = ["BuiltScene", "build_kitchen_spec", "build_kitchen"]


@dataclass
class BuiltScene:
    """A compiled scene and what it means."""

    name: str
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    layout: KitchenLayout
    environment: EnvironmentModel
    compile_time: float  # [s] spec build + compile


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
