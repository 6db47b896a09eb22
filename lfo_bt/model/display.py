"""How a skill model is shown to a person: each field's unit and whether it is displayed,
read from the model's own field metadata.

A skill model (built-in or a plugin's) declares them with pydantic's ``json_schema_extra``
(so they also appear in ``lfo-bt schema``)::

    distance: float = Field(description="travel along the axis", json_schema_extra={"unit": "m"})
    trajectory: list[Vec2] = Field(..., json_schema_extra={"unit": "m", "summary": False})

``unit`` is a unit symbol (``m``, ``N``, ``rad``, ``s``; ``unit`` for a unit direction);
``display: False`` hides a field from ``show`` and reports; ``summary: False`` keeps it out
of the one-line summary ``encode`` prints.  No core code names a skill's fields: ``show``,
the ``encode`` summary and the run report use :func:`describe`.
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel

__all__ = ["field_meta", "unit_of", "format_value", "describe"]


def field_meta(model: type[BaseModel] | BaseModel, name: str) -> dict[str, Any]:
    """The display metadata of field ``name`` (``{}`` when it declares none)."""
    cls = model if isinstance(model, type) else type(model)
    extra = cls.model_fields[name].json_schema_extra
    return dict(extra) if isinstance(extra, dict) else {}


def unit_of(model: type[BaseModel] | BaseModel, name: str) -> str:
    """The unit symbol field ``name`` declares ('' if none)."""
    return str(field_meta(model, name).get("unit", ""))


def _num(x: float) -> str:
    return f"{x:+.3g}" if abs(x) >= 1e-3 or x == 0 else f"{x:+.2e}"


def format_value(value: Any, unit: str = "") -> str:
    """``value`` for a person: numbers with their unit, angles also in degrees, paths as
    their length and ends."""
    suffix = f" {unit}" if unit and unit != "unit" else ""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, float)):
        if unit == "rad":
            return f"{math.degrees(value):.1f}° ({value:.3g} rad)"
        return f"{value:.3g}{suffix}"
    if isinstance(value, (tuple, list)):
        if value and all(isinstance(v, (tuple, list)) for v in value):
            ends = f"{format_value(value[0])} → {format_value(value[-1])}"
            return f"{len(value)} points, {ends}{suffix}"
        if all(isinstance(v, (int, float)) for v in value):
            return "(" + ", ".join(_num(float(v)) for v in value) + ")" + suffix
        return "(" + ", ".join(format_value(v) for v in value) + ")"
    if isinstance(value, dict):
        return ", ".join(f"{k}={v}" for k, v in value.items()) or "-"
    return str(value)


def describe(skill: BaseModel, summary: bool = False) -> list[tuple[str, str]]:
    """(field, formatted value) for every displayed field of ``skill``; with ``summary``,
    only those meant for a one-line summary.  ``frame`` is shown only when not ``world``."""
    out = []
    for name in type(skill).model_fields:
        meta = field_meta(skill, name)
        if meta.get("display", True) is False or (summary and meta.get("summary", True) is False):
            continue
        value = getattr(skill, name)
        if name == "frame" and value == "world":
            continue
        out.append((name, format_value(value, unit_of(skill, name))))
    return out
