"""Test doubles for task plugins: build a task, get its behaviour through the plugin hooks,
tick it on a backend until it leaves RUNNING, and judge its postcondition.

py_trees tests its composites with :class:`py_trees.behaviours.TickCounter` (RUNNING for n
ticks, then a given status) and :class:`py_trees.behaviours.StatusQueue` (a scripted sequence
of statuses).  Our behaviours are scripts stepped one control period per tick
(:mod:`lfo_bt.decoder.bridge`), so the useful double is the other way round: a
:func:`tick` that drives a real behaviour — or a whole tree — the way the runner does (tick,
then advance the backend one period) and hands back the *status history*, which a test then
reads like a StatusQueue: ``RUNNING × n, SUCCESS``.

Everything goes through the same doors the tree builder uses (``pm.hook.lfo_bt_decoder_behaviour``,
``pm.hook.lfo_bt_postcondition``), so a plugin tested here is dispatched exactly as in a run.

Example (see ``docs/testing-plugins.md``)::

    from lfo_bt.testing import FakeBackend, fake_context, make_task, run_task

    backend, ctx = fake_context("kitchen")
    grasp = run_task(ctx, make_task("grasp", object="cup", hand="left", location="table-top"))
    assert grasp.succeeded and grasp.check.ok
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from lfo_bt.decoder.context import DecoderContext
from lfo_bt.model.taskmodel import Task, load_task_model
from lfo_bt.plugins import Registry, get_registry, make_plugin_manager
from lfo_bt.tasks import Check
from lfo_bt.testing.fake_backend import FakeBackend

__all__ = [
    "TickLog",
    "tick",
    "fake_context",
    "make_task",
    "behaviour_for",
    "postcondition_for",
    "TaskRun",
    "run_task",
    "run_tasks",
    "registry_with",
    "example_tasks",
]

#: Robot time after which :func:`tick` gives up on a behaviour still RUNNING [s].
DEFAULT_MAX_TIME_S = 60.0


@dataclass
class TickLog:
    """What ticking a behaviour produced: its status after every tick, its feedback message
    after every tick, and the robot time [s] at each."""

    statuses: list[Status] = field(default_factory=list)
    feedback: list[str] = field(default_factory=list)
    times: list[float] = field(default_factory=list)

    @property
    def final(self) -> Status:
        return self.statuses[-1] if self.statuses else Status.INVALID

    @property
    def running_ticks(self) -> int:
        """How many ticks the behaviour was RUNNING before it finished."""
        return sum(1 for s in self.statuses if s == Status.RUNNING)

    def runs_then(self, status: Status, at_least: int = 1) -> bool:
        """The history is ``RUNNING × n`` (n ≥ ``at_least``) followed by one ``status`` — the
        shape of every well-behaved task (it never reports SUCCESS/FAILURE and then runs again)."""
        *head, last = self.statuses or [Status.INVALID]
        return last == status and len(head) >= at_least and all(s == Status.RUNNING for s in head)

    def messages(self) -> list[str]:
        """The distinct feedback messages, in the order they first appeared."""
        seen: list[str] = []
        for m in self.feedback:
            if m and m not in seen:
                seen.append(m)
        return seen


def tick(node: py_trees.behaviour.Behaviour, context: DecoderContext, max_time_s: float = DEFAULT_MAX_TIME_S,
         on_tick: Callable[[int, DecoderContext], None] | None = None) -> TickLog:
    """Tick ``node`` (a behaviour or a tree) once per control period, advancing the backend one
    period after each tick — the runner's cycle — until it leaves RUNNING or ``max_time_s`` [s]
    of robot time passed (then it is stopped, INVALID is appended, and the log returned).
    ``on_tick(i, context)`` runs after tick ``i`` (a disturbance, a probe)."""
    log = TickLog()
    t0 = context.time()
    i = 0
    while True:
        node.tick_once()
        log.statuses.append(node.status)
        log.feedback.append(node.feedback_message)
        context.step()
        log.times.append(context.time())
        if on_tick is not None:
            on_tick(i, context)
        i += 1
        if node.status != Status.RUNNING:
            return log
        if context.time() - t0 > max_time_s:
            node.stop(Status.INVALID)
            log.statuses.append(Status.INVALID)
            log.feedback.append(f"still running after {max_time_s:.0f} s of robot time")
            log.times.append(context.time())
            return log


def fake_context(environment: Any = "kitchen", force: float | None = None, **backend_options: Any) -> tuple[FakeBackend, DecoderContext]:
    """A :class:`FakeBackend` on ``environment`` (a scene name or an EnvironmentModel) and a
    :class:`DecoderContext` on it (``force``: the ``--force`` override)."""
    backend = FakeBackend(environment, **backend_options)
    return backend, DecoderContext(backend, force_override=force)


def registry_with(*plugins: Any) -> Registry:
    """The installed plugins plus ``plugins`` (a plugin under test that is not installed)."""
    reg = get_registry()
    missing = [p for p in plugins if not reg.pm.is_registered(p) and getattr(getattr(p, "spec", None), "type", None) not in reg.tasks]
    return make_plugin_manager(extra=missing) if missing else reg


def example_tasks(path: str | os.PathLike[str], operation: int = 0, registry: Registry | None = None) -> list[Task]:
    """The tasks of one operation of a task-model file (validated like ``lfo-bt run`` does):
    realistic skill parameters and postures to test a plugin with."""
    return list(load_task_model(path, registry).operations[operation].tasks)


def make_task(type: str, registry: Registry | None = None, posture: Any = None, **skill: Any) -> Task:
    """A validated task of ``type`` with skill parameters ``skill`` (checked by the plugin's
    skill model, so a test cannot run a task no file could hold)."""
    reg = registry or get_registry()
    spec = reg.task(type)
    return Task(type=type, skill=spec.skill_model.model_validate(skill), posture=posture)


def behaviour_for(task: Any, context: DecoderContext, registry: Registry | None = None) -> py_trees.behaviour.Behaviour:
    """The behaviour the task's plugin gives, through ``pm.hook.lfo_bt_decoder_behaviour``."""
    node = (registry or get_registry()).pm.hook.lfo_bt_decoder_behaviour(task=task, context=context)
    if node is None:
        raise LookupError(f"no installed plugin provides a decoder behaviour for {task.type!r}")
    return node


def postcondition_for(task: Any, context: DecoderContext, node: Any = None, registry: Registry | None = None) -> Check:
    """The task's postcondition now, through ``pm.hook.lfo_bt_postcondition``, handed ``node``'s ``outcome``."""
    verdict = (registry or get_registry()).pm.hook.lfo_bt_postcondition(
        task=task, world=context.world(), context=context, outcome=getattr(node, "outcome", None))
    if verdict is None:
        raise LookupError(f"no installed plugin gives a postcondition for {task.type!r}")
    return verdict


@dataclass
class TaskRun:
    """One task ticked to its end: the behaviour, its tick log and its postcondition's verdict
    (judged on the tick after the behaviour finished, as the tree does)."""

    behaviour: Any
    log: TickLog
    check: Check

    @property
    def status(self) -> Status:
        return self.log.final

    @property
    def succeeded(self) -> bool:
        return self.log.runs_then(Status.SUCCESS)

    @property
    def failed(self) -> bool:
        return self.log.runs_then(Status.FAILURE)

    @property
    def reason(self) -> str:
        """The behaviour's feedback at its end (a failure's reason)."""
        return self.log.feedback[-1] if self.log.feedback else ""

    @property
    def outcome(self) -> Any:
        return getattr(self.behaviour, "outcome", None)


def run_task(context: DecoderContext, task: Any, registry: Registry | None = None, max_time_s: float = DEFAULT_MAX_TIME_S,
             on_tick: Callable[[int, DecoderContext], None] | None = None) -> TaskRun:
    """Get ``task``'s behaviour from its plugin, tick it until it leaves RUNNING, then judge
    its postcondition with the behaviour's ``outcome``."""
    node = behaviour_for(task, context, registry)
    node.setup_with_descendants()
    log = tick(node, context, max_time_s, on_tick)
    return TaskRun(node, log, postcondition_for(task, context, node, registry))


def run_tasks(context: DecoderContext, tasks: Iterable[Any], registry: Registry | None = None) -> list[TaskRun]:
    """Run ``tasks`` one after the other, stopping after the first that does not succeed."""
    out = []
    for t in tasks:
        out.append(run_task(context, t, registry))
        if not out[-1].succeeded:
            break
    return out

