"""The base class of every decoder behaviour: a task as a script, stepped by the tree.

py_trees' lifecycle, kept strictly (see each method): ``initialise()`` starts a goal — the
task's :meth:`TaskBehaviour.run` script, which plans from the world *of that moment* (the
object's pose now, not the demonstration's); ``update()`` polls and never blocks — it lets the
script run for exactly one control period (:mod:`lfo_bt.decoder.bridge`); ``terminate()``
cancels — an interrupted script unwinds at its next step.

A script fails by raising :class:`lfo_bt.errors.TaskFailure` with the reason a user reads;
the reason becomes the node's feedback and the run's reason.  It ends early and *successfully*
by returning.  Progress goes in :meth:`TaskBehaviour.progress` ("door 42°/65°").  What the
script measured or aimed at, which its postcondition judges, goes in :attr:`outcome`: a
dataclass the plugin declares, handed to the postcondition by the tree builder.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status

from lfo_bt.decoder.bridge import LockStep
from lfo_bt.errors import TaskFailure

__all__ = ["TaskBehaviour"]


class TaskBehaviour(py_trees.behaviour.Behaviour):
    """Subclasses implement :meth:`run`, using ``self.context`` (a
    :class:`lfo_bt.decoder.context.DecoderContext`) and ``self.task`` (the validated task,
    with ``task.skill`` its skill parameters)."""

    def __init__(self, task: Any, context: Any, name: str | None = None):
        """Construction happens when the tree is built, before anything runs: keep it cheap
        and read no world state here."""
        super().__init__(name or str(task.type))
        self.task = task
        self.context = context
        #: What :meth:`run` measured or aimed at, for the postcondition (a plugin-declared
        #: dataclass; ``None`` until the script sets it).  Reset at every start.
        self.outcome: Any = None
        self._ls: LockStep | None = None

    def run(self) -> None:
        """The task's motion, written as a blocking script against ``self.context``.

        Called once per start, in the script's own thread of control; every
        ``context.robot.step()`` (directly, or inside ``context.execute``/``move``) hands one
        control period back to the tree.  Raise :class:`TaskFailure` to fail, return to
        succeed, set :attr:`outcome` for the postcondition."""
        raise NotImplementedError

    def progress(self, message: str) -> None:
        """Set the feedback shown next to the node (called from the script)."""
        self.feedback_message = message

    def initialise(self) -> None:
        """py_trees calls this on the first tick after the node was not RUNNING: start the
        script (nothing moves before the following :meth:`update`)."""
        self.feedback_message = ""
        self.outcome = None
        self._ls = LockStep(self.run, self.name)
        self.context.running = self._ls
        watch = getattr(self.context, "posture_watch", None)
        if watch is not None:  # the manipulating arm: the grasp's hand, then the one holding
            side = getattr(self.task.skill, "hand", None) or self.context.active_hand
            watch.begin(self.name, self.task, side)

    def update(self) -> Status:
        """One tick: the script runs one control period.  RUNNING while it has more to do;
        SUCCESS when it returned; FAILURE (with the reason recorded) when it raised
        :class:`TaskFailure`.  Any other exception is a bug and propagates."""
        assert self._ls is not None
        done = self._ls.advance()
        if not done:
            return Status.RUNNING
        self.context.running = None
        watch = getattr(self.context, "posture_watch", None)
        if watch is not None:
            watch.end()
        err = self._ls.error
        if err is None:
            return Status.SUCCESS
        if isinstance(err, TaskFailure):
            self.feedback_message = str(err)
            self.context.record_failure(self.name, str(err))
            return Status.FAILURE
        raise err

    def terminate(self, new_status: Status) -> None:
        """py_trees calls this when the node stops: after SUCCESS/FAILURE (nothing to do), or
        with INVALID when a guard or parent interrupts it — then the script is cancelled and
        unwinds at its next step; the context's safe stop brakes the arm."""
        if self._ls is not None and new_status == Status.INVALID:
            self._ls.cancel()
            self.context.running = None
