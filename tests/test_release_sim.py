"""Letting go of a door a person's elbow-out arm opened, in MuJoCo (issue 13 / 14).

Two runs that failed their release before the release kept the idle arm clear of the panel
(``lfo_bt.skills.grasping``: ``_panel_keeper``, ``_idle_arm_aside``): the example fridge, with
its person-derived postures, on the fixed stand (scene seed 7: the retreat's turning waist laid
the idle left hand on the door at 70°); and a one-shot model of a person who opened the door to
its stop, on the walking robot in the kitchen's variation (demonstration seed 1957515315, scene
seed 1462635463: at 96° every way out of the arm alone brought the idle arm onto the panel).
Judged from the final world state: the door stays open, no hand touches it, and letting go
moved it less than the release's 5 mm target at the handle."""

from __future__ import annotations

import json
import math

import pytest

from conftest import EXAMPLES

from lfo_bt.decoder import execute
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry

pytestmark = pytest.mark.sim

DOOR, BODY = "fridge-door", "fridge_door"


def _judge(ex, min_deg: float) -> None:
    r = ex.report
    assert ex.result.outcome == "success", ex.result.reason
    assert math.degrees(r["world"]["articulations"][DOOR]["value"]) >= min_deg
    assert not any(BODY in h["contacts"] for h in r["world"]["hands"].values()), r["world"]["hands"]
    rel = r["notes"]["release"]
    assert rel and all(n["moved_m"] < 0.005 for n in rel), rel


def test_the_fixed_stand_fridge_lets_go_without_the_idle_hand_on_the_door():
    backend = get_registry().backend("mujoco")("kitchen", seed=7, randomize=True, mount="fixed", visuals=False)
    try:
        ex = execute(load_task_model(EXAMPLES / "open-fridge.json"), backend, display="quiet")
    finally:
        backend.close()
    _judge(ex, 60.0)


def test_a_door_opened_to_its_stop_is_let_go_on_the_walking_robot(tmp_path):
    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import synthesize

    env = load_environment("kitchen")
    rec = tmp_path / "demo.json"
    rec.write_text(json.dumps(synthesize("open-fridge", env, seed=1957515315).recording))
    doc = encode_demonstration(read_recording(rec, env), env).document
    backend = get_registry().backend("mujoco")("kitchen", seed=1462635463, randomize="kitchen", mount="mobile", visuals=False)
    try:
        ex = execute(doc, backend, display="quiet")
    finally:
        backend.close()
    _judge(ex, 85.0)
