"""One ``pluggy.PluginManager`` and the registry built from it.

Plugins are found through the entry-point group ``lfo_bt`` — the built-in ones in
``task_library/`` and ``plugins/`` exactly like a third party's.  A plugin that fails to
import is reported (``Registry.failures``, ``lfo-bt plugins``) and skipped: one broken
plugin must not take the whole tool down.
"""

from __future__ import annotations

import functools
import importlib.metadata as md
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import pluggy

from lfo_bt import hookspecs
from lfo_bt.errors import UnknownPlugin
from lfo_bt.tasks import TaskSpec

__all__ = ["GROUP", "PluginInfo", "Registry", "make_plugin_manager", "get_registry"]

log = logging.getLogger("lfo_bt.plugins")
GROUP = "lfo_bt"


@dataclass
class PluginInfo:
    """One loaded entry point: where it came from and which hooks it implements."""

    name: str
    value: str
    distribution: str
    version: str
    hooks: list[str] = field(default_factory=list)


@dataclass
class Registry:
    """Everything the installed plugins provide, validated and deduplicated."""

    pm: pluggy.PluginManager
    tasks: dict[str, TaskSpec] = field(default_factory=dict)
    backends: dict[str, Callable[..., Any]] = field(default_factory=dict)
    recording_formats: dict[str, Any] = field(default_factory=dict)
    robots: dict[str, Any] = field(default_factory=dict)  #: name -> lfo_bt.robot.RobotDescription
    scenes: dict[str, Any] = field(default_factory=dict)  #: name -> :class:`lfo_bt.scene.Scene`
    plugins: list[PluginInfo] = field(default_factory=list)
    failures: list[tuple[str, str]] = field(default_factory=list)  #: (entry point, error)
    _task_plugins: dict[str, Any] = field(default_factory=dict)

    def task(self, task_type: str) -> TaskSpec:
        try:
            return self.tasks[task_type]
        except KeyError:
            raise UnknownPlugin("task type", task_type, list(self.tasks)) from None

    def plugin(self, task_type: str) -> Any:
        """The plugin object (a :class:`lfo_bt.tasks.TaskPlugin`) providing ``task_type``."""
        self.task(task_type)
        return self._task_plugins[task_type]

    def backend(self, name: str) -> Callable[..., Any]:
        try:
            return self.backends[name]
        except KeyError:
            raise UnknownPlugin("backend", name, list(self.backends)) from None

    def robot(self, name: str) -> Any:
        """The robot description registered as ``name`` (a :class:`lfo_bt.robot.RobotDescription`)."""
        try:
            return self.robots[name]
        except KeyError:
            raise UnknownPlugin("robot", name, list(self.robots)) from None

    def scene(self, name: str) -> Any:
        """The scene plugin registered as ``name`` (a :class:`lfo_bt.scene.Scene`)."""
        try:
            return self.scenes[name]
        except KeyError:
            raise UnknownPlugin("scene", name, list(self.scenes)) from None


def names_keyword(fn: Any, name: str) -> bool:
    """Whether a plugin's callable (a backend factory, a scene's ``build``) names the keyword
    ``name`` in its signature: the core then passes an optional argument only to plugins that
    know it (one that only forwards ``**options`` is not assumed to)."""
    import inspect

    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == name for p in params)


def make_plugin_manager(extra: list[Any] = (), load_entry_points: bool = True) -> Registry:  # type: ignore[assignment]
    """Build a fresh plugin manager and registry (tests pass ``extra`` plugin objects)."""
    pm = pluggy.PluginManager(GROUP)
    pm.add_hookspecs(hookspecs)
    reg = Registry(pm=pm)
    entries: list[tuple[Any, PluginInfo]] = []
    if load_entry_points:
        for ep in sorted(md.entry_points(group=GROUP), key=lambda e: e.name):
            dist = getattr(ep, "dist", None)
            info = PluginInfo(ep.name, ep.value, dist.name if dist else "?", dist.version if dist else "?")
            try:
                obj = ep.load()
            except Exception as exc:  # a broken plugin is reported, not fatal
                reg.failures.append((f"{ep.name} = {ep.value}", f"{type(exc).__name__}: {exc}"))
                log.warning("plugin %s failed to load: %s", ep.name, exc)
                continue
            entries.append((obj, info))
    for obj in extra:
        entries.append((obj, PluginInfo(getattr(obj, "__name__", type(obj).__name__), "(in process)", "-", "-")))
    for obj, info in entries:
        if pm.is_registered(obj):
            continue
        pm.register(obj, name=info.name if pm.get_plugin(info.name) is None else None)
        info.hooks = sorted(h.name for h in (pm.get_hookcallers(obj) or []))
        reg.plugins.append(info)

    def register_task(spec: TaskSpec) -> None:
        if not isinstance(spec, TaskSpec):
            reg.failures.append((repr(spec), "register_tasks was given something that is not a TaskSpec; ignored"))
            return
        if spec.type in reg.tasks:
            reg.failures.append((spec.type, "task type registered twice; the second was ignored"))
            return
        reg.tasks[spec.type] = spec

    for impl in pm.hook.lfo_bt_register_tasks.get_hookimpls():
        before = set(reg.tasks)
        impl.function(register_task)  # per implementation, to know which plugin gave which type
        for t in set(reg.tasks) - before:
            reg._task_plugins[t] = impl.plugin
    pm.hook.lfo_bt_register_backends(register=lambda name, factory: reg.backends.setdefault(name, factory))
    pm.hook.lfo_bt_register_robots(register=lambda desc: reg.robots.setdefault(desc.name, desc))
    pm.hook.lfo_bt_register_recording_formats(register=lambda name, reader: reg.recording_formats.setdefault(name, reader))
    pm.hook.lfo_bt_register_scenes(register=lambda name, scene: reg.scenes.setdefault(name, scene))
    return reg


@functools.lru_cache(maxsize=1)
def get_registry() -> Registry:
    """The process-wide registry of installed plugins (built on first use)."""
    return make_plugin_manager()
