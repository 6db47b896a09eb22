"""The layout keeps the architecture: the engine knows no concrete task, robot, scene or backend,
and a plugin written against the hooks alone is used exactly like a built-in one."""

from __future__ import annotations

import ast
from pathlib import Path
from types import SimpleNamespace

import py_trees
import pytest

from lfo_bt import hookimpl
from lfo_bt.decoder.builder import _behaviour, _postcondition
from lfo_bt.errors import BadInput
from lfo_bt.plugins import make_plugin_manager
from lfo_bt.scene import get_scene, load_environment
from lfo_bt.tasks import Check

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"task_library", "plugins", "scenes", "robots"}
#: What a task plugin may import: the declaration (``lfo_bt.tasks``, light, loaded with the
#: registry), the pure models, the skills API (heavy: imported by daemons and behaviours), and
#: the fake backend and test doubles its tests run on (``lfo_bt.testing``), and the synthetic
#: demonstrator's plan API (a plugin's ``lfo_bt_synthetic_demonstrations``).
PUBLIC = ("tasks", "model", "skills", "testing", "synth")


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    out = []
    for node in ast.walk(tree):  # function-level (lazy) imports count too
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.lineno, node.module))
    return out


def test_the_engine_imports_no_concrete_task_robot_scene_or_backend():
    bad = []
    for path in sorted((ROOT / "lfo_bt").rglob("*.py")):
        for line, module in _imports(path):
            if module.split(".")[0] in FORBIDDEN:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not bad, "lfo_bt/ must not import plugins, task_library, scenes or robots:\n" + "\n".join(bad)


def test_the_import_check_would_catch_a_lazy_import(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from scenes.kitchen import layout\n")
    assert (2, "scenes.kitchen") in _imports(f)


def test_task_plugins_build_on_the_public_api_only():
    bad = []
    plugins = [ROOT / "task_library", ROOT / "plugins" / "lfo_bt_pour", ROOT / "plugins" / "lfo_bt_push"]
    for path in [p for d in plugins for p in sorted(d.rglob("*.py"))]:
        for line, module in _imports(path):
            top = module.split(".")
            if top[0] == "lfo_bt" and len(top) > 1 and top[1] not in PUBLIC:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not bad, f"task plugins import only {', '.join('lfo_bt.' + p for p in PUBLIC)}:\n" + "\n".join(bad)


class _HookOnly:
    """A plugin that implements the hooks directly, without subclassing TaskPlugin."""

    def __init__(self):
        self.seen_outcome = "never called"

    @hookimpl
    def lfo_bt_decoder_behaviour(self, task, context):
        if task.type != "HOOK-ONLY":
            return None
        node = py_trees.behaviours.Success(name="hook-only")
        node.outcome = {"felt": 3.0}
        return node

    @hookimpl
    def lfo_bt_postcondition(self, task, world, context, outcome):
        if task.type != "HOOK-ONLY":
            return None
        self.seen_outcome = outcome
        return Check(True, "fine")


def test_a_hook_only_plugin_is_dispatched_with_its_outcome():
    plugin = _HookOnly()
    reg = make_plugin_manager(extra=[plugin], load_entry_points=False)
    task = SimpleNamespace(type="HOOK-ONLY")
    ctx = SimpleNamespace(world=lambda: None, record_failure=lambda node, why: None)
    node = _behaviour(reg, task, ctx, "operations[0].tasks[1]")
    assert node.name == "hook-only"
    check = _postcondition(reg, task, node, ctx, "HOOK-ONLY")
    check.tick_once()
    assert check.status == py_trees.common.Status.SUCCESS
    assert plugin.seen_outcome == {"felt": 3.0}


def test_a_task_no_plugin_decodes_is_bad_input_naming_the_place():
    reg = make_plugin_manager(load_entry_points=False)
    with pytest.raises(BadInput, match=r"operations\[0\]\.tasks\[1\]: no installed plugin provides a decoder behaviour for 'NOPE'"):
        _behaviour(reg, SimpleNamespace(type="NOPE"), None, "operations[0].tasks[1]")


def test_scenes_come_from_the_entry_point_or_a_file(tmp_path):
    assert get_scene("kitchen").name == "kitchen"
    user = tmp_path / "my_scene.py"
    user.write_text(
        "from scenes.kitchen import KitchenScene\n"
        "class Mine(KitchenScene):\n"
        "    name = 'mine'\n"
        "scene = Mine()\n"
    )
    assert get_scene(str(user)).name == "mine"
    assert load_environment(str(user)).scene == "kitchen"  # it reuses the kitchen's environment
    broken = tmp_path / "broken.py"
    broken.write_text("scene = 5\n")
    with pytest.raises(BadInput, match="defines no `scene`"):
        get_scene(str(broken))
    with pytest.raises(BadInput, match="unknown scene 'garage'; known: .*kitchen"):
        get_scene("garage")
