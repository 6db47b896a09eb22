"""The kitchen with an obstacle: a block beside the robot, at its right elbow's height (issue 14).

Why: to show that the demonstrated posture matters, a scene where the robot's default arm
(the IK without a posture target) touches something the person's arm avoided.

**Placed by hand, and said so.**  The fixed-stand robot's posture-free arm does not hit any
naturally placed furniture in the kitchen, so the block sits where it matters: where the
robot's right elbow passes when it opens the fridge with the posture-free IK (the elbow ends
the handle approach near (0.15, -0.30, 1.05) m and drops to ~0.96 m while the door swings),
and 6 cm clear of the whole arm when it follows an elbow-high demonstration (the elbow stays
above ~1.09 m).  A floor-standing post or a shelf board there is also in the way of the
hand rising from its rest to the handle, elbow high or not (measured on the recorded arm
paths), so it is a 6 cm block fixed in space — the end of a bracket, a hanging lamp.  Nothing
in the decoder knows it: it is not in the environment model and the IK does not see it —
only the posture keeps the arm off it.

Use it as a scene file::

    lfo-bt run model.json --scene scenes/kitchen/obstacle.py

or ``ObstacleKitchen(...)``.  The block's body is :data:`OBSTACLE_BODY`, so a run's contacts
with it can be read from the simulation (``tests/test_posture_articulation.py``).
"""

from __future__ import annotations

import time
from typing import Any

import mujoco

from lfo_bt.scene import BuiltScene
from scenes.g1 import WORLD_CONAFFINITY, WORLD_CONTYPE, build_g1_spec
from scenes.kitchen import KitchenScene
from scenes.kitchen.furniture import add_kitchen, look_at_xyaxes
from scenes.kitchen.layout import environment_model

__all__ = ["OBSTACLE_BODY", "ObstacleKitchen", "scene"]

OBSTACLE_BODY = "obstacle_block"
#: [m, world] the block's centre and half-extents (the nominal kitchen: the robot's pelvis at the
#: origin, facing +x; the fridge door's hinge at (0.50, -0.09), its handle at (0.40, -0.43, 1.13))
CENTER_M = (0.06, -0.30, 1.00)
HALF_M = (0.03, 0.03, 0.03)
#: [m, world] the scene's extra camera ``obstacle``
CAMERA_EYE_M = (-0.55, -1.25, 1.45)
CAMERA_TARGET_M = (0.15, -0.30, 1.02)


class ObstacleKitchen(KitchenScene):
    """:class:`scenes.kitchen.KitchenScene` plus one static block (module docstring).  The
    environment model is the kitchen's: the block is what a task model does not know."""

    def __init__(self, center_m: tuple[float, float, float] = CENTER_M, half_m: tuple[float, float, float] = HALF_M, **layout: Any):
        super().__init__(**layout)
        self.center_m, self.half_m = tuple(center_m), tuple(half_m)

    def build(self, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed", visuals: bool = True) -> BuiltScene:
        t0 = time.perf_counter()
        layout = self.layout(seed, randomize)
        env = environment_model(layout)
        spec = build_g1_spec(env.robot.base_position, env.robot.base_quaternion, timestep=timestep, mount=mount, visuals=visuals)
        spec.modelname = "lfo_bt_kitchen_obstacle"
        add_kitchen(spec, layout)
        body = spec.worldbody.add_body()
        body.name = OBSTACLE_BODY
        g = body.add_geom()
        g.name = OBSTACLE_BODY
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = list(self.half_m)
        g.pos = list(self.center_m)
        g.rgba = [0.8, 0.3, 0.2, 1.0]
        g.contype, g.conaffinity = WORLD_CONTYPE, WORLD_CONAFFINITY
        cam = spec.worldbody.add_camera()  # behind the robot's right shoulder, looking at the block and the handle
        cam.name = "obstacle"
        cam.pos = list(CAMERA_EYE_M)
        cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
        cam.alt.xyaxes = look_at_xyaxes(CAMERA_EYE_M, CAMERA_TARGET_M)
        cam.fovy = 50.0
        return BuiltScene("kitchen", spec, spec.compile(), layout, env, time.perf_counter() - t0)


#: the scene a scene file must define (``--scene scenes/kitchen/obstacle.py``)
scene = ObstacleKitchen()
