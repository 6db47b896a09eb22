"""Noisy perception (``--perception-noise``): the error is seeded, temporally correlated and
biased per episode, touches only what a camera sees (object poses, door and drawer readings),
never what the robot feels; the report is judged on the true state; and the behaviours cope
(they re-estimate on contact and servo on what the hand feels)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import EXAMPLES
from lfo_bt.cli import main
from lfo_bt.decoder import execute
from lfo_bt.decoder.execute import world_report
from lfo_bt.model.environment import Articulation
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.motion.primitives import rotation_about
from lfo_bt.perception import CORRELATION_TIME_S, NoisyPerception, true_world, with_perception_noise
from lfo_bt.skills.estimation import felt_articulation_value
from lfo_bt.testing import FakeBackend

SIGMA = 0.01


def _errors(b: NoisyPerception, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Per step: the cup's position error [m] (3) and the door's and drawer's reading errors."""
    pos, art = [], []
    for _ in range(steps):
        seen, truth = b.step(), b.true_world()
        pos.append(seen.objects["cup"].position - truth.objects["cup"].position)
        art.append([seen.articulations[n].value - truth.articulations[n].value for n in ("fridge-door", "drawer")])
    return np.array(pos), np.array(art)


@pytest.fixture(scope="module")
def fake() -> FakeBackend:
    return FakeBackend("kitchen")


def test_the_error_is_seeded_correlated_and_biased_per_episode(fake):
    b = NoisyPerception(fake, SIGMA, seed=7)
    b.reset(7)
    p1, a1 = _errors(b, 250)  # 2 s at 125 Hz
    b.reset(7)
    p2, a2 = _errors(b, 250)
    assert np.array_equal(p1, p2) and np.array_equal(a1, a2), "the same seed must see the same errors"
    b.reset(8)
    p3, _ = _errors(b, 250)
    assert not np.allclose(p1, p3), "another seed, other errors"
    assert float(np.abs(p1).max()) > 1e-4, "σ = 1 cm perturbs the cup's position"
    # temporally correlated: one control period apart the error changes by a small part of σ
    # (white noise of the same σ would change by ~2.4 σ in 3-D every step)
    dt = 1.0 / fake.control_rate
    steps = np.linalg.norm(np.diff(p1, axis=0), axis=1)
    assert float(np.median(steps)) < 0.2 * SIGMA
    lag1 = np.corrcoef(p1[:-1, 0], p1[1:, 0])[0, 1]
    assert lag1 > 0.95, f"lag-1 autocorrelation {lag1:.3f} (τ = {CORRELATION_TIME_S} s, dt = {dt} s)"


def test_stationary_spread_is_sigma_per_coordinate_and_sigma_over_0_1m_in_angle(fake):
    """Across 300 episodes, the error of one coordinate at a fixed instant has std σ (bias and
    drift each carry half the variance); a door's angle error σ/0.1 m in radians."""
    x, door, drawer, tilt = [], [], [], []
    b = NoisyPerception(fake, SIGMA)
    for seed in range(300):
        seen = b.reset(seed)
        truth = b.true_world()
        x.append(seen.objects["cup"].position[0] - truth.objects["cup"].position[0])
        door.append(seen.articulations["fridge-door"].value - truth.articulations["fridge-door"].value)
        drawer.append(seen.articulations["drawer"].value - truth.articulations["drawer"].value)
        tilt.append(seen.objects["cup"].tilt)
    assert 0.8 * SIGMA < np.std(x) < 1.2 * SIGMA
    assert 0.8 * SIGMA < np.std(drawer) < 1.2 * SIGMA
    assert 0.8 * SIGMA / 0.1 < np.std(door) < 1.2 * SIGMA / 0.1
    assert 0.05 < float(np.median(tilt)) < 0.2, "orientation is perturbed too (σ/0.1 m per axis)"


def test_what_the_robot_feels_is_exact(fake):
    """Joints, palms, hand contacts and forces, the base, object contacts, velocities: untouched."""
    b = NoisyPerception(fake, SIGMA, seed=3)
    b.reset(3)
    b.set_hand("right", "closed")
    seen = b.step(5)
    truth = b.true_world()
    assert seen.joint_positions == truth.joint_positions and seen.joint_velocities == truth.joint_velocities
    assert seen.hands == truth.hands and seen.object_contacts == truth.object_contacts and seen.base == truth.base
    assert all(np.array_equal(seen.palms[s], truth.palms[s]) for s in truth.palms)
    assert all(seen.articulations[n].velocity == a.velocity for n, a in truth.articulations.items())
    assert seen.objects["cup"].position.tolist() != truth.objects["cup"].position.tolist()
    assert with_perception_noise(fake, 0.0) is fake and with_perception_noise(fake, None) is fake


def test_the_report_and_the_eval_judge_the_true_state(fake):
    b = NoisyPerception(fake, SIGMA, seed=1)
    b.reset(1)
    report = world_report(b)
    truth = true_world(b)
    assert np.array_equal(report["objects"]["cup"]["position"], truth.objects["cup"].position)
    assert report["articulations"]["drawer"]["value"] == truth.articulations["drawer"].value
    assert b.world().objects["cup"].position.tolist() != report["objects"]["cup"]["position"].tolist()


def test_felt_articulation_value_inverts_the_joint_geometry():
    door = Articulation(name="d", kind="revolute", joint="j", handle_area="h", axis=(0, 0, -1), anchor=(0.5, -0.1, 0.9), range=(0, 1.7))
    closed = np.array([0.4, -0.45, 1.1])
    for angle in (0.0, 0.3, 1.2):
        p = np.asarray(door.anchor) + rotation_about(door.axis, angle) @ (closed - np.asarray(door.anchor))
        assert felt_articulation_value(door, closed, p) == pytest.approx(angle, abs=1e-9)
    drawer = Articulation(name="w", kind="prismatic", joint="s", handle_area="h", axis=(-1, 0, 0), anchor=(0.3, 0, 0.8), range=(0, 0.2))
    assert felt_articulation_value(drawer, closed, closed + np.array([-0.13, 0.01, 0.02])) == pytest.approx(0.13)


@pytest.mark.parametrize("example", ["open-fridge", "close-drawer"])
def test_the_examples_run_on_the_fake_backend_with_noise(tmp_path, example):
    """The door's reading is 0.1 rad off (the handle 3.5 cm), the drawer's 1 cm: the goal
    checks servo on the value the hand feels (read raw, the fridge runs fail on the fake)."""
    report = tmp_path / "r.json"
    rc = main(["run", str(EXAMPLES / f"{example}.json"), "--backend", "fake", "--seed", "4", "--perception-noise", "0.01",
               "--display", "quiet", "--report", str(report)])
    data = json.loads(report.read_text())
    assert rc == 0, data["reason"]
    assert data["perception_noise_m"] == 0.01


@pytest.mark.parametrize("bad", ["-0.01", "0.5", "nan"])
def test_a_bad_noise_is_refused(bad, capsys):
    rc = main(["run", str(EXAMPLES / "open-drawer.json"), "--backend", "fake", "--perception-noise", bad, "--display", "quiet"])
    assert rc == 2
    assert "--perception-noise" in capsys.readouterr().err


@pytest.mark.sim
def test_a_drawer_opens_in_mujoco_through_one_centimetre_noise():
    """σ = 1 cm on the drawer's reading: the pull is ended by the travel the hand feels, and
    the drawer is judged open on its true travel."""
    from lfo_bt.plugins import get_registry

    backend = get_registry().backend("mujoco")("kitchen", seed=2, randomize=True, mount="fixed")
    noisy = with_perception_noise(backend, SIGMA, seed=2)
    seen = []
    try:
        ex = execute(load_task_model(EXAMPLES / "open-drawer.json"), noisy, display="quiet", max_time=40.0,
                     on_cycle=lambda ctx: seen.append(noisy.world().articulations["drawer"].value - noisy.true_world().articulations["drawer"].value))
    finally:
        noisy.close()
    assert ex.result.outcome == "success", ex.result.reason
    drawer = ex.report["world"]["articulations"]["drawer"]
    assert drawer["fraction_open"] >= 0.8, drawer
    assert max(abs(e) for e in seen) > 0.005, "the drawer's reading was perturbed during the run"
    assert not math.isnan(drawer["value"])


@pytest.mark.sim
def test_the_sponge_is_found_by_touch_and_wiped_through_one_centimetre_noise():
    """σ = 1 cm on the sponge (seed 7: its first reading 1 cm off across the palm).  Planned
    from that reading the palm came down on the sponge's top and knocked it over ("sponge not
    pinched"); found by touch — the thumb on its rear end, the palm on its side — it is
    grasped and the stroke covers the path, judged on the sponge's true state."""
    from lfo_bt.plugins import get_registry

    backend = get_registry().backend("mujoco")("kitchen", seed=7, randomize=True, mount="fixed")
    noisy = with_perception_noise(backend, SIGMA, seed=7)
    try:
        ex = execute(load_task_model(EXAMPLES / "wipe-table.json"), noisy, display="quiet", max_time=90.0)
    finally:
        noisy.close()
    assert ex.result.outcome == "success", ex.result.reason
    notes = ex.report["notes"]
    felt = {(t["what"].split(" for ")[-1], t["part"]) for t in notes["touch"]}
    assert ("sponge's end", "thumb") in felt and any(w == "sponge" for w, _ in felt), notes["touch"]
    assert notes["wipe"]["coverage"] >= 0.8 and notes["wipe"]["force_in_band"] >= 0.8, notes["wipe"]
    sponge = ex.report["world"]["objects"]["sponge"]  # the true state: standing, not knocked over
    assert sponge["tilt_deg"] < 15.0, sponge


@pytest.mark.sim
def test_a_cup_seen_low_is_still_grasped_from_the_side_and_placed():
    """Seed 1 at σ = 1 cm sees the resting cup's centre 7 mm below where it stands: read raw,
    that height passed the 4 cm "flat object" line, the cup was taken from above like the sponge
    and fell over on the shelf.  Its height from the environment model (static geometry) sets
    the grasp: a side grasp at its centre, and the cup ends upright on the shelf."""
    from lfo_bt.plugins import get_registry

    backend = get_registry().backend("mujoco")("kitchen", seed=1, randomize=True, mount="fixed")
    noisy = with_perception_noise(backend, SIGMA, seed=1)
    try:
        seen, truth = noisy.world(), noisy.true_world()
        low_m = truth.objects["cup"].position[2] - seen.objects["cup"].position[2]
        ex = execute(load_task_model(EXAMPLES / "pick-carry-place-cup.json"), noisy, display="quiet", max_time=60.0)
    finally:
        noisy.close()
    assert low_m > 0.004, f"the cup is seen {low_m * 1000:.1f} mm low at the start"
    assert ex.result.outcome == "success", ex.result.reason
    assert "grasp_correction_m" not in ex.report["notes"], "taken from above, as a flat object"
    cup = ex.report["world"]["objects"]["cup"]  # the true state
    area = ex.report["world"]["areas"]["shelf-top"]
    assert all(abs(a - c) <= s / 2 for a, c, s in zip(cup["position"], area["center"], area["size"]))
    w, x, y, z = cup["quaternion"]
    assert math.degrees(math.acos(1 - 2 * (x * x + y * y))) < 15
