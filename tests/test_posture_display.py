"""The demonstrated and the executed posture side by side (issue 14 item 3): the tree's lines,
the live tree's final frame, and ``lfo-bt show --report`` — one fake-backend run of the
example cup, every figure checked against the run's own ``report.posture``."""

from __future__ import annotations

import io
import json
import re
from types import SimpleNamespace

import pytest

from lfo_bt.cli import main
from lfo_bt.decoder import execute
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.decoder.display import render_snapshot
from lfo_bt.model.posture import Direction
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry

from conftest import EXAMPLES

MODEL = EXAMPLES / "pick-carry-place-cup.json"
LIVE = re.compile(r"posture upper (\S+) / (\S+) ([✓✗]), fore (\S+) / (\S+) ([✓✗])")


def _long(short: str) -> str:
    return short.replace("fwd", "forward").replace("back", "backward")


@pytest.fixture(scope="module")
def run():
    doc = load_task_model(MODEL)
    seen: list[tuple[object, str]] = []  # (running task, its live annotation), every 50th cycle

    def on_cycle(ctx):
        task = ctx.posture_watch.current_task
        if task is not None and len(seen) < 400 and int(round(ctx.time() / ctx.dt)) % 50 == 0:
            seen.append((task, ctx.posture_watch.annotation(SimpleNamespace(task=task))))

    targets: list = []  # every posture target the IK was given (tests/test_posture_retarget.py)
    plan = DecoderContext.plan

    def spy(self, side, poses, p_palm_tool, postures=(), *a, **kw):
        for p in postures:
            targets.extend(p if isinstance(p, (list, tuple)) else [p])
        return plan(self, side, poses, p_palm_tool, postures, *a, **kw)

    out = io.StringIO()
    backend = get_registry().backend("fake")("kitchen", seed=3, randomize=True)
    DecoderContext.plan = spy
    try:
        ex = execute(doc, backend, display="lines", stream=out, on_cycle=on_cycle)
    finally:
        DecoderContext.plan = plan
    ex.posture_targets_given = targets
    return ex, out.getvalue(), seen


def test_the_running_task_shows_demonstrated_and_robot_codes(run):
    ex, _, seen = run
    assert ex.result.outcome == "success"
    assert len(seen) > 20
    for task, note in seen:
        m = LIVE.fullmatch(note or "")
        assert m, note
        demo_u, robot_u, mark_u, demo_f, robot_f, mark_f = m.groups()
        side = "left"  # the example cup is carried in the left hand: its codes, not the right arm's
        assert _long(demo_u) in {f.code(f"{side}_upper_arm").value for f in task.posture.frames}
        assert _long(demo_f) in {f.code(f"{side}_forearm").value for f in task.posture.frames}
        assert {_long(robot_u), _long(robot_f)} <= {d.value for d in Direction}
        assert (mark_u == "✓") == (demo_u == robot_u) and (mark_f == "✓") == (demo_f == robot_f)
    # the robot's code changes as the arm moves (it is read, not copied from the model)
    assert len({n for _, n in seen}) > 3


def test_a_left_handed_demonstration_drives_the_robots_left_arm(run):
    """Item 2: the example cup is carried in the left hand; every posture target the IK got is
    for the robot's left arm, with the demonstrated left arm's codes (not the right's)."""
    ex, _, _ = run
    doc = load_task_model(MODEL)
    pairs = {side: {(f.code(f"{side}_upper_arm").value, f.code(f"{side}_forearm").value)
                    for op in doc.operations for t in op.tasks if t.posture for f in t.posture.frames} for side in ("left", "right")}
    assert doc.operations[0].tasks[0].skill.hand == "left" and pairs["left"] - pairs["right"]
    coded = [p for p in ex.posture_targets_given if isinstance(p.upper_arm, Direction)]
    assert coded, "the carry's posture target (codes at its end) was never given to the IK"
    assert {p.side for p in ex.posture_targets_given} == {"left"}
    assert {(p.upper_arm.value, p.forearm.value) for p in coded} <= pairs["left"]
    assert {e["side"] for e in ex.report["posture"].values()} == {"left"}


def test_lines_print_each_tasks_agreement_once_at_its_end(run):
    ex, text, _ = run
    posture = ex.report["posture"]
    assert set(posture) == {"grasp", "PC-NC", "NC-NC", "NC-PC", "release"}
    for label, entry in posture.items():
        assert entry["side"] == "left" and (entry["operation"], entry["task"]) == (0, ["grasp", "PC-NC", "NC-NC", "NC-PC", "release"].index(label))
        up, fo = entry["upper_arm"], entry["forearm"]
        want = (f"{label}: posture upper {100 * up['agreement']:.0f} % agree (median {up['median_angle_deg']:.0f}°, "
                f"end {'✓' if up['end_match'] else '✗'}), fore {100 * fo['agreement']:.0f} % ({fo['median_angle_deg']:.0f}°, "
                f"end {'✓' if fo['end_match'] else '✗'})")
        assert sum(line.strip() == want for line in text.splitlines()) == 1, (want, text)
    # the live tree's last frame carries the same figures beside each task's node
    frame = io.StringIO()
    from rich.console import Console
    Console(file=frame, width=300).print(render_snapshot(ex.monitor.snapshot(fresh=True)))
    rows = frame.getvalue().splitlines()
    for label, entry in posture.items():
        k = next(i for i, r in enumerate(rows) if re.search(rf"--> {re.escape(label)} \[", r))
        assert rows[k + 1].strip().startswith(f"posture upper {100 * entry['upper_arm']['agreement']:.0f} % agree"), rows[k:k + 2]


def test_show_with_the_report_prints_both_codes_per_task(run, tmp_path, capsys):
    ex, _, _ = run
    rep = tmp_path / "r.json"
    rep.write_text(json.dumps(ex.report, default=str))
    assert main(["show", str(MODEL), "--report", str(rep)]) == 0
    out = capsys.readouterr().out
    assert out.count("posture in the run (left arm; demonstrated / robot at the end") == 5
    untargeted = sum(not e["posture_targeted"] for e in ex.report["posture"].values())
    assert out.count("; not an IK target in this task)") == untargeted
    grasp = ex.report["posture"]["grasp"]["forearm"]
    assert (f"forearm {100 * grasp['agreement']:.0f} % agree, median {grasp['median_angle_deg']:.0f}°, "
            f"end {grasp['demonstrated_end']} / {grasp['executed_end']}") in out
    assert main(["show", str(MODEL)]) == 0  # without a report, as before
    assert "posture in the run" not in capsys.readouterr().out


def test_show_refuses_a_bad_report_naming_file_and_place(run, tmp_path, capsys):
    ex, _, _ = run
    cases = {
        "broken.json": ('{"posture": ', "not valid JSON"),
        "agreement.json": (json.dumps({**ex.report, "posture": {**ex.report["posture"], "grasp": {**ex.report["posture"]["grasp"], "upper_arm": {"agreement": "most", "median_angle_deg": 3}}}}, default=str),
                           "posture['grasp'].upper_arm.agreement: must be a number in 0..1"),
        "other.json": (json.dumps({**ex.report, "tasks": [{"type": "grasp"}, {"type": "release"}]}, default=str), "tasks: a run of a model with tasks grasp, release"),
        "no-posture.json": (json.dumps({"outcome": "success"}), "posture: missing"),
    }
    for name, (text, message) in cases.items():
        f = tmp_path / name
        f.write_text(text)
        assert main(["show", str(MODEL), "--report", str(f)]) == 2
        err = capsys.readouterr()
        assert f"{f}: " in err.err and message in err.err, err.err
        assert "Traceback" not in err.err and "posture in the run" not in err.out


def test_two_operations_grasps_are_two_report_entries():
    """Two operations each have a node "grasp": the report keeps both ("grasp", "grasp #2"),
    each with its place in the model; a task run again replaces its own entry."""
    from lfo_bt.decoder.posture_watch import PostureWatch

    a, b = SimpleNamespace(posture=None), SimpleNamespace(posture=None)
    watch = PostureWatch(kinematics=None)
    watch.index_tasks(SimpleNamespace(operations=[SimpleNamespace(tasks=[a]), SimpleNamespace(tasks=[b])]))
    for task in (a, b, b):
        watch.begin("grasp", task, "right")
        watch.end()
    rep = watch.report()
    assert list(rep) == ["grasp", "grasp #2"]
    assert [(e["operation"], e["task"]) for e in rep.values()] == [(0, 0), (1, 0)]
