"""Forces mean what the README says, in MuJoCo (issue 15): NC-PC presses the cup onto the shelf
with ``--force``, measured within ±30 % against the cup's mass in the MuJoCo model (not the
behaviour's own weight estimate); a door too stiff for its task's force + 40 % fails with a
reason naming the force, and the report gives demonstrated and measured forces per task.
The fake-backend counterparts (both forces, latched and stuck parts, the override raising a
limit) are in task_library/nc_pc, or_rv and op_pr."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import EXAMPLES
from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry
from plugins.mujoco_faults import seize_articulation

pytestmark = pytest.mark.sim

G = 9.81


def backend(seed: int):
    return get_registry().backend("mujoco")("kitchen", seed=seed, randomize=True)


def forces(report: dict) -> dict[str, dict]:
    return {t["type"]: t["force"] for t in report["tasks"] if "force" in t}


def test_place_presses_the_cup_with_the_force_override():
    b = backend(seed=3)
    cup_mass_kg = float(b.model.body_mass[b.model.body(b.environment.object("cup").body).id])
    table: list[float] = []  # the cup's contact force with the shelf while NC-PC runs [N]

    def watch(ctx) -> None:
        if ctx.running is not None and ctx.running.name == "NC-PC":
            table.append(sum(ctx.world().object_contacts["cup"].values()))

    ex = execute(load_task_model(EXAMPLES / "pick-carry-place-cup.json"), b, display="quiet", force=3.5, on_cycle=watch)
    assert ex.result.outcome == "success", ex.result.reason
    # the last 0.3 s of the press, judged from MuJoCo's contact forces and the cup's modelled mass
    press = float(np.median(table[-int(0.3 * b.control_rate):])) - cup_mass_kg * G
    assert abs(press - 3.5) <= 0.3 * 3.5, press
    f = forces(ex.report)
    assert f["NC-PC"]["demonstrated_N"] == 2.0 and f["NC-PC"]["commanded_N"] == 3.5 and f["NC-PC"]["within"]
    assert f["NC-PC"]["measured_N"] == pytest.approx(press, abs=0.35)  # the behaviour's figure agrees
    assert f["PC-NC"]["commanded_N"] == 3.5 and f["PC-NC"]["limit_N"] == pytest.approx(4.9)
    assert f["PC-NC"]["measured_N"] < 1.0 and f["PC-NC"]["within"]  # a free cup needs next to nothing beyond its weight


def test_a_stiff_fridge_hinge_fails_naming_the_force():
    """20 N·m of hinge friction (the kitchen's is 0.2) needs ~20 N at the handle: more than
    OR-RV's 10 N + 40 %.  The pull stops with that reason, safely."""
    b = backend(seed=2)
    seize_articulation(b, "fridge-door", 20.0)
    ex = execute(load_task_model(EXAMPLES / "open-fridge.json"), b, display="quiet")
    assert ex.result.outcome == "failure"
    assert "OR-RV" in ex.result.reason and "the fridge-door needs more than 14 N (limit 10 N + 40 %" in ex.result.reason, ex.result.reason
    assert ex.report["safety"]["max_limit_violation_rad"] < 0.02 and ex.report["safety"]["final_joint_speed_max"] < 0.05
    f = forces(ex.report)
    assert f["OR-RV"]["limit_N"] == 14.0 and f["OR-RV"]["measured_N"] > 14.0 and f["OR-RV"]["within"] is False
    assert f["RV-RV"]["measured_N"] is None and f["RV-RV"]["demonstrated_N"] == 5.0  # never ran
