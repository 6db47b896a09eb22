"""Which scenes exist, by name — the one place the backend and the CLI look them up."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from lfo_bt.errors import UnknownPlugin

__all__ = ["SCENES", "build_scene"]


def _kitchen(**kw: Any):
    from scenes.kitchen import build_kitchen

    return build_kitchen(**kw)


#: scene name -> builder(seed=..., randomize=..., timestep=..., mount=...) -> scenes.kitchen.BuiltScene
SCENES: dict[str, Callable[..., Any]] = {"kitchen": _kitchen}


def build_scene(name: str, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed"):
    """Build scene ``name`` with the robot on ``mount`` ("fixed" or "mobile"); an unknown name
    is bad input (exit code 2 on the CLI)."""
    if name not in SCENES:
        raise UnknownPlugin("scene", name, list(SCENES))
    return SCENES[name](seed=seed, randomize=randomize, timestep=timestep, mount=mount)
