"""Contact moves: carry a held object along an axis until it meets a surface.

A place ends on a *felt* contact, not on a distance: the object's contact force with anything
but the hands, read from the world every control period, stops the motion.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lfo_bt.backend import WorldState
from lfo_bt.errors import TaskFailure
from lfo_bt.motion.primitives import line_poses
from lfo_bt.skills.grasping import grasp_point

if TYPE_CHECKING:
    from lfo_bt.decoder.context import DecoderContext

__all__ = ["SurfaceContact", "move_until_contact", "surface_force", "CONTACT_FORCE_N"]

CONTACT_FORCE_N = 1.0  #: [N] a surface is met when the object presses on it this hard
CONTACT_SPEED = 0.25  #: share of the planner's limits while seeking contact
CONTACT_STEP_M = 0.005  #: [m] spacing of the straight path's samples


@dataclass(frozen=True)
class SurfaceContact:
    """What a contact move felt: the force that stopped it [N], how far the object travelled
    along the axis [m], and the bodies it rests on."""

    object: str
    force_N: float
    moved_m: float
    on: tuple[str, ...]
    t: float  #: [s] robot time of the contact


def surface_force(world: WorldState, obj: str) -> float:
    """Normal force between ``obj`` and everything but the hands [N]."""
    return float(sum(world.object_contacts.get(obj, {}).values()))


def move_until_contact(ctx: DecoderContext, side: str, obj: str, axis: Sequence[float], max_distance: float, what: str,
                       speed: float = CONTACT_SPEED, min_force: float = CONTACT_FORCE_N) -> SurfaceContact:
    """Move the held ``obj`` along ``axis`` until it presses on a surface with at least
    ``min_force`` [N] (its contact with anything but the hands, read from the world).
    ``max_distance`` [m]: no surface that far is a :class:`TaskFailure`."""
    point = grasp_point(ctx, side, obj)
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    T0 = ctx.tool_pose(side, point)
    T1 = T0.copy()
    T1[:3, 3] += a * max_distance
    start = np.asarray(ctx.world().objects[obj].position, float)
    touched: dict[str, float] = {}

    def contact(w: WorldState) -> str | None:
        f = surface_force(w, obj)
        if f >= min_force:
            touched["force"] = f
            return "contact"
        return None

    Q = ctx.plan(side, line_poses(T0, T1, CONTACT_STEP_M)[1:], point, what=what, orientation="upright")
    try:
        ctx.execute(Q, what, guard=contact, speed=speed, settle=0.0)
    except TaskFailure:
        if "force" not in touched:  # the guard's stop is the contact we wanted
            raise
    if "force" not in touched:
        raise TaskFailure(f"{what}: no surface within {max_distance * 100:.0f} cm along {tuple(round(float(x), 2) for x in a)}")
    moved = float(np.dot(np.asarray(ctx.world().objects[obj].position) - start, a))
    bodies = tuple(sorted(ctx.world().object_contacts.get(obj, {})))
    found = SurfaceContact(obj, touched["force"], moved, bodies, ctx.time())
    ctx.notes.setdefault("contacts", []).append({"what": what, "object": obj, "force_N": found.force_N, "on": list(bodies), "moved_m": moved, "t": found.t})
    return found
