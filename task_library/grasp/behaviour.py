"""grasp: reach the object where it is *now* (on-site grasp position), close, verify."""

from __future__ import annotations

from typing import Any

from lfo_bt.skills import Check, TaskBehaviour, reach_and_grasp


class GraspBehaviour(TaskBehaviour):
    def run(self) -> None:
        reach_and_grasp(self.context, self.task, self.progress)


def behaviour(task: Any, context: Any) -> GraspBehaviour:
    return GraspBehaviour(task, context, name="grasp")


def postcondition(task: Any, world: Any, context: Any, outcome: Any = None) -> Check:
    """The object is held: pinched by the thumb and an opposing finger."""
    return context.holding(task.skill.hand, task.skill.object)
