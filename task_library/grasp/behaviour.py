"""grasp: reach the object where it is *now* (on-site grasp position), close, verify."""

from __future__ import annotations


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
    """The object is held: pinched by the thumb and an opposing finger."""
    return context.holding(task.skill.hand, task.skill.object)
