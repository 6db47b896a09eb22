"""Positions a task model names must belong to its scene.

The schema bounds every coordinate by a room (:data:`~lfo_bt.model.bounds.MAX_COORDINATE_M`);
once the scene is known, a world-frame point farther than
:data:`~lfo_bt.model.bounds.SCENE_MARGIN_M` outside the box of its areas and robot mount
cannot be meant for it (a model encoded with a camera transform in millimetres, or taught in
another room).  ``lfo-bt validate`` applies this when the document names a built-in scene,
``lfo-bt run`` always (preflight), before anything moves.
"""

from __future__ import annotations

from typing import Any

from lfo_bt.model.environment import EnvironmentModel

__all__ = ["POINT_FIELDS", "point_problems"]

#: Skill fields that hold world points (one point, or a list of them).
POINT_FIELDS = ("waypoints", "origin", "center")


def point_problems(doc: Any, env: EnvironmentModel) -> list[tuple[str, str]]:
    """``(json_path, message)`` for every world-frame point of ``doc`` outside ``env``'s workspace."""
    lo, hi = env.workspace()
    box = f"({', '.join(f'{a:.1f}' for a in lo)})–({', '.join(f'{b:.1f}' for b in hi)}) m"
    problems: list[tuple[str, str]] = []
    for i, op in enumerate(doc.operations):
        for j, task in enumerate(op.tasks):
            skill = task.skill
            if getattr(skill, "frame", "world") != "world":
                continue
            for name in POINT_FIELDS:
                value = getattr(skill, name, None)
                if value is None:
                    continue
                points = value if name == "waypoints" else [value]
                for k, p in enumerate(points):
                    far = env.outside(p)
                    if far > 0:
                        where = f"operations[{i}].tasks[{j}].skill.{name}" + (f"[{k}]" if name == "waypoints" else "")
                        problems.append((where, f"({', '.join(f'{x:.4g}' for x in p)}) m is {far:.3g} m outside scene "
                                                f"{env.scene!r} (its areas and robot span {box})"))
                        break  # one per field is enough to see the cause
    return problems
