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
from lfo_bt.errors import BadInput
from scenes.kitchen.layout import VARIATIONS, KitchenLayout, environment_model, sample_layout

#: The variation ``--randomize`` draws on each mount (see :class:`scenes.kitchen.layout.Variation`).
#: Both keep the stand's small one for now: on the kitchen's (``--randomize kitchen``) the
#: walking robot's examples do not yet meet issue 13's 98 % (docs/randomization.md has the
#: figures), and its tests and benchmarks were measured on this one.  A walking robot's
#: default becomes ``"kitchen"`` when they do.
VARIATION_OF_MOUNT = {"mobile": "stand", "fixed": "stand"}

__all__ = ["KitchenScene", "build_kitchen_spec", "build_kitchen", "plugin"]


def build_kitchen_spec(seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed",
                       visuals: bool = True) -> tuple[mujoco.MjSpec, KitchenLayout]:
    """The kitchen ``MjSpec`` (robot included, on ``mount``) for one reset, and its layout."""
    layout = sample_layout(seed, randomize, VARIATION_OF_MOUNT[mount])
    env = environment_model(layout)
    spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount, visuals=visuals)
    spec.modelname = "lfo_bt_kitchen"
    add_kitchen(spec, layout)
    return spec, layout


def build_kitchen(seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed", visuals: bool = True) -> BuiltScene:
    """Build and compile the kitchen; ``randomize`` uses ``seed`` for object and furniture offsets."""
    t0 = time.perf_counter()
    spec, layout = build_kitchen_spec(seed, randomize, timestep, mount, visuals)  # type: ignore[arg-type]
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

    def layout(self, seed: int | None = None, randomize: bool | str = False, mount: str = "mobile") -> KitchenLayout:
        """The layout of the reset ``seed``; ``randomize`` draws the variation of ``mount``, or the
        one it names (``"kitchen"``, ``"stand"``: :data:`scenes.kitchen.layout.VARIATIONS`)."""
        if isinstance(randomize, str):
            if randomize not in VARIATIONS:
                raise BadInput("--randomize / --variation", f"no variation {randomize!r} in the kitchen; it has {', '.join(sorted(VARIATIONS))}")
            lay = sample_layout(seed, True, randomize)
            return replace(lay, **self.overrides) if self.overrides else lay
        lay = sample_layout(seed, randomize, VARIATION_OF_MOUNT[mount])
        return replace(lay, **self.overrides) if self.overrides else lay

    def environment(self, seed: int | None = None, randomize: bool = False, mount: str = "mobile") -> EnvironmentModel:
        return environment_model(self.layout(seed, randomize, mount))

    def build(self, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed", visuals: bool = True) -> BuiltScene:
        t0 = time.perf_counter()
        layout = self.layout(seed, randomize, mount)
        env = environment_model(layout)
        spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount, visuals=visuals)
        spec.modelname = "lfo_bt_kitchen"
        add_kitchen(spec, layout)
        model = spec.compile()
        return BuiltScene("kitchen", spec, model, layout, env, time.perf_counter() - t0)

    def reset(self, model: Any, data: Any, seed: int | None = None, randomize: bool = False) -> tuple[EnvironmentModel, KitchenLayout]:
        """Furniture placements (static bodies' ``body_pos``/``body_quat``), the door's friction and
        the cup's size, then ``mj_resetData``, then the cup and the sponge on their free joints.
        A model with base joints is a walking robot's: it gets the kitchen's variation."""
        mobile = all(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) >= 0 for n in BASE_JOINTS)
        layout = self.layout(seed, randomize, "mobile" if mobile else "fixed")
        for name, where in {"table": layout.table_placement(), "shelf": layout.shelf_placement(),
                            "cabinet": layout.cabinet_placement(), "fridge": layout.fridge_placement()}.items():
            bid = model.body(name).id
            model.body_pos[bid], model.body_quat[bid] = where.t, where.quat
        model.dof_frictionloss[model.jnt_dofadr[model.joint("fridge_door_hinge").id]] = layout.door_frictionloss
        _size_cup(model, layout)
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
        if mobile:
            for n, v in zip(BASE_JOINTS, layout.robot_start):
                data.qpos[model.jnt_qposadr[model.joint(n).id]] = v
        return environment_model(layout), layout


def _size_cup(model: Any, layout: KitchenLayout) -> None:
    """The cup's cylinder (and its stripe) at the layout's radius and height, with the mass
    properties and bounds a compile of that geometry computes (a solid cylinder)."""
    r, h = layout.cup_radius, layout.cup_height
    g, stripe = model.geom("cup").id, model.geom("cup_stripe").id
    model.geom_size[g, :2] = (r, h / 2)
    model.geom_rbound[g] = math.hypot(r, h / 2)
    model.geom_aabb[g] = (0.0, 0.0, 0.0, r, r, h / 2)
    model.geom_size[stripe, 2] = h / 2 - 0.005
    model.geom_pos[stripe, 0] = r - 0.0015
    bid = model.body("cup").id
    m = float(model.body_mass[bid])
    model.body_inertia[bid] = (m * (3 * r * r + h * h) / 12, m * (3 * r * r + h * h) / 12, m * r * r / 2)


class _Plugin:
    @hookimpl
    def lfo_bt_register_scenes(self, register: Any) -> None:
        register("kitchen", KitchenScene())


plugin = _Plugin()
