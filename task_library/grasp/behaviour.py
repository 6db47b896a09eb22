"""grasp: reach the object where it is *now* (on-site grasp position), close, verify."""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo_bt.skills import Check, DecoderContext, Displacement, Task, TaskBehaviour, WorldState, reach_and_grasp


@dataclass(frozen=True)
class GraspOutcome:
    """How far reaching and closing moved the object (from before the reach to the closed
    grip): a resting free object must stay put, a handle's joint barely turn."""

    moved: Displacement | None


class GraspBehaviour(TaskBehaviour):
    def run(self) -> None:
        self.outcome = GraspOutcome(reach_and_grasp(self.context, self.task, self.progress).moved)


def behaviour(task: Task, context: DecoderContext) -> GraspBehaviour:
    return GraspBehaviour(task, context, name="grasp")


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """The object is held: pinched by the thumb and an opposing finger.  The reason also
    says how far the grasp moved it (``outcome``; the figures are in ``notes["grasp"]``)."""
    held = context.holding(task.skill.hand, task.skill.object)
    if not isinstance(outcome, GraspOutcome) or outcome.moved is None:
        return held
    m = outcome.moved
    moved = f"{math.degrees(m.moved):.1f}° ({m.moved_m * 1000:.0f} mm at the handle)" if m.unit == "rad" else f"{m.moved * 1000:.0f} mm"
    return Check(held.ok, f"{held.reason}; the grasp moved it {moved}")
