"""The base class of every decoder behaviour: a task as a script, stepped by the tree.

py_trees' lifecycle, kept strictly: ``initialise()`` starts a goal — the task's
:meth:`TaskBehaviour.run` script, which plans from the world *of that moment* (the object's
pose now, not the demonstration's); ``update()`` polls and never blocks — it lets the
script run for exactly one control period (:mod:`lfo_bt.decoder.bridge`);
``terminate()`` cancels — an interrupted script unwinds at its next step.

A script fails by raising :class:`lfo_bt.errors.TaskFailure` with the reason a user reads;
the reason becomes the node's feedback and the run's reason.  Progress goes in
:meth:`TaskBehaviour.progress` ("door 42°/65°").
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status

from lfo_bt.decoder.bridge import LockStep
from lfo_bt.errors import TaskFailure

__all__ = ["TaskBehaviour"]


class TaskBehaviour(py_trees.behaviour.Behaviour):
    """Subclasses implement :meth:`run`, using ``self.context`` (and its ``primitives``)."""

    def __init__(self, task: Any, context: Any, name: str | None = None):
        super().__init__(name or str(task.type))
        self.task = task
        self.context = context
        self._ls: LockStep | None = None

    def run(self) -> None:
        """The task's motion, written as a blocking script against ``self.context``."""
        raise NotImplementedError

    def progress(self, message: str) -> None:
        """Set the feedback shown next to the node (called from the script)."""
        self.feedback_message = message

    def initialise(self) -> None:
        self.feedback_message = ""
        self._ls = LockStep(self.run, self.name)
        self.context.running = self._ls

    def update(self) -> Status:
        assert self._ls is not None
        done = self._ls.advance()
        if not done:
            return Status.RUNNING
        self.context.running = None
        err = self._ls.error
        if err is None:
            return Status.SUCCESS
        if isinstance(err, TaskFailure):
            self.feedback_message = str(err)
            self.context.record_failure(self.name, str(err))
            return Status.FAILURE
        raise err

    def terminate(self, new_status: Status) -> None:
        if self._ls is not None and new_status == Status.INVALID:
            self._ls.cancel()
            self.context.running = None
