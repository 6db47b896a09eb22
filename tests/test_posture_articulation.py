"""Issue 14: the demonstrated posture matters at doors.

* The posture along a path (:mod:`lfo_bt.motion.ik_posture`): time-mapped, code switches turned
  into smooth turns on the sphere, entered gradually from the arm's shape (fast, no MuJoCo).
* Two demonstrations of the same fridge opening by the synthetic demonstrator, one with the
  elbow held low (swivel 0: straight down) and one with it raised out to the side (swivel
  1.5 rad), encoded, then run in MuJoCo: the robot's elbow is measurably higher in RV-RV
  with the elbow-high demonstration, and both open the door (``sim``).
* The obstacle (``scenes/kitchen/obstacle.py``): a block where the posture-free arm's elbow
  passes; the elbow-high demonstration's run opens the door without touching it, the same
  model with ``--posture-weight 0`` touches it (``sim``).
"""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path

import numpy as np
import pytest

from lfo_bt.model.posture import PostureFrame, PostureSequence, direction_vector
from lfo_bt.motion.ik_posture import RAMP_RAD_PER_SAMPLE, posture_directions, posture_path

CODES = dict(left_upper_arm="place-low", left_forearm="place-low")


def _seq(*pairs: tuple[float, str, str]) -> PostureSequence:
    return PostureSequence(frames=[PostureFrame(t=t, right_upper_arm=u, right_forearm=f, **CODES) for t, u, f in pairs])


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.acos(float(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)))


def test_a_constant_code_is_exactly_its_direction():
    seq = _seq((0.0, "right-low", "forward-middle"), (1.0, "right-low", "forward-middle"))
    d = posture_directions(seq, "right_forearm", [0.0, 0.5, 1.0])
    assert np.allclose(d, direction_vector("forward-middle", 5.0))


def test_a_code_switch_becomes_a_smooth_turn_on_the_great_circle():
    seq = _seq((0.0, "place-low", "forward-middle"), (1.0, "place-low", "forward-high"), (2.0, "place-low", "forward-high"))
    t = np.linspace(0.5, 1.5, 41)
    d = posture_directions(seq, "right_forearm", t, half_window_s=0.3)
    a, b = direction_vector("forward-middle"), direction_vector("forward-high")
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.allclose(d[0], a) and np.allclose(d[-1], b)  # outside the window: the codes themselves
    normal = np.cross(a, b)
    assert np.allclose(d @ normal, 0.0, atol=1e-9)  # on the great circle through both codes
    steps = [_angle(p, q) for p, q in zip(d, d[1:])]
    from_a = [_angle(a, p) for p in d]
    assert all(y >= x - 1e-12 for x, y in zip(from_a, from_a[1:]))  # turns one way, a → b
    assert max(steps) < math.radians(45.0) / 5  # no jump: the 45° switch spread over the window


def test_the_path_is_time_mapped_onto_the_demonstrated_segment():
    seq = _seq((0.0, "place-low", "forward-low"), (1.0, "place-low", "forward-low"), (3.0, "right-low", "forward-high"),
               (4.0, "right-low", "forward-high"))
    path = posture_path(seq, "right", 0.0, 4.0, 8, weight=0.1, half_window_s=0.0)
    assert len(path) == 8 and all(len(p) == 1 and p[0].side == "right" and p[0].weight == 0.1 for p in path)
    # sample i ↔ t = 4 (i + 1) / 8: t = 0.5 … 2.5 still the first codes, t = 3.0 … 4.0 the second
    fore = [np.asarray(p[0].forearm) for p in path]
    assert np.allclose(fore[4], direction_vector("forward-low", 5.0)) and np.allclose(fore[5], direction_vector("forward-high", 5.0))
    tail = posture_path(seq, "right", 0.0, 4.0, 2, weight=0.1, share=(0.5, 1.0), half_window_s=0.0)
    assert np.allclose(tail[0][0].forearm, direction_vector("forward-high", 5.0))  # s = 0.75 → t = 3.0


def test_the_path_enters_the_demonstrated_posture_gradually_from_the_arms_shape():
    seq = _seq((0.0, "right-middle", "forward-high"), (2.0, "right-middle", "forward-high"))
    start = (direction_vector("place-low", 5.0), direction_vector("forward-low"))
    path = posture_path(seq, "right", None, None, 40, weight=0.1, start=start)
    ups = [start[0]] + [np.asarray(p[0].upper_arm) for p in path]
    assert all(_angle(a, b) <= RAMP_RAD_PER_SAMPLE + 1e-9 for a, b in zip(ups, ups[1:]))
    assert np.allclose(ups[-1], direction_vector("right-middle", 5.0))  # it gets there


def test_no_targets_without_a_posture_or_at_weight_zero():
    seq = _seq((0.0, "place-low", "forward-low"))
    assert posture_path(None, "right", None, None, 5, 0.1) == []
    assert posture_path(seq, "right", None, None, 5, 0.0) == []
    assert posture_path(seq, "right", None, None, 0, 0.1) == []


# --- in MuJoCo ---------------------------------------------------------------------------------

SEED = 1000  #: synth seed; the scene seed is SEED + 1, as bench_posture runs them
ELBOW_LOW_RAD, ELBOW_HIGH_RAD = 0.0, 1.5  #: the demonstrator's elbow swivel: straight down / raised out to the side
MIN_ELBOW_GAP_M = 0.05


def encoded_fridge(tmp_path_factory, swivel: float):
    """An open-fridge task model encoded from a synthetic demonstration whose person holds the
    manipulating elbow at ``swivel`` (lfo_bt.synth's ``elbow_swivel_rad``)."""
    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import synthesize

    env = load_environment("kitchen")
    syn = synthesize("open-fridge", env, seed=SEED, elbow_swivel_rad=swivel)
    p = tmp_path_factory.mktemp("elbow") / f"fridge-swivel-{swivel}.json"
    p.write_text(json.dumps(syn.recording))
    return encode_demonstration(read_recording(p, env), env).document, syn.truth["hand"]


def run_measuring_elbow(doc, side: str, scene: str = "kitchen", weight: float = 0.1, obstacle: str | None = None):
    """Run ``doc`` in MuJoCo (fixed stand); returns (execution, the manipulating elbow's
    height in RV-RV [m, world, MuJoCo's body position], the bodies that touched the body
    ``obstacle`` — MuJoCo's contacts, each cycle — with the task each first did)."""
    from lfo_bt.decoder import execute
    from lfo_bt.plugins import get_registry

    backend = get_registry().backend("mujoco")(scene, seed=SEED + 1, randomize=False)
    m, d = backend.model, backend.data
    elbow = m.body(f"{side}_elbow_link").id
    ob = m.body(obstacle).id if obstacle else -1
    z: list[float] = []
    touched: dict[str, str] = {}  # robot body → the task it first touched the obstacle in

    def cycle(ctx) -> None:
        r = ctx.running
        if r is not None and r.name.startswith("RV-RV"):
            z.append(float(d.xpos[elbow][2]))
        if ob >= 0:
            for c in d.contact[: d.ncon]:
                b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
                if ob in (b1, b2):
                    touched.setdefault(m.body(b2 if b1 == ob else b1).name, r.name if r is not None else "between tasks")

    try:
        ex = execute(doc, backend, display="quiet", posture_weight=weight, on_cycle=cycle)
    finally:
        backend.close()
    return ex, z, touched


def _rv_codes(doc, side: str) -> set[str]:
    rv = [t for op in doc.operations for t in op.tasks if t.type == "RV-RV"][0]
    return {f.code(f"{side}_upper_arm").value for f in rv.posture.frames}


@pytest.fixture(scope="module")
def elbow_high(tmp_path_factory):
    """The elbow-high demonstration's task model and the manipulating side (encoded once)."""
    return encoded_fridge(tmp_path_factory, ELBOW_HIGH_RAD)


@pytest.mark.sim
def test_elbow_high_and_elbow_low_demonstrations_give_different_robot_elbows(tmp_path_factory, elbow_high):
    low_doc, side = encoded_fridge(tmp_path_factory, ELBOW_LOW_RAD)
    high_doc, side_h = elbow_high
    assert side == side_h
    assert _rv_codes(low_doc, side) != _rv_codes(high_doc, side)  # the person's arm differs in the models
    low, z_low, _ = run_measuring_elbow(low_doc, side)
    high, z_high, _ = run_measuring_elbow(high_doc, side)
    assert low.result.outcome == "success", low.result.reason
    assert high.result.outcome == "success", high.result.reason
    assert z_low and z_high
    gap = statistics.median(z_high) - statistics.median(z_low)
    assert gap >= MIN_ELBOW_GAP_M, f"elbow in RV-RV: {statistics.median(z_high):.3f} m (high) vs {statistics.median(z_low):.3f} m (low)"


OBSTACLE_SCENE = str(Path(__file__).resolve().parents[1] / "scenes" / "kitchen" / "obstacle.py")


@pytest.mark.sim
def test_the_demonstrated_posture_keeps_the_arm_off_an_obstacle_the_default_arm_hits(elbow_high):
    """scenes/kitchen/obstacle.py: a block where the posture-free arm's elbow passes on the way
    to the fridge handle (placed there by hand, see its docstring).  Following the elbow-high
    demonstration the robot opens the door without touching it; with ``--posture-weight 0``
    the same model's run touches it (MuJoCo's contacts) and fails."""
    from scenes.kitchen.obstacle import OBSTACLE_BODY

    doc, side = elbow_high
    ex, _, touched = run_measuring_elbow(doc, side, scene=OBSTACLE_SCENE, obstacle=OBSTACLE_BODY)
    assert ex.result.outcome == "success", ex.result.reason
    assert not touched, f"with the posture the arm touched the block: {touched}"
    ex0, _, touched0 = run_measuring_elbow(doc, side, scene=OBSTACLE_SCENE, weight=0.0, obstacle=OBSTACLE_BODY)
    assert any(b.startswith(f"{side}_") for b in touched0), f"without the posture the arm did not touch the block ({ex0.result.outcome})"


def test_the_report_says_which_waypoints_could_not_follow_the_posture():
    from types import SimpleNamespace

    from lfo_bt.decoder.posture_watch import PostureWatch

    w = PostureWatch(kinematics=None)
    w.begin("RV-RV 0", SimpleNamespace(posture=None, t_start=None, t_end=None), "right")
    w.end()
    entry = {"what": "turn fridge-door", "waypoints": [16], "of": 39, "why": "waypoint 16: joint right_shoulder_yaw_joint jumps 0.54"}
    r = w.report({"RV-RV 0": True}, {"RV-RV 0": [entry]})
    assert r["RV-RV 0"]["posture_targeted"] and r["RV-RV 0"]["infeasible"] == [entry]
    assert w.report()["RV-RV 0"]["infeasible"] == []


def test_a_waypoint_the_posture_would_flip_yields_and_the_path_stays_on_its_branch():
    """A posture that asks for the other arm branch mid-path (weighted 20×, so it wins): the
    waypoints where following it would jump a joint are solved with it weaker or without it
    (``posture_yielded``), the path before keeps it, and the whole path stays continuous —
    before, the path failed and was planned again without any posture."""
    from lfo_bt.motion.ik import GRASP_POINT_CUP, HandTarget, PostureTarget, WholeBodyIK
    from lfo_bt.motion.kinematics import CONTROLLED_JOINTS, load_kinematics, pose_matrix

    T = pose_matrix([0.0, 0.0, 0.793])
    kin = load_kinematics()
    kin.set_T_world_base(T)
    ik = WholeBodyIK(T, kinematics=kin)
    ik.set_q(np.zeros(len(CONTROLLED_JOINTS)))
    path = [[HandTarget.from_pose("right", pose_matrix([0.30, y, 0.86]), GRASP_POINT_CUP["right"])] for y in np.linspace(-0.25, -0.15, 11)]
    post = [[PostureTarget("right", "place-low", "forward-middle")]] * 5 + [[PostureTarget("right", "right-middle", "left-middle", weight=20.0)]] * 6
    Q, stop = ik.solve_path_prefix(path, post, max_joint_step=0.35)
    assert stop is None and Q.shape == (11, len(CONTROLLED_JOINTS))
    assert np.max(np.abs(np.diff(Q, axis=0))) <= 0.35
    yielded = [i for i, _, _ in ik.posture_yielded]
    assert yielded and min(yielded) >= 5 and all("jumps" in why for _, _, why in ik.posture_yielded)
