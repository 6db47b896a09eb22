"""On site: a task model's coordinates follow the furniture it acts on (lfo_bt.decoder.site),
and a carry lifts its object clear of the surfaces on its way (lfo_bt.skills.clearance)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from conftest import EXAMPLES
from lfo_bt.decoder.site import on_site
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.scene import load_environment
from lfo_bt.skills.clearance import CLEARANCE_M, clear_surfaces
from scenes.kitchen.layout import environment_model, nominal_layout


def _env(**layout):
    return environment_model(replace(nominal_layout(), **layout))


def test_a_wipe_moves_and_turns_with_its_table():
    doc = load_task_model(EXAMPLES / "wipe-table.json")
    nominal = load_environment("kitchen")
    yaw = math.radians(10.0)
    site = _env(table_offset=(0.05, -0.03, 0.0), table_yaw=yaw)
    moved, notes, motions = on_site(doc, site, nominal)
    s0, s1 = doc.operations[0].tasks[1].skill, moved.operations[0].tasks[1].skill
    a0, a1 = nominal.area("wipe-area"), site.area("wipe-area")
    # the stroke's origin sits where it sat in the wipe area, in the area's own frame
    np.testing.assert_allclose(a1.local(s1.origin), a0.local(s0.origin), atol=1e-9)
    assert s1.plane_axes[0][0] == pytest.approx(math.cos(yaw)) and s1.plane_axes[0][1] == pytest.approx(math.sin(yaw))
    assert s1.trajectory == s0.trajectory and s1.force == s0.force  # plane coordinates and forces are the model's
    assert notes == [{"operation": 0, "area": "wipe-area", "moved_m": pytest.approx([a1.center[0] - a0.center[0], a1.center[1] - a0.center[1]], abs=1e-4),
                      "turned_deg": pytest.approx(10.0)}]
    assert doc.operations[0].tasks[1].skill.origin == s0.origin  # the model itself is not changed


def test_a_door_turns_about_its_own_hinge_wherever_the_fridge_stands():
    doc = load_task_model(EXAMPLES / "open-fridge.json")
    site = _env(cabinet_offset=(0.08, -0.06, 0.0), cabinet_yaw=math.radians(-8.0))
    moved, _, _ = on_site(doc, site, load_environment("kitchen"))
    arc = next(t.skill for t in moved.operations[0].tasks if t.type == "RV-RV")
    hinge = np.asarray(site.articulation("fridge-door").anchor)
    # the taught hinge (at the handle's height) lands on the scene's hinge axis
    assert np.linalg.norm(np.asarray(arc.center)[:2] - hinge[:2]) < 1e-6


def test_a_model_on_the_nominal_layout_is_used_as_written():
    doc = load_task_model(EXAMPLES / "pick-carry-place-cup.json")
    moved, notes, motions = on_site(doc, load_environment("kitchen"), load_environment("kitchen"))
    assert moved == doc and notes == [] and motions == {}
    same, notes, _ = on_site(doc, load_environment("kitchen"), None)  # a scene that cannot say
    assert same is doc and notes == []


def test_a_carry_beside_the_shelf_is_lifted_over_its_edge_and_never_lowered():
    env = load_environment("kitchen")
    shelf = env.area("shelf-top")
    floor = shelf.center[2] - shelf.size[2] / 2
    lo = shelf.center[1] - shelf.size[1] / 2
    # a cup 4 cm high under its reference point, carried low across the shelf's near edge
    W = np.array([[0.33, lo - 0.12, floor - 0.02], [0.33, lo + 0.10, floor + 0.06]])
    P, raised = clear_surfaces(W, env, [((0.0, 0.0, -0.045), 0.028)])
    assert raised > 0.05
    over = np.array([shelf.contains((p[0], p[1], shelf.center[2]), margin=-0.01) for p in P])
    assert over.any() and np.all(P[over, 2] - 0.045 >= floor + CLEARANCE_M - 1e-9)  # its bottom clears the shelf
    dense = np.interp(P[:, 1], W[:, 1], W[:, 2])
    assert np.all(P[:, 2] >= dense - 1e-9)  # heights only ever go up
    assert np.all(np.linalg.norm(np.diff(P, axis=0), axis=1) > 0)  # no repeated samples: the path can be timed
