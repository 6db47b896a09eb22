"""RV-RV (turn a door): the demonstrated arc about the hinge, by its angle.

Postcondition (the task's purpose, issue 13): the door swept at least
``min(OPEN_ENOUGH_RAD, REACHED × demonstrated)`` — 60°, or 90 % of the demonstrated angle,
whichever is smaller.  A demonstrated angle the robot cannot reach (beyond the door's stop,
out of the body's reach, or where the door would swing into the robot) is executed as far as
it safely goes and reported under ``report.retargeted``.

**The force** (``skill.force``, or ``lfo-bt run --force``) is, in the model, the radial
force toward the hinge (taken by the hinge, not limited); here it is also the budget along
the arc: the hand's force on the door along its motion (the arc's tangent at the hand, from
the hand's contact forces) is limited to the force + 40 % (its 0.25 s running mean); a door
that needs more (latched, stuck) stops the task with a failure naming the force, and
``report.tasks[i].force`` gives the largest mean measured.
"""

from __future__ import annotations

import math

import numpy as np

from lfo_bt.model.environment import Articulation
from lfo_bt.skills import (
    ArticulationAim,
    Check,
    Retargeted,
    DecoderContext,
    Task,
    TaskBehaviour,
    WorldState,
    force_limit,
    handle_point,
    held_articulation,
    record_limit,
    turn_handle,
)

SNAP_DISTANCE_M = 0.05  #: a taught hinge this near the scene's joint, or as far from the handle (±) ...
SNAP_ANGLE_RAD = math.radians(10)  #: ... and this parallel to it is snapped onto the joint
#: The door must reach this share of the demonstrated sweep ...
REACHED = 0.9
#: ... or this much, whichever is smaller: a fridge opened 60° is open.
OPEN_ENOUGH_RAD = math.radians(60.0)
STOP_MARGIN_RAD = math.radians(2.0)  #: stay this far from a joint stop [rad]


def hinge_on_site(art: Articulation, center, hinge_axis, radius: float | None = None,
                  handle=None) -> tuple[np.ndarray, np.ndarray, float]:
    """The hinge to turn about: the taught one, snapped to the scene's joint when it is the
    same hinge — within 10° of parallel, and either within 5 cm of it or, when the taught
    ``radius`` [m] and the handle's position now are given, as far from the handle within 5 cm
    (the door itself may stand elsewhere than where it was taught: a kitchen's fridge is not
    where the demonstrator's stood).  The environment model is measured for this reset; the
    demonstration's estimate carries its fitting error.  Returns (point, axis, sign) where
    ``sign`` maps an angle about the taught axis onto the joint's coordinate."""
    c, a = np.asarray(center, float), np.asarray(hinge_axis, float)
    o, ja = np.asarray(art.anchor, float), np.asarray(art.axis, float)
    sign = 1.0 if float(a @ ja) >= 0 else -1.0
    parallel = abs(float(a @ ja)) > math.cos(SNAP_ANGLE_RAD)
    off = (c - o) - ja * float((c - o) @ ja)
    near = np.linalg.norm(off) < SNAP_DISTANCE_M
    if not near and radius is not None and handle is not None:
        arm = np.asarray(handle, float) - o
        near = abs(float(np.linalg.norm(arm - ja * float(arm @ ja))) - float(radius)) < SNAP_DISTANCE_M
    if near and parallel:
        return o, ja, sign
    return c, a, sign



class ArcBehaviour(TaskBehaviour):
    """Position control along the arc, the hand's force along it limited (module docstring);
    the grasp's compliance takes up what the hinge estimate is off.  The radial force of the
    model is not regulated."""

    def run(self) -> None:
        ctx, s = self.context, self.task.skill
        side, name, art = held_articulation(ctx, "revolute", "RV-RV")
        center, axis, sign = hinge_on_site(art, s.center, s.hinge_axis, s.radius, handle_point(ctx, name))
        value = ctx.world().articulations[name].value
        lo, hi = art.range
        asked = value + sign * s.angle
        target = float(np.clip(asked, lo + STOP_MARGIN_RAD, hi - STOP_MARGIN_RAD))
        if abs(target - asked) > math.radians(0.5):
            ctx.retargeted.append(
                Retargeted("RV-RV", math.degrees(abs(s.angle)), math.degrees(abs(target - value)), "deg",
                           f"the {name} stops at {math.degrees(hi if asked > hi else lo):.0f}°").as_dict()
            )
        # the aim keeps the demonstrated sweep: the postcondition judges against what was shown
        self.outcome = ArticulationAim(name, value, value + sign * s.angle)
        limit = force_limit(ctx, self.task, name)  # the task's force (or --force) + 40 % along the motion
        try:
            turn_handle(ctx, side, name, center, axis, target, f"turn {name}", self.progress, task="RV-RV", demonstrated=s.angle, limit=limit,
                        posture_task=self.task)  # issue 14: the arm follows the demonstrated posture
        finally:  # the report gives the peak measured, failed or not
            record_limit(ctx, self.task, limit, "revolute")


def behaviour(task: Task, context: DecoderContext) -> ArcBehaviour:
    return ArcBehaviour(task, context)


def required_sweep(demonstrated_rad: float) -> float:
    """The sweep that counts as done [rad]: 60°, or 90 % of the demonstrated one, whichever is smaller."""
    return min(OPEN_ENOUGH_RAD, REACHED * abs(demonstrated_rad))


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """Still RV, and the door swept at least 60° or 90 % of the demonstrated angle, whichever
    is smaller (in the demonstrated sense)."""
    if not isinstance(outcome, ArticulationAim) or outcome.name not in world.articulations:
        return Check(False, "the door did not turn")
    value = world.articulations[outcome.name].value
    want = outcome.target - outcome.start
    swept = (value - outcome.start) * (1.0 if want >= 0 else -1.0)
    need = required_sweep(want)
    return Check(swept >= need - 1e-6, f"{outcome.name} at {math.degrees(value):.0f}°: swept {math.degrees(swept):.0f}° of {math.degrees(abs(want)):.0f}° shown (needs {math.degrees(need):.0f}°)")
