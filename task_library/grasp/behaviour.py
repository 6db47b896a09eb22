"""grasp: reach the object where it is *now* (on-site grasp position), close, verify."""

from __future__ import annotations


from lfo_bt.skills import Check, DecoderContext, Task, TaskBehaviour, WorldState, reach_and_grasp


class GraspBehaviour(TaskBehaviour):
    def run(self) -> None:
        reach_and_grasp(self.context, self.task, self.progress)


def behaviour(task: Task, context: DecoderContext) -> GraspBehaviour:
    return GraspBehaviour(task, context, name="grasp")


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """The object is held: pinched by the thumb and an opposing finger."""
    return context.holding(task.skill.hand, task.skill.object)
