"""Run a task model on a backend, end to end: the library face of ``lfo-bt run``.

:func:`preflight` refuses a model the scene cannot mean (an area or object it does not
have) before anything moves; :func:`execute` builds the tree, runs it under the live
display, and returns the result with the JSON report.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from lfo_bt.motion.kinematics import CONTROLLED_JOINTS

from lfo_bt.decoder.builder import build_tree
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.decoder.display import TreeDisplay
from lfo_bt.decoder.monitor import TreeMonitor
from lfo_bt.decoder.report import build_report
from lfo_bt.decoder.runner import RunResult, run_tree
from lfo_bt.errors import BadInput
from lfo_bt.model.display import describe
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.model.taskmodel import TaskModelDocument

__all__ = ["preflight", "world_report", "Execution", "execute"]


def preflight(doc: TaskModelDocument, env: EnvironmentModel, source: str = "task model") -> None:
    """Every area, object and articulation the model names exists in the scene."""
    areas = {a.name for a in env.areas}
    things = {o.name for o in env.objects} | {a.name for a in env.articulations}
    problems = []
    for i, op in enumerate(doc.operations):
        for j, t in enumerate(op.tasks):
            loc = getattr(t.skill, "location", None)
            if loc is not None and loc not in areas:
                problems.append((f"operations[{i}].tasks[{j}].skill.location", f"no area {loc!r} in scene {env.scene!r}; areas: {', '.join(sorted(areas))}"))
            obj = getattr(t.skill, "object", None)  # a grasp's, or a non-prehensile task's
            if isinstance(obj, str) and obj not in things:
                problems.append((f"operations[{i}].tasks[{j}].skill.object", f"no object {obj!r} in scene {env.scene!r}; objects: {', '.join(sorted(things))}"))
    if doc.scene and doc.scene != env.scene:
        problems.append(("scene", f"the model was taught in scene {doc.scene!r}, not {env.scene!r}"))
    if problems:
        raise BadInput(source, problems)


def world_report(backend: Any) -> dict[str, Any]:
    """The final world state in the report's shape (see :mod:`lfo_bt.decoder.report`)."""
    w = backend.world()
    env = backend.environment
    return {
        "time": w.time,
        "objects": {n: {"position": p.position, "quaternion": p.quaternion, "tilt_deg": p.tilt * 57.29577951308232} for n, p in w.objects.items()},
        "articulations": {n: {"kind": a.kind, "value": a.value, "range": a.range, "fraction_open": a.fraction_open} for n, a in w.articulations.items()},
        "areas": {a.name: {"center": a.center, "size": a.size} for a in env.areas},
        "hands": {s: {"force": h.force, "contacts": sorted(h.bodies), "closure": h.closure} for s, h in w.hands.items()},
        **({"base": {"mount": w.base.mount, "pose": w.base.pose, "velocity": w.base.velocity}} if w.base is not None else {}),
    }


@dataclass
class Execution:
    result: RunResult
    report: dict[str, Any]
    context: DecoderContext
    monitor: TreeMonitor


def execute(
    doc: TaskModelDocument,
    backend: Any,
    force: float | None = None,
    display: str = "auto",  # auto | live | lines | quiet
    max_time: float = 120.0,
    realtime: bool = False,
    on_cycle: Callable[[DecoderContext], None] | None = None,
    source: str = "task model",
    stream: Any = None,
    registry: Any = None,
    posture_weight: float = 0.1,
) -> Execution:
    """Run ``doc`` on a freshly reset ``backend``; never raises for a robot failure.

    ``on_cycle(context)`` is called after every control period (a viewer's sync, a test's
    disturbance); ``registry`` overrides the installed plugins (tests)."""
    preflight(doc, backend.environment, source)
    context = DecoderContext(backend, force_override=force, on_cycle=on_cycle, posture_weight=posture_weight)
    root = build_tree(doc, context, registry)
    root.setup_with_descendants()
    monitor = TreeMonitor(root)
    live = {"auto": None, "live": True, "lines": False, "quiet": False}[display]
    with TreeDisplay(monitor, stream=stream, live=live, quiet=display == "quiet") as shown:
        result = run_tree(root, context, monitor, max_time=max_time, realtime=realtime)
    if display != "quiet":
        print(f"{result.outcome.upper()}" + (f": {result.reason}" if result.reason else ""), file=shown.stream)
    report = build_report(
        result,
        monitor,
        world_report(backend),
        planned=[{"what": w, "toppra_s": d, "executed_s": e} for w, d, e in context.planned],
        notes=context.notes,
        retargeted=context.retargeted,
        failures=[{"node": n, "reason": r} for n, r in context.failures],
        safety={
            "max_limit_violation_rad": context.max_limit_violation,
            "worst_joint": context.worst_joint,
            "final_joint_speed_max": float(np.max(np.abs([backend.world().joint_velocities[n] for n in CONTROLLED_JOINTS]))),
        },
    )
    report["posture"] = context.posture_watch.report(context.posture_targeted)
    report["tasks"] = [  # what each task was asked to do, in its skill model's own units
        {"operation": i, "type": t.type, "skill": dict(describe(t.skill))}
        for i, op in enumerate(doc.operations) for t in op.tasks
    ]
    backend_report = getattr(backend, "report", None)
    if callable(backend_report):  # a hardware backend's link and safety figures
        report["backend"] = backend_report()
    return Execution(result, report, context, monitor)
