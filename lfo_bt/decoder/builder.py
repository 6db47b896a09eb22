"""Task model → one py_trees tree.

::

    {-} <instruction>                          operations in order
        {-} operation 0: pick-carry-place cup
            --> precondition: cup in table-top, right hand free
            --> stance                         (mobile mount: choose where to stand, walk there)
            --> grasp                          (task plugin's behaviour)
            --> grasp done?                    (task plugin's postcondition)
            -^- holding cup                    (guard: contact read from the world)
                {-} tasks
                    --> PC-NC
                    --> PC-NC done?
                    --> NC-NC  …
            --> release
            --> release done?
        {-} operation 1: push cup              a non-prehensile operation (no grasp, no release)
            --> precondition: cup in table-top, right hand free
            -^- cup supported, upright         (guard: the object's surface contact and tilt)
                {-} tasks
                    --> push
                    --> push done?

Every behaviour comes from the plugin answering ``pm.hook.lfo_bt_decoder_behaviour``, every
check from ``pm.hook.lfo_bt_postcondition`` (handed the behaviour's ``outcome``): the builder
knows no concrete task, and a plugin implementing the hooks without :class:`TaskPlugin` works.
"""

from __future__ import annotations

from typing import Any

import py_trees

from lfo_bt.decoder.guards import Condition, ContactGuard, HoldingGuard
from lfo_bt.decoder.stance import StanceBehaviour
from lfo_bt.errors import BadInput
from lfo_bt.model.taskmodel import TaskModelDocument
from lfo_bt.plugins import Registry, get_registry
from lfo_bt.tasks import Check

__all__ = ["build_tree"]


def _behaviour(registry: Registry, task: Any, context: Any, where: str) -> py_trees.behaviour.Behaviour:
    """The task's behaviour, from whichever plugin answers ``lfo_bt_decoder_behaviour``."""
    try:
        node = registry.pm.hook.lfo_bt_decoder_behaviour(task=task, context=context)
    except NotImplementedError as exc:
        raise BadInput(where, str(exc)) from None
    if node is None:
        raise BadInput(where, f"no installed plugin provides a decoder behaviour for {task.type!r}")
    if not isinstance(node, py_trees.behaviour.Behaviour):
        raise BadInput(where, f"the {task.type} plugin returned {node!r}, not a py_trees behaviour")
    return node


def _postcondition(registry: Registry, task: Any, node: Any, context: Any, label: str) -> Condition:
    """A check of the task's postcondition (``lfo_bt_postcondition``), handed what the behaviour
    ``node`` measured or aimed at (its ``outcome``)."""

    def check() -> Check:
        verdict = registry.pm.hook.lfo_bt_postcondition(task=task, world=context.world(), context=context,
                                                        outcome=getattr(node, "outcome", None))
        return verdict if verdict is not None else Check(False, f"no installed plugin gives a postcondition for {task.type!r}")

    return Condition(f"{label} done?", check, context.record_failure)


def _tasks(registry: Registry, tasks: list[Any], first: int, i: int, context: Any) -> py_trees.composites.Sequence:
    """Each task's behaviour followed by the check of its postcondition."""
    seq = py_trees.composites.Sequence("tasks", memory=True)
    for j, task in enumerate(tasks, start=first):
        label = f"{task.type}" if [t.type for t in tasks].count(task.type) == 1 else f"{task.type} ({j})"
        node = _behaviour(registry, task, context, f"operations[{i}].tasks[{j}]")
        node.name = label
        seq.add_children([node, _postcondition(registry, task, node, context, label)])
    return seq


def _non_prehensile(registry: Registry, i: int, op: Any, context: Any) -> py_trees.behaviour.Behaviour:
    """An operation without grasp or release (an open-hand push): the first task's object is
    in its area and the hand is free before it starts; while it runs, the object must stay
    supported by a surface and upright (:meth:`DecoderContext.supported`), not held."""
    s = op.tasks[0].skill
    hand, obj = s.hand, s.object
    seq = py_trees.composites.Sequence(f"operation {i}: {op.name or obj}", memory=True)
    pre = Condition(
        f"precondition: {obj} in {s.location}, {hand} hand free",
        lambda t=op.tasks[0]: context.grasp_precondition(t),
        context.record_failure,
    )
    guard = ContactGuard(
        f"{obj} supported, upright",
        _tasks(registry, op.tasks, 0, i, context),
        contact=lambda o=obj: context.supported(o),
        dt=context.dt,
        on_fail=context.record_failure,
    )
    seq.add_children([pre, guard])
    return seq


def build_tree(doc: TaskModelDocument, context: Any, registry: Registry | None = None) -> py_trees.behaviour.Behaviour:
    """Build the tree of a validated document for execution on ``context``."""
    registry = registry or get_registry()
    root = py_trees.composites.Sequence(doc.instruction or "task model", memory=True)
    for i, op in enumerate(doc.operations):
        if not all(registry.tasks[t.type].prehensile for t in op.tasks):
            root.add_child(_non_prehensile(registry, i, op, context))
            continue
        grasp, *middle, release = op.tasks
        hand, obj = grasp.skill.hand, grasp.skill.object
        seq = py_trees.composites.Sequence(f"operation {i}: {op.name or obj}", memory=True)
        pre = Condition(
            f"precondition: {obj} in {grasp.skill.location}, {hand} hand free",
            lambda g=grasp: context.grasp_precondition(g),
            context.record_failure,
        )
        tasks = py_trees.composites.Sequence("tasks", memory=True)
        for j, task in enumerate(middle, start=1):
            label = f"{task.type}" if [t.type for t in middle].count(task.type) == 1 else f"{task.type} ({j})"
            node = _behaviour(registry, task, context, f"operations[{i}].tasks[{j}]")
            node.name = label
            tasks.add_children([node, _postcondition(registry, task, node, context, label)])
        guard = HoldingGuard(
            f"holding {obj}",
            tasks,
            holding=lambda h=hand, o=obj: context.holding(h, o),
            dt=context.dt,
            on_fail=context.record_failure,
        )
        grasp_node = _behaviour(registry, grasp, context, f"operations[{i}].tasks[0]")
        release_node = _behaviour(registry, release, context, f"operations[{i}].tasks[{len(op.tasks) - 1}]")
        # a walking robot first picks where to stand for the whole operation
        stance = [StanceBehaviour(op, context, i)] if getattr(getattr(context, "primitives", None), "mount", "fixed") == "mobile" else []
        seq.add_children(
            [
                pre,
                *stance,
                grasp_node,
                _postcondition(registry, grasp, grasp_node, context, "grasp"),
                guard,
                release_node,
                _postcondition(registry, release, release_node, context, "release"),
            ]
        )
        root.add_child(seq)
    return root

