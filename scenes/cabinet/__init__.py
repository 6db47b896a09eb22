"""The cabinet scene: the G1 before one tall cabinet, a hinged door on its right upper part and
a drawer lower down.  Nothing else: no table, no shelf, no free objects.

A second, deliberately small scene registered through the same entry point as the kitchen
(``scene_cabinet = "scenes.cabinet:plugin"``), so the scene boundary is exercised by more than
one implementation.  It reuses the kitchen's furniture builders (a drawer unit and a door unit)
with its own geometry: the drawer sits 12 cm lower than the kitchen's and the door 12 cm lower
and 10 cm shorter, so grasps, pulls and retreats meet other heights.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import mujoco
import numpy as np

from lfo_bt import hookimpl
from lfo_bt.model.environment import Area, Articulation, EnvironmentModel, RobotMount
from lfo_bt.scene import BuiltScene
from scenes.g1 import build_g1_spec
from scenes.kitchen.furniture import add_cabinet_and_drawer, add_door_unit, add_stage
from scenes.kitchen.layout import ROBOT_BASE, Box, KitchenLayout

__all__ = ["CabinetScene", "cabinet_layout", "environment_model", "plugin"]

#: The cabinet's geometry: the kitchen's units, re-dimensioned [m].
CABINET = dict(
    cabinet=Box((0.44, -0.50, 0.0), (0.94, -0.08, 0.80)),
    drawer_opening=Box((0.44, -0.36, 0.64), (0.92, -0.10, 0.78)),
    drawer_handle_z=(0.655, 0.77),
    fridge=Box((0.532, -0.50, 0.80), (0.94, -0.08, 1.40)),
    door_hinge=(0.50, -0.09, 0.82),
    door_height=0.56,
    door_handle_z=(0.88, 1.14),
)
MAX_OFFSET_M = 0.01  #: the cabinet moves this much in x and y under --randomize


def cabinet_layout(seed: int | None = None, randomize: bool = False) -> KitchenLayout:
    """The cabinet's geometry for one reset (the whole unit shifted under ``randomize``)."""
    lay = dataclasses.replace(KitchenLayout(), **CABINET, seed=seed)
    if randomize:
        rng = np.random.default_rng(seed)
        dx, dy = rng.uniform(-MAX_OFFSET_M, MAX_OFFSET_M, 2)
        lay = dataclasses.replace(lay, cabinet_offset=(float(dx), float(dy), 0.0))
    return lay


def _area(name: str, box: Box) -> Area:
    return Area(name=name, center=box.center, size=box.size)


def environment_model(layout: KitchenLayout) -> EnvironmentModel:
    """Areas (the two handles, the drawer's and the cupboard's insides) and the two articulations."""
    r = 0.03
    off = layout.cabinet_offset
    dh, dz = layout.drawer_handle_xyz(), layout.drawer_handle_z
    fh, fz = layout.door_handle_xyz(), layout.door_handle_z
    d, f, h = layout.drawer_box(), layout.fridge_box(), layout.hinge()
    return EnvironmentModel(
        scene="cabinet",
        robot=RobotMount(base_position=ROBOT_BASE, base_quaternion=(1.0, 0.0, 0.0, 0.0)),
        areas=[
            _area("door-handle", Box((fh[0] - r, fh[1] - r, fz[0] + off[2]), (fh[0] + r, fh[1] + r, fz[1] + off[2]))),
            _area("drawer-handle", Box((dh[0] - r, dh[1] - r, dz[0] + off[2]), (dh[0] + r, dh[1] + r, dz[1] + off[2]))),
            _area("cupboard-inside", Box((f.lo[0] + 0.04, f.lo[1] + 0.04, f.lo[2] + 0.04), (f.hi[0] - 0.04, f.hi[1] - 0.04, f.lo[2] + 0.30))),
            _area("drawer-inside", Box((d.lo[0] + 0.04, d.lo[1] + 0.03, d.lo[2] + 0.02), (d.hi[0] - 0.06, d.hi[1] - 0.03, d.hi[2] - 0.02))),
        ],
        objects=[],
        articulations=[
            Articulation(name="cabinet-door", kind="revolute", joint="fridge_door_hinge", handle_area="door-handle",
                         axis=(0.0, 0.0, -1.0), anchor=tuple(round(v, 6) for v in h), range=(0.0, round(layout.door_open_stop, 6)),
                         body="fridge_door"),
            Articulation(name="drawer", kind="prismatic", joint="drawer_slide", handle_area="drawer-handle",
                         axis=(-1.0, 0.0, 0.0), anchor=tuple(round(v, 6) for v in dh), range=(0.0, layout.drawer_travel)),
        ],
    )


class CabinetScene:
    """The cabinet as a :class:`lfo_bt.scene.Scene`."""

    name = "cabinet"

    def environment(self, seed: int | None = None, randomize: bool = False) -> EnvironmentModel:
        return environment_model(cabinet_layout(seed, randomize))

    def build(self, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed", visuals: bool = True) -> BuiltScene:
        t0 = time.perf_counter()
        layout = cabinet_layout(seed, randomize)
        env = environment_model(layout)
        spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount, visuals=visuals)
        spec.modelname = "lfo_bt_cabinet"
        add_stage(spec)
        add_cabinet_and_drawer(spec, layout)
        add_door_unit(spec, layout)
        model = spec.compile()
        return BuiltScene("cabinet", spec, model, layout, env, time.perf_counter() - t0)

    def reset(self, model: Any, data: Any, seed: int | None = None, randomize: bool = False) -> tuple[EnvironmentModel, KitchenLayout]:
        layout = cabinet_layout(seed, randomize)
        for body in ("cabinet", "fridge"):
            model.body_pos[model.body(body).id] = layout.cabinet_offset
        mujoco.mj_setConst(model, data)  # the constants a fresh build of this layout computes
        mujoco.mj_resetData(model, data)
        return environment_model(layout), layout


class _Plugin:
    @hookimpl
    def lfo_bt_register_scenes(self, register: Any) -> None:
        register("cabinet", CabinetScene())


plugin = _Plugin()
