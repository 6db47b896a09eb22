"""grasp: reach the object where it is *now* (on-site grasp position), close, verify."""

from __future__ import annotations

from typing import Any

from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.manipulation import reach_and_grasp
from lfo_bt.tasks import Check


class GraspBehaviour(TaskBehaviour):
    def run(self) -> None:
        reach_and_grasp(self.context, self.task, self.progress)


def behaviour(task: Any, context: Any) -> GraspBehaviour:
    return GraspBehaviour(task, context, name="grasp")


def postcondition(task: Any, world: Any, context: Any) -> Check:
    """The object is held: pinched by the thumb and an opposing finger."""
    return context.holding(task.skill.hand, task.skill.object)
