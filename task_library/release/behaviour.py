"""release: open the hand, retreat, and check the object rests in the release location."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from lfo_bt.skills import (
    Check,
    DecoderContext,
    Displacement,
    Task,
    TaskBehaviour,
    TaskFailure,
    WorldState,
    open_and_retreat,
    where_is,
)

UPRIGHT_DEG = 15.0  #: a free object counts as upright below this tilt
RELEASE_TARGET_M = 0.005  #: [m] the built-in release's target: it moves what it lets go of less than this (issue 12)
AT_REST = 0.05  #: [m/s]


@dataclass(frozen=True)
class ReleaseOutcome:
    """How far letting go moved the object: before opening vs after the retreat (and the
    settling wait), a position [m] or a handle's joint value [rad or m]."""

    moved: Displacement


class ReleaseBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx = self.context
        side = ctx.active_hand
        obj = ctx.held_object(side)
        if obj is None:
            raise TaskFailure(f"nothing to release: the {side} hand holds nothing")
        let_go = open_and_retreat(ctx, side, obj, progress=self.progress)
        self.progress("letting it settle")
        ctx.robot.wait(0.3)
        # measured again once settled: what the release left, not a snapshot mid-wobble
        after = where_is(ctx, obj)
        moved = float(np.linalg.norm(np.subtract(after, let_go.before)))
        self.outcome = ReleaseOutcome(dataclasses.replace(let_go, after=after, moved=moved))
        ctx.notes["release"][-1] = self.outcome.moved.note()


def behaviour(task: Task, context: DecoderContext) -> ReleaseBehaviour:
    return ReleaseBehaviour(task, context, name="release")


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """The hand is off the object; a free object rests upright inside the release area.  The
    reason says how far letting go moved it (``outcome``: before opening vs settled after
    the retreat; the figures, with ``moved_m`` at the handle for a door, are in
    ``notes["release"]`` and so in ``--report`` and the ``lfo-bt eval`` tables).

    A release that moved the object more than :data:`RELEASE_TARGET_M` does **not** fail
    this check: the check is about the state the release leaves (let go, at rest, where it
    belongs), and a door left 2° short of where it was opened is still open.  The 5 mm is a
    quality target of the built-in release that ``benchmarks/bench_release.py`` and
    ``benchmarks/bench_run.py`` measure and report over seeds; the reason here says when a
    release exceeded it, so a run's report shows it."""
    loc = task.skill.location
    obj = context.last_released
    if obj is None:
        return Check(False, "no release happened")
    body = context.body_of(obj)
    if any(body in h.bodies for h in world.hands.values()):
        return Check(False, f"a hand still touches {obj}")
    moved = f", moved {_fmt(outcome.moved)} by the release" if isinstance(outcome, ReleaseOutcome) else ""
    if context.is_articulation(obj):
        return Check(True, f"let go of {obj}{moved}")
    pose = world.objects[obj]
    p = pose.position
    if not context.environment.area(loc).contains(p):
        return Check(False, f"{obj} is not in {loc}: at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m")
    tilt = math.degrees(pose.tilt)
    if tilt > UPRIGHT_DEG:
        return Check(False, f"{obj} tilted {tilt:.0f}°")
    if float(np.linalg.norm(pose.linear_velocity)) > AT_REST:
        return Check(False, f"{obj} still moving")
    return Check(True, f"{obj} rests in {loc}, tilt {tilt:.0f}°{moved}")


def _fmt(d: Displacement) -> str:
    over = f", more than the {RELEASE_TARGET_M * 1000:.0f} mm target" if d.moved_m >= RELEASE_TARGET_M else ""
    if d.unit == "rad":
        return f"{math.degrees(d.moved):.2f}° ({d.moved_m * 1000:.1f} mm at the handle{over})"
    return f"{d.moved * 1000:.1f} mm{over}"
