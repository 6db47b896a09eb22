"""A real video teaches the robot: the five real clips of shared/data/video, encoded end to end.

Perception (MediaPipe Pose + Hands at 15 Hz, CSRT) runs once per clip per session (the
module-scoped ``encoded`` fixture, through the same ``encode`` the CLI runs); the tests judge
what came out against the hand annotations in ``tests/data/video/annotations.json``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, SHARED_DATA
from plugins.video.annotations import annotated_times_s, encode_argv

pytest.importorskip("mediapipe")
cv2 = pytest.importorskip("cv2")

VIDEO = SHARED_DATA / "video"
ANNOTATIONS = json.loads((ROOT / "tests" / "data" / "video" / "annotations.json").read_text())["clips"]
CLIPS = list(ANNOTATIONS)
FPS = 30.0
TOLERANCE_S = 0.3

pytestmark = pytest.mark.skipif(not VIDEO.exists(), reason="shared/data/video is not here")


def _args(clip: str, out: Path, *extra: str) -> list[str]:
    return encode_argv(ANNOTATIONS[clip], VIDEO, out) + list(extra)


def truth_s(clip: str) -> tuple[float, float]:
    return annotated_times_s(ANNOTATIONS[clip], FPS)


@pytest.fixture(scope="module")
def encoded(tmp_path_factory):
    """clip → (EncodeResult, path of the written model); encoded lazily, once each."""
    from lfo_bt.cli import build_parser
    from lfo_bt.cli.encode import encode
    from lfo_bt.model.taskmodel import write_task_model

    cache: dict[str, tuple] = {}
    root = tmp_path_factory.mktemp("video")

    def get(clip: str):
        if clip not in cache:
            out = root / f"{clip}.json"
            args = build_parser().parse_args(_args(clip, out))
            res = encode(args)
            write_task_model(res.encoding.document, out)
            cache[clip] = (res, out)
        return cache[clip]

    return get


@pytest.mark.parametrize("clip", CLIPS)
def test_task_sequence_from_real_perception(encoded, clip):
    res, _ = encoded(clip)
    seq = [t.type for t in res.encoding.document.operations[0].tasks]
    assert seq == ANNOTATIONS[clip]["sequence"]


@pytest.mark.parametrize("clip", CLIPS)
def test_grasp_and_release_within_03_s_of_the_hand_annotation(encoded, clip):
    res, _ = encoded(clip)
    ev = res.encoding.events
    t = ev.hand.t
    g, r = truth_s(clip)
    assert abs(float(t[ev.grasp_frame]) - g) <= TOLERANCE_S, f"grasp at {t[ev.grasp_frame]:.2f} s, annotated {g:.2f} s"
    assert abs(float(t[ev.release_frame]) - r) <= TOLERANCE_S, f"release at {t[ev.release_frame]:.2f} s, annotated {r:.2f} s"


def test_the_objects_colours_tell_a_let_go_from_a_carry(encoded):
    """shelf: CSRT follows the hand that covers the can, and the open hand seen from behind reads
    "open" while it carries the can; the can's colours show it carried (294-318, 408-440) and left
    standing when the hand leaves (872).  Colours that do not stand out (a handle on its door)
    are not used."""
    res, _ = encoded("shelf")
    an = res.reader.analysis(res.source)
    per, ev = an.per, an.contact
    assert an.obj.look is not None and "colours stand out" in an.obj.source
    a = ANNOTATIONS["shelf"]
    # the edges of the release pause, not the mid-air hold 13 s before (what the grip aperture said)
    assert abs(int(per.index[ev.let_go]) - a["let_go"]) / FPS <= 2 * TOLERANCE_S
    assert abs(int(per.index[ev.set_down]) - a["set_down"]) / FPS <= 2 * TOLERANCE_S
    for clip in ("fridge", "drawer"):
        r, _ = encoded(clip)
        assert r.reader.analysis(r.source).obj.look is None


def test_a_clip_that_ends_holding_closes_with_an_inferred_release(encoded):
    res, _ = encoded("wipe")
    doc = res.encoding.document
    assert "release inferred at the last frame" in doc.provenance.notes
    assert res.encoding.events.release_frame == len(res.encoding.events.hand.t) - 1
    for clip in ("pick-place-can", "drawer"):
        assert "release inferred" not in encoded(clip)[0].encoding.document.provenance.notes


def test_hinge_the_video_cannot_measure_is_said_and_left_to_the_scene(encoded):
    res, _ = encoded("fridge")
    doc = res.encoding.document
    assert "cannot tell the hinge radius" in doc.provenance.notes
    arc = next(t for t in doc.operations[0].tasks if t.type == "RV-RV").skill
    env_anchor = np.array([0.5, -0.09])  # the kitchen fridge's hinge (environment.json)
    assert np.linalg.norm(np.asarray(arc.center[:2]) - env_anchor) < 0.05  # snaps to the on-site hinge
    assert arc.hinge_axis[2] < -0.98  # the door opened: positive about −z, as the scene counts


def test_demonstration_gaps_are_gaps_never_zeros(encoded):
    res, _ = encoded("fridge")  # the pose is found in about a quarter of the frames
    demo = res.demo
    an = res.reader.analysis(res.source)
    P = demo.joint_array()
    assert np.all(np.isfinite(P)) and not np.any(np.all(P == 0.0, axis=2))
    lost = ~an.per.pose_found()
    assert lost.sum() > len(lost) / 2
    conf = np.array([f.confidence["ELBOW_RIGHT"] for f in demo.frames])
    assert np.all(conf[lost] == 0.0)  # not seen: confidence 0, whatever was interpolated
    assert np.mean(conf[~lost] > 0.0) > 0.7  # seen (a few seen frames are dropped as tracker jumps)
    assert any("ELBOW_RIGHT" in r and "interpolated" in r for r in demo.repairs)


def test_handedness_is_unmirrored(encoded):
    from plugins.video.perception import mirrored_label_to_side

    assert mirrored_label_to_side("Left") == "right" and mirrored_label_to_side("Right") == "left"
    # the person takes the can with their own right hand (it stands on their right, image left)
    res, _ = encoded("pick-place-can")
    assert res.encoding.events.hand.hand == "right"
    # ... and the robot takes the kitchen's cup, left of its midline, with its left hand, saying so
    assert res.encoding.document.operations[0].tasks[0].skill.hand == "left"
    assert "the person used their right hand" in res.encoding.document.provenance.notes
    assert encoded("fridge")[0].encoding.document.operations[0].tasks[0].skill.hand == "right"  # the handle is on its right


def test_a_posture_given_to_the_other_arm_is_mirrored_into_codes():
    """Each arm takes the other's codes, left and right swapped, as codes: a plain string in
    a model made pydantic warn ("PydanticSerializationUnexpectedValue") on every write."""
    from lfo_bt.encoder.binding import _mirrored_posture
    from lfo_bt.model.posture import Direction, PostureFrame, PostureSequence

    seq = PostureSequence(frames=[PostureFrame(t=0.0, right_upper_arm="right-backward-high", right_forearm="right-forward-high",
                                               left_upper_arm="left-low", left_forearm="place-high")])
    f = _mirrored_posture(seq).frames[0]
    assert (f.left_upper_arm, f.left_forearm, f.right_upper_arm, f.right_forearm) == (
        Direction("left-backward-high"), Direction("left-forward-high"), Direction("right-low"), Direction("place-high"))
    assert all(type(getattr(f, a)) is Direction for a in ("left_upper_arm", "left_forearm", "right_upper_arm", "right_forearm"))


def test_marker_gives_the_table_plane(encoded):
    res, _ = encoded("wipe")
    an = res.reader.analysis(res.source)
    assert an.table is not None and an.table.seen_in >= 0.8 * an.table.looked_in
    depth = float(np.linalg.norm(an.table.origin_c))
    assert 0.5 < depth < 0.9  # the notes' 0.64–0.73 m with these intrinsics
    plane = next(t for t in res.encoding.document.operations[0].tasks if t.type == "PC-PC").skill
    assert plane.axis[2] < -0.9  # wiping presses down into the table


def test_bound_models_validate_and_name_scene_things(encoded):
    from lfo_bt.cli import main

    for clip, target, release in (("pick-place-can", "cup", "shelf-top"), ("drawer", "drawer", "drawer-handle")):
        res, path = encoded(clip)
        assert main(["validate", str(path)]) == 0
        tasks = res.encoding.document.operations[0].tasks
        assert tasks[0].skill.object == target and tasks[-1].skill.location == release


def test_a_set_down_axis_one_camera_cannot_tell_is_the_supports_normal(encoded):
    """pick-place-can's set-down reads 70° off vertical (depth noise over the last few cm): placed
    along it, the cup was pushed sideways and tipped at release; the shelf's normal is used."""
    from lfo_bt.encoder.binding import LEAN_MAX_DEG

    res, _ = encoded("pick-place-can")
    doc = res.encoding.document
    place = next(t for t in doc.operations[0].tasks if t.type == "NC-PC").skill
    assert tuple(place.axis) == (0.0, 0.0, -1.0)
    assert "NC-PC at" in doc.provenance.notes and "the support's normal (down) is used" in doc.provenance.notes
    lift = next(t for t in doc.operations[0].tasks if t.type == "PC-NC").skill
    lean = np.degrees(np.arccos(np.clip(lift.axis[2], -1, 1)))
    assert 0.0 < lean <= LEAN_MAX_DEG  # a lift-off the video can tell is kept as measured
    arts = encoded("drawer")[0].encoding.document
    assert "support's normal" not in arts.provenance.notes  # an articulation's axes are its own


def test_bound_geometry_is_what_the_kitchen_can_host(encoded):
    """What the binding changed of the person's geometry, each change said in the notes: the
    carry without the camera's jitter, ending over the destination's middle and not dipping
    onto it; the wipe on the level wipe-area; no posture invented over a skeleton gap."""
    from lfo_bt.scene import load_environment

    env = load_environment("kitchen")
    shelf = env.area("shelf-top")
    for clip in ("pick-place-can", "shelf"):
        doc = encoded(clip)[0].encoding.document
        tasks = doc.operations[0].tasks
        W = np.asarray(next(t for t in tasks if t.type == "NC-NC").skill.waypoints)
        assert np.allclose(W[-1, :2], shelf.center[:2], atol=1e-6)  # the set-down is straight down onto the middle
        over = np.all(np.abs(W[1:-1, :2] - np.asarray(shelf.center[:2])) <= np.asarray(shelf.size[:2]) / 2, axis=1)
        assert np.all(W[1:-1, 2][over] >= W[-1, 2] - 1e-9)
        assert len(W) <= 12  # of 11 (pick-place-can) and 34 (shelf) hand-path samples every 5 cm
        assert "thinned" in doc.provenance.notes and "turned" in doc.provenance.notes
    shelf_grasp = encoded("shelf")[0].encoding.document.operations[0].tasks[0]
    assert shelf_grasp.posture is None or not shelf_grasp.posture.frames  # the arm was never seen while it reached
    wipe = encoded("wipe")[0].encoding.document
    stroke = next(t for t in wipe.operations[0].tasks if t.type == "PC-PC").skill
    assert tuple(stroke.axis) == (0.0, 0.0, -1.0) and abs(stroke.plane_axes[0][2]) < 1e-9 and abs(stroke.plane_axes[1][2]) < 1e-9
    area = env.area("wipe-area")
    o, u, v = (np.asarray(x, float) for x in (stroke.origin, *stroke.plane_axes))
    P = np.array([o + a * u + b * v for a, b in stroke.trajectory])
    sponge = env.object("sponge")
    room = (np.asarray(area.size[:2]) - np.asarray(sponge.size[:2])) / 2  # the sponge's centre: the sponge stays on the area
    assert np.all(np.abs(P[:, :2] - np.asarray(area.center[:2])) <= room + 1e-6)
    assert "laid on the level surface" in wipe.provenance.notes and "less the sponge's own" in wipe.provenance.notes


def test_a_carry_clears_the_scenes_furniture_beside_its_path(encoded):
    """The wipe's carry swings the eraser left and right as the person did over their empty
    table; in the kitchen the shelf stands there.  Wherever the sponge, with the hand round it,
    would pass over the shelf's footprint, it is lifted to clear the shelf's board; the carry's
    posture, seen 1.6 s before the carry's end, is not kept.  The cup's carries onto the shelf
    (their destination) are not lifted."""
    from lfo_bt.encoder.binding import CARRY_CLEARANCE_M, CARRY_HAND_REACH_M
    from lfo_bt.scene import load_environment

    env = load_environment("kitchen")
    shelf, sponge = env.area("shelf-top"), env.object("sponge")
    lo = np.asarray(shelf.center[:2]) - np.asarray(shelf.size[:2]) / 2
    hi = np.asarray(shelf.center[:2]) + np.asarray(shelf.size[:2]) / 2
    board = shelf.center[2] - shelf.size[2] / 2
    doc = encoded("wipe")[0].encoding.document
    carry = next(t for t in doc.operations[0].tasks if t.type == "NC-NC")
    W = np.asarray(carry.skill.waypoints)
    P = np.vstack([a + (b - a) * k / 20 for a, b in zip(W[:-1], W[1:]) for k in range(21)])  # along the segments too
    gap = np.linalg.norm(np.maximum(np.maximum(lo - P[:, :2], P[:, :2] - hi), 0.0), axis=1)
    near = gap < np.hypot(*sponge.size[:2]) / 2 + CARRY_HAND_REACH_M - 0.005
    assert near.any(), "the person's carry passes beside the shelf"
    assert np.all(P[near, 2] - sponge.size[2] / 2 >= board + CARRY_CLEARANCE_M - 0.005)
    assert W[-1, 2] - sponge.size[2] / 2 - (env.area("wipe-area").center[2] - env.area("wipe-area").size[2] / 2) < 0.12  # the set-down reaches the table
    assert "lifted over the scene's raised supports" in doc.provenance.notes
    assert carry.posture is None or not carry.posture.frames
    assert "NC-NC" in doc.provenance.notes and "none within 0.5 s of the task's end" in doc.provenance.notes
    # so is the grasp's, seen 2.3 s before its end (its arm shape put the elbow on the shelf's
    # board in the stroke); a grasp seen to within 0.5 s of its end (pick-place-can) and a
    # handle's grasp (fridge, drawer: reached with the arm shape shown on the handle) keep theirs
    grasp = doc.operations[0].tasks[0]
    assert grasp.type == "grasp" and (grasp.posture is None or not grasp.posture.frames)
    for clip in ("pick-place-can", "fridge", "drawer"):
        assert encoded(clip)[0].encoding.document.operations[0].tasks[0].posture.frames
    for clip in ("pick-place-can", "shelf"):
        assert "lifted over" not in encoded(clip)[0].encoding.document.provenance.notes


def test_a_late_seen_posture_is_dropped_from_carries_and_free_grasps_only():
    """A grasp the next task lifts (PC-NC) or a carry whose arm was last seen more than
    POSTURE_END_GAP_S before its end has no posture; a handle's grasp (followed by OR-RV) seen
    as late keeps the frames that saw the arm."""
    from lfo_bt.encoder.binding import POSTURE_END_GAP_S, seen_postures
    from lfo_bt.model.taskmodel import load_task_model

    examples = ROOT / "task_library" / "examples"
    cup = load_task_model(examples / "pick-carry-place-cup.json")
    fridge = load_task_model(examples / "open-fridge.json")
    for doc in (cup, fridge):
        grasp = doc.operations[0].tasks[0]
        first = grasp.posture.frames[0].t
        assert grasp.t_end - first > POSTURE_END_GAP_S  # only the first frame seen: late
        notes = seen_postures(doc, np.array([first]))
        kept = doc.operations[0].tasks[0].posture.frames
        if doc is cup:
            assert not kept and any("grasp" in n and "no posture" in n for n in notes)
        else:
            assert [f.t for f in kept] == [first]


def test_overlay_video_has_every_processed_frame(encoded, tmp_path):
    from lfo_bt.cli.encode import write_overlay

    res, _ = encoded("pick-place-can")
    out = tmp_path / "overlay.mp4"
    write_overlay(res, out)
    cap = cv2.VideoCapture(str(out))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    ok, img = cap.read()
    cap.release()
    assert ok and n == res.reader.analysis(res.source).per.n
    assert img.shape[1] == 640 - 640 % 2


# --- bad input: exit 2, a message naming the file, nothing written -----------------------------------


def _cli(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lfo_bt", *argv], capture_output=True, text=True, timeout=300)


def test_an_unbound_noun_is_refused_listing_the_scene(tmp_path):
    out = tmp_path / "m.json"
    p = _cli("encode", str(VIDEO / "pick-place-can.mp4"), "-o", str(out), "--scene", "kitchen",
             "--instruction", "Pick up the spam can and put it on the tray.", "--bind", "spam=cup")
    assert p.returncode == 2 and not out.exists()
    assert "'tray'" in p.stderr and "objects: cup, sponge, fridge-door, drawer" in p.stderr and "shelf-top" in p.stderr
    p = _cli("encode", str(VIDEO / "pick-place-can.mp4"), "-o", str(out), "--scene", "kitchen",
             "--instruction", "Pick up the can.", "--bind", "can=teapot")
    assert p.returncode == 2 and "no 'teapot'" in p.stderr and not out.exists()


def test_no_known_verb_is_refused_before_perception(tmp_path):
    out = tmp_path / "m.json"
    p = _cli("encode", str(VIDEO / "pick-place-can.mp4"), "-o", str(out), "--scene", "kitchen",
             "--instruction", "Juggle the can.", "--bind", "can=cup")
    assert p.returncode == 2 and "'juggle' is unknown" in p.stderr and "pick-place-can.mp4" in p.stderr
    assert not out.exists()


def test_unreadable_and_empty_videos(tmp_path):
    bad = tmp_path / "bad.mp4"
    bad.write_text("not a video")
    empty = tmp_path / "empty.webm"
    empty.write_bytes(b"")
    for f in (bad, empty):
        out = tmp_path / "m.json"
        p = _cli("encode", str(f), "-o", str(out), "--scene", "kitchen", "--instruction", "Pick up the cup.")
        assert p.returncode == 2, p.stderr
        assert str(f) in p.stderr and ("unreadable video" in p.stderr or "empty video" in p.stderr)
        assert "Traceback" not in p.stderr and not out.exists()


def _write_clip(path: Path, frames: list[np.ndarray], fps: float = 30.0) -> None:
    h, w = frames[0].shape[:2]
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
    for f in frames:
        vw.write(f)
    vw.release()


def test_no_person_in_the_video(tmp_path):
    rng = np.random.default_rng(0)
    frames = [np.full((240, 320, 3), 200, np.uint8) + rng.integers(0, 5, (240, 320, 3), dtype=np.uint8)
              for _ in range(20)]
    clip = tmp_path / "empty-room.mp4"
    _write_clip(clip, frames)
    out = tmp_path / "m.json"
    p = _cli("encode", str(clip), "-o", str(out), "--scene", "kitchen", "--instruction", "Pick up the cup.")
    assert p.returncode == 2 and "no person found" in p.stderr and str(clip) in p.stderr and not out.exists()


def test_the_hand_never_closes_on_anything(tmp_path):
    """The first 1.3 s of pick-place-can: the person holds the open hand out, nothing is taken."""
    cap = cv2.VideoCapture(str(VIDEO / "pick-place-can.mp4"))
    frames = []
    while len(frames) < 40:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f)
    cap.release()
    clip = tmp_path / "reach-only.mp4"
    _write_clip(clip, frames)
    out = tmp_path / "m.json"
    p = _cli("encode", str(clip), "-o", str(out), "--scene", "kitchen", "--instruction",
             "Pick up the spam can and put it on the tray.", "--bind", "spam=cup", "--bind", "tray=shelf-top")
    assert p.returncode == 2, p.stderr[-1500:]
    assert "never closes on anything" in p.stderr and str(clip) in p.stderr and not out.exists()


# --- the bound models run in the kitchen ---------------------------------------------------------------


# The bound models of the drawer, pick-place-can and the fridge run here on seed 1 (the shortest
# runs); ``python benchmarks/bench_video.py --sim`` runs all five on seeds 1–5 (the wipe's run, 5/5
# there, takes 15–31 s per seed on a loaded machine: over this suite's budget, so not here).
@pytest.mark.sim
@pytest.mark.parametrize("clip", ["drawer", "pick-place-can", "fridge"])
def test_bound_model_runs_in_the_kitchen(encoded, clip, tmp_path):
    _, model = encoded(clip)
    report = tmp_path / "report.json"
    p = _cli("run", str(model), "--randomize", "--seed", "1", "--report", str(report), "--display", "lines")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-1000:]
    r = json.loads(report.read_text())
    assert r["outcome"] == "success"
    if clip == "pick-place-can":
        cup = r["world"]["objects"]["cup"]["position"]
        area = r["world"]["areas"]["shelf-top"]
        assert all(abs(a - c) <= s / 2 for a, c, s in zip(cup, area["center"], area["size"]))
    elif clip == "drawer":
        assert r["world"]["articulations"]["drawer"]["value"] > 0.05
    else:  # the door swung past the 60° the fridge's RV-RV asks, and the hand let go of it
        assert r["world"]["articulations"]["fridge-door"]["value"] > np.radians(60)
        assert not r["world"]["hands"]["right"]["contacts"]
