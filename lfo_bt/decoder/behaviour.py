"""The base class of every decoder behaviour: a task as a generator of motion steps.

py_trees' lifecycle, kept strictly: ``initialise()`` starts a goal (creates the step
generator; nothing is planned before the world of that moment is known), ``update()`` polls
and never blocks (advances the current step one control cycle), ``terminate()`` cancels
(closes the generator).  Progress goes in ``feedback_message``; a failure's reason too, and
it is recorded on the context so the run's report can say why the tree failed.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
from py_trees.common import Status

from lfo_bt.decoder.steps import Step
from lfo_bt.errors import TaskFailure

__all__ = ["TaskBehaviour", "task_label"]


def task_label(task: Any) -> str:
    return str(task.type)


class TaskBehaviour(py_trees.behaviour.Behaviour):
    """Subclasses implement :meth:`steps`."""

    def __init__(self, task: Any, context: Any, name: str | None = None):
        super().__init__(name or task_label(task))
        self.task = task
        self.context = context
        self._gen: Iterator[Step] | None = None
        self._step: Step | None = None

    def steps(self) -> Iterator[Step]:
        """Yield the steps of this task; plan each from ``self.context.world()`` when reached."""
        raise NotImplementedError

    def initialise(self) -> None:
        self._gen = self.steps()
        self._step = None
        self.feedback_message = ""

    def update(self) -> Status:
        ctx = self.context
        try:
            while self._step is None:
                assert self._gen is not None
                self._step = next(self._gen)
                self._step.start(ctx)
            done = self._step.advance(ctx)
            if self._step.feedback:
                self.feedback_message = self._step.feedback
            if done:
                self._step = None
            return Status.RUNNING
        except StopIteration:
            return Status.SUCCESS
        except TaskFailure as exc:
            self.feedback_message = str(exc)
            ctx.record_failure(self.name, str(exc))
            return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if self._gen is not None and new_status == Status.INVALID:
            self._gen.close()
        self._gen, self._step = (None, None) if new_status == Status.INVALID else (self._gen, self._step)
