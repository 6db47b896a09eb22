"""Scenes: what a scene plugin provides, and how a scene is found by name or by file.

A scene is an MJCF world with the robot in it plus its environment model (semantic areas as
named boxes, objects, articulations, the robot mount).  The core knows none of them: scene
packages register through the ``lfo_bt`` entry-point group (``lfo_bt_register_scenes``), and a
user's scene is a Python file defining ``scene`` (``lfo-bt run --scene path/to/my_scene.py``).
See ``docs/writing-a-scene.md``.

A scene also owns its *reset*: where its furniture stands and its objects start for a seed.
That is the one moment poses are written; from then on only physics moves anything.
"""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from pydantic import ValidationError

from lfo_bt.errors import BadInput, UnknownPlugin
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["Scene", "BuiltScene", "get_scene", "scene_names", "load_environment"]


@dataclass
class BuiltScene:
    """A compiled scene and what it means for one reset."""

    name: str
    spec: Any  #: the ``mujoco.MjSpec`` it was compiled from (``--save`` writes it)
    model: Any  #: the compiled ``mujoco.MjModel``
    layout: Any  #: the scene's own description of this reset (its geometry), opaque to the core
    environment: EnvironmentModel
    compile_time: float  #: [s] spec build + compile


@runtime_checkable
class Scene(Protocol):
    """What a scene plugin provides."""

    name: str

    def environment(self, seed: int | None = None, randomize: bool = False) -> EnvironmentModel:
        """The environment model of the reset with this seed (the nominal one without ``randomize``)."""
        ...

    def build(self, seed: int | None = None, randomize: bool = False, timestep: float = 0.004, mount: str = "fixed",
              visuals: bool = True) -> BuiltScene:
        """The MJCF world, robot included, compiled; the robot on ``mount`` (``"fixed"``: a
        stand; ``"mobile"``: a planar base, see ``docs/mobile-base.md``).  A scene that only
        offers the fixed mount may omit the argument.  ``visuals=False`` may leave out what
        only rendering uses (meshes without collision), for a run that renders nothing; the
        physics must not change.  A scene without the argument is always built whole."""
        ...

    def reset(self, model: Any, data: Any, seed: int | None = None, randomize: bool = False) -> tuple[EnvironmentModel, Any]:
        """Reset ``data`` (``mujoco.mj_resetData``) for this seed: place the static furniture
        (model body poses) and ``mujoco.mj_setConst`` before, the free objects (their free
        joints) after, so the reset model equals a fresh build of this seed.  Returns the
        environment model and the layout of this reset."""
        ...


def scene_names() -> list[str]:
    """Names of the installed scene plugins."""
    from lfo_bt.plugins import get_registry

    return sorted(get_registry().scenes)


def _from_file(path: Path) -> Scene:
    """A user's scene: a Python file that defines ``scene``."""
    if not path.is_file():
        raise BadInput(str(path), "no such scene file")
    name = f"lfo_bt_user_scene_{abs(hash(str(path.resolve())))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise BadInput(str(path), "not a Python scene file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # a user's file: report, do not crash
        raise BadInput(str(path), f"the scene file failed to load: {type(exc).__name__}: {exc}") from None
    scene = getattr(module, "scene", None)
    if scene is None or not isinstance(scene, Scene):
        raise BadInput(str(path), "defines no `scene` with name, environment(), build() and reset() (see docs/writing-a-scene.md)")
    return scene


def get_scene(name_or_path: str) -> Scene:
    """An installed scene by name, or a user's scene file (``*.py``).  Unknown names are bad
    input listing the installed scenes."""
    if name_or_path.endswith(".py"):
        return _from_file(Path(name_or_path))
    from lfo_bt.plugins import get_registry

    return get_registry().scene(name_or_path)


def load_environment(scene_or_path: str | Path, source: str | None = None, where: str = "") -> EnvironmentModel:
    """A scene's nominal environment model, by scene name or scene file, or an environment
    model JSON file (``*.json``).

    ``source`` / ``where``: the file and JSON path that named the scene (a recording's
    ``lfo_bt.scene``, or ``--scene``), so an unknown scene is reported there."""
    from lfo_bt.fileio import read_json
    from lfo_bt.model.taskmodel import format_loc

    p = str(scene_or_path)
    if not p.endswith(".json"):
        try:
            return get_scene(p).environment()
        except UnknownPlugin as exc:
            if source is None:
                raise
            raise BadInput(source, [(where, msg) for _, msg in exc.problems]) from None
    path = Path(p)
    data = read_json(path)
    try:
        return EnvironmentModel.model_validate(data)
    except ValidationError as exc:
        raise BadInput(str(path), [(format_loc(tuple(e["loc"])), str(e["msg"])) for e in exc.errors()]) from None
