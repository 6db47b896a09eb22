"""``lfo-bt eval`` (issue 10): the distributed engine gives the results a sequential run gives,
survives a dead worker and a killed driver, and refuses bad arguments with exit 2."""

from __future__ import annotations

import math

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from lfo_bt.cli import main
from lfo_bt.eval import EvalConfig, derive_seed, evaluate, infer_criterion, judge, plan, wilson
from lfo_bt.eval.criteria import criterion_for_model
from lfo_bt.eval.stats import failure_histogram, failure_key, group_stats, trial_displacement_mm
from lfo_bt.eval.worker import world_summary
from lfo_bt.eval.core import load_environment
from lfo_bt.model.taskmodel import load_task_model

from conftest import EXAMPLES

DRAWER, CUP = str(EXAMPLES / "open-drawer.json"), str(EXAMPLES / "pick-carry-place-cup.json")


# --- pure parts -----------------------------------------------------------------------------


def test_wilson_matches_published_values():
    lo, hi = wilson(8, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.4902, 0.9433)
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and round(hi, 4) == 0.2775
    lo, hi = wilson(15, 15)
    assert hi == 1.0 and 0.79 < lo < 0.80  # 15/15 is not "100 ± 0 %"
    # the interval holds the rate exactly (10/10 and 0/3 used to fall outside by 1e-16,
    # and the success-rate plot's whiskers came out negative)
    assert all(wilson(k, n)[0] <= k / n <= wilson(k, n)[1] for n in range(1, 61) for k in range(n + 1))


def test_seeds_are_derived_deterministically_and_differ_per_trial():
    a = [derive_seed(7, "open-fridge", d, t, 2) for d in range(5) for t in range(4)]
    assert a == [derive_seed(7, "open-fridge", d, t, 2) for d in range(5) for t in range(4)]
    assert len(set(a)) == len(a)
    assert derive_seed(7, "open-fridge", 0, 0, 2) != derive_seed(8, "open-fridge", 0, 0, 2)
    assert derive_seed(7, "open-fridge", 0, 0, 1) != derive_seed(7, "open-fridge", 0, 0, 2)  # demo vs scene stream
    p1 = plan(EvalConfig(operations=["open-fridge", "wipe-table"], demos=3, trials=2, seed=5))
    p2 = plan(EvalConfig(operations=["wipe-table", "open-fridge"], demos=3, trials=2, seed=5))
    seeds = lambda p: {d.id: d.demo_seed for d in p.demos}  # noqa: E731
    assert seeds(p1) == seeds(p2)  # a trial's seeds depend on its place, not on the order of the command line


def test_demo_seeds_follow_the_issues_protocol_synth_s_run_on_s_plus_1():
    from lfo_bt.eval.specs import one_shot_trials, parse_seed_list

    assert parse_seed_list("1000-1002,7,1001") == [1000, 1001, 1002, 7]
    p = plan(EvalConfig(operations=["open-fridge"], demo_seeds=parse_seed_list("1000-1002"), trials=2))
    assert [d.demo_seed for d in p.demos] == [1000, 1001, 1002]
    assert p.config.demos == 3 and p.run_config["demo_seeds"] == [1000, 1001, 1002]
    scenes = [s.scene_seed for d in p.demos for s in one_shot_trials(d, "", "", {}, 2, 0, 60.0)]
    assert scenes == [1001, 1002, 1002, 1003, 1003, 1004]
    assert len(p.order) == 6


def test_criteria_read_from_the_examples_are_the_benchmark_cases():
    kinds = {a.name: a.kind for a in load_environment("kitchen").articulations}
    expected = {
        "pick-carry-place-cup": {"kind": "placed", "object": "cup", "area": "shelf-top"},
        "open-fridge": {"kind": "door", "articulation": "fridge-door", "goal": "open", "min_deg": 54.0},  # shown 60°
        "close-fridge": {"kind": "door", "articulation": "fridge-door", "goal": "closed"},
        "open-drawer": {"kind": "drawer", "articulation": "drawer", "goal": "open"},
        "close-drawer": {"kind": "drawer", "articulation": "drawer", "goal": "closed"},
        "wipe-table": {"kind": "wipe", "object": "sponge"},
    }
    for name, crit in expected.items():
        assert criterion_for_model(load_task_model(EXAMPLES / f"{name}.json"), kinds) == crit, name
    # a door counts as open at 60°, or at 90 % of a smaller demonstrated sweep (RV-RV's rule)
    door = ["grasp", "OR-RV", "RV-RV", "release"]
    assert "min_deg" not in infer_criterion(door, "fridge-door", None, kinds, math.radians(100))
    shy = infer_criterion(door, "fridge-door", None, kinds, math.radians(40))
    at = {"articulations": {"fridge-door": {"value": math.radians(37)}}}
    assert shy["min_deg"] == 36.0 and judge(shy, at, {}).met
    assert not judge(infer_criterion(door, "fridge-door", None, kinds, math.radians(100)), at, {}).met
    world = {"objects": {"cup": {"position": [0.3, 0.3, 0.95], "tilt_deg": 3.0}}, "areas": {"shelf-top": {"center": [0.3, 0.3, 0.95], "size": [0.2, 0.2, 0.1]}},
             "hands": {"left": {"contacts": []}, "right": {"contacts": []}}, "articulations": {}}
    placed = infer_criterion(["grasp", "PC-NC", "NC-NC", "NC-PC", "release"], "cup", "shelf-top", kinds)
    assert judge(placed, world, {}).met
    world["hands"]["left"]["contacts"] = ["cup"]
    v = judge(placed, world, {})
    assert not v.met and v.failed == "cup still in hand"
    world["objects"]["cup"]["position"] = [0.3, 0.5, 0.95]
    assert judge(placed, world, {}).failed == "cup not in shelf-top"


def test_failure_reasons_group_by_node_and_reason_without_numbers():
    recs = [{"outcome": "failure", "group": "open-fridge", "failing_node": "RV-RV", "reason": f"door {d}°/68°"} for d in (41, 12.5)]
    recs.append({"outcome": "failure", "group": "open-drawer", "failing_node": "grasp", "reason": "no handle"})
    recs.append({"outcome": "success", "group": "open-drawer", "failing_node": "", "reason": ""})
    assert failure_key(recs[0]) == ("RV-RV", "door #°/#°")
    hist = failure_histogram(recs)
    assert [(h.node, h.count, h.groups) for h in hist] == [("RV-RV", 2, {"open-fridge": 2}), ("grasp", 1, {"open-drawer": 1})]


def test_grasp_and_release_displacement_per_group_from_the_reports_notes():
    def rec(grasp_m, release):
        notes = {"grasp": [{"object": "cup", "moved": grasp_m, "unit": "m", "moved_m": grasp_m}],
                 "release": [{"object": "fridge-door", "moved": a, "unit": "rad", "moved_m": m} for a, m in release]}
        return {"outcome": "success", "group": "g", "notes": notes, "timing": {}}

    recs = [rec(0.002, [(0.01, 0.0035)]), rec(0.004, [(0.02, 0.007), (0.001, 0.0004)]), rec(0.012, [])]
    assert trial_displacement_mm(recs[1], "release") == pytest.approx(7.0)  # a trial's largest
    assert trial_displacement_mm(recs[2], "release") is None and trial_displacement_mm({"notes": {}}, "grasp") is None
    g = group_stats("g", recs).as_dict()
    assert (g["grasp_mm_median"], g["grasp_mm_max"]) == pytest.approx((4.0, 12.0))
    assert (g["release_mm_median"], g["release_mm_max"]) == pytest.approx((5.25, 7.0))
    assert group_stats("g", [{"outcome": "failure", "timing": {}}]).as_dict()["release_mm_max"] is None


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["eval", DRAWER, "--trials", "0"], "--trials"),
        (["eval", DRAWER, "--workers", "0"], "--workers"),
        (["eval", "--one-shot", "make-tea"], "make-tea"),
        (["eval", DRAWER, "--demos", "2"], "--demos"),
        (["eval", DRAWER, "--one-shot", "open-fridge"], "not both"),
        (["eval"], "not both and not neither"),
        (["eval", DRAWER, "--address", "localhost:10001"], "ray://HOST:PORT"),
        (["eval", DRAWER, "--scene", "garage"], "garage"),
        (["eval", DRAWER, "--backend", "gazebo"], "gazebo"),
        (["eval", "no-such-model.json"], "no-such-model.json"),
        (["eval", DRAWER, "--trials", "x"], "invalid int"),
        (["eval", DRAWER, "--perception-noise", "0.5"], "--perception-noise"),
        (["eval", DRAWER, "--demo-seeds", "1-3"], "--demo-seeds"),
        (["eval", "--one-shot", "open-fridge", "--demo-seeds", "9-3"], "A ≤ B"),
        (["eval", "--one-shot", "open-fridge", "--demo-seeds", "x"], "not a seed"),
        (["eval", "--one-shot", "open-fridge", "--demo-seeds", "1-3", "--demos", "2"], "not both"),
    ],
)
def test_bad_arguments_exit_2_and_write_nothing(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    try:
        rc = main([*argv, "--out", str(out)])
    except SystemExit as exc:  # argparse's own usage errors
        rc = exc.code
    assert rc == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_bad_model_and_unresumable_folder_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema_version": "1.0", "operations": [{"tasks": [{"type": "grasp", "skill": {"object": "cup", "hand": "middle", "location": "table-top"}}]}]}))
    assert main(["eval", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "bad.json: operations[0].tasks[0]" in capsys.readouterr().err
    (tmp_path / "o").mkdir()
    assert main(["eval", DRAWER, "--resume", "--out", str(tmp_path / "o")]) == 2
    assert "nothing to resume" in capsys.readouterr().err
    (tmp_path / "o" / "run.json").write_text(json.dumps({"mode": "models", "seed": 99}))
    assert main(["eval", DRAWER, "--out", str(tmp_path / "o")]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["eval", DRAWER, "--resume", "--out", str(tmp_path / "o")]) == 2
    assert "seed was 99, now 0" in capsys.readouterr().err


# --- on the engine ----------------------------------------------------------------------------


def _fresh(records: list[dict]) -> dict[str, tuple]:
    """Each trial's seeds run exactly as ``lfo-bt run MODEL --randomize --seed S`` runs them: a
    freshly built backend per run, the model loaded from its file."""
    from lfo_bt.decoder import execute
    from lfo_bt.plugins import get_registry

    factory = get_registry().backend("mujoco")
    out = {}
    for r in records:
        backend = factory(r["scene"], seed=r["scene_seed"], randomize=True)
        try:
            ex = execute(load_task_model(r["model"]), backend, display="quiet", max_time=r["max_time_s"])
        finally:
            backend.close()
        world = world_summary(ex.report["world"])
        v = judge(r["criterion"], world, ex.report.get("notes", {}))
        out[r["id"]] = (ex.result.outcome == "success" and v.met, ex.result.outcome, ex.result.reason, world)
    return out


def _comparable(rec: dict) -> dict:
    """A trial record without what legitimately differs between runs (timing, which worker)."""
    return {k: v for k, v in rec.items() if k not in ("timing", "worker", "dispatch_wall_s")}


@pytest.fixture(scope="module")
def four_trials(tmp_path_factory):
    """A 4-trial evaluation on the local engine (2 workers); the same trials run one after
    another in this process; and their seeds run as ``lfo-bt run`` runs them."""
    from lfo_bt.eval.worker import TrialRunner

    cfg = EvalConfig(models=[DRAWER, CUP], trials=2, seed=11, workers=2, out=str(tmp_path_factory.mktemp("eval") / "out"))
    res = evaluate(cfg, quiet=True)
    runner = TrialRunner()
    sequential = {s.id: _comparable(runner.run_trial(s)) for s in plan(cfg).trials}
    return res, sequential, _fresh(res.records)


@pytest.mark.sim
def test_local_engine_gives_the_sequential_outcomes(four_trials):
    res, sequential, fresh = four_trials
    assert len(res.records) == 4 and len({r["scene_seed"] for r in res.records}) == 4
    assert len({r["worker"] for r in res.records}) == 2  # both workers took trials
    # trial by trial: outcome, reason, verdict and the final world, to the last reported digit
    assert {r["id"]: _comparable(r) | {"attempts": 1, "retried": None} for r in res.records} == {
        k: v | {"attempts": 1, "retried": None} for k, v in sequential.items()}
    for r in res.records:  # and what a user of ``lfo-bt run`` sees with the same seed
        ok, outcome, reason, world = fresh[r["id"]]
        assert (r["outcome"] == "success", r["run_outcome"], r["run_reason"]) == (ok, outcome, reason), r["id"]
        for name, o in world["objects"].items():
            assert max(abs(a - b) for a, b in zip(o["position"], r["world"]["objects"][name]["position"])) < 2e-3, (r["id"], name)
        for name, a in world["articulations"].items():
            assert abs(a["value"] - r["world"]["articulations"][name]["value"]) < 2e-3, (r["id"], name)
    lines = (res.out / "trials.jsonl").read_text().splitlines()
    assert [json.loads(x)["id"] for x in lines] == ["open-drawer/t0", "open-drawer/t1", "pick-carry-place-cup/t0", "pick-carry-place-cup/t1"]
    summary = json.loads((res.out / "summary.json").read_text())
    rows = {g["group"]: g for g in summary["groups"]}
    assert rows["open-drawer"]["successes"] == sum(sequential[f"open-drawer/t{t}"]["outcome"] == "success" for t in range(2))
    csv = (res.out / "summary.csv").read_text().splitlines()
    assert csv[0].startswith("group,trials,successes,rate,ci_low,ci_high") and len(csv) == 3
    assert csv[0].endswith("grasp_mm_median,grasp_mm_max,release_mm_median,release_mm_max")
    assert all(0 <= rows[g]["release_mm_max"] < 5 for g in rows)  # the releases' own measurement, in the summary
    for png in ("success_rate.png", "durations.png", "failure_reasons.png"):
        assert (res.out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(res.out.glob(".*.tmp"))


@pytest.mark.sim
def test_a_worker_killed_mid_trial_is_retried_and_reported(tmp_path, four_trials):
    _, sequential, _ = four_trials
    killed: list[tuple[str, int]] = []

    def kill_first_cup_trial(item, pid):
        if item.kind == "trial" and item.payload.group == "pick-carry-place-cup" and not killed and pid:
            killed.append((item.payload.id, pid))
            threading.Timer(0.6, os.kill, (pid, signal.SIGKILL)).start()  # well inside a 2-s trial

    res = evaluate(EvalConfig(models=[DRAWER, CUP], trials=2, seed=11, workers=2, out=str(tmp_path / "out")), quiet=True,
                   on_dispatch=kill_first_cup_trial)
    (victim, pid), = killed
    by_id = {r["id"]: r for r in res.records}
    assert by_id[victim]["attempts"] == 2 and "worker died" in by_id[victim]["retried"]
    assert not by_id[victim]["worker"].endswith(f":{pid}")  # the retry ran on a new worker
    assert [r["id"] for r in res.records if r.get("retried")] == [victim]
    assert res.summary["trials"]["retried"] == 1 and res.summary["engine"]["replaced"] >= 1
    assert {r["id"]: _comparable(r) | {"attempts": 0, "retried": None} for r in res.records} == {
        k: v | {"attempts": 0, "retried": None} for k, v in sequential.items()}  # the retry is the same trial, with the same result


@pytest.mark.sim
def test_resume_after_a_kill_does_not_repeat_trials(tmp_path):
    """Killed (SIGKILL, driver and Ray together) after two trials, then resumed."""
    out = tmp_path / "out"
    # the one-shot loop: 2 synthetic demonstrations, each encoded, each model on 2 scenes
    cmd = [sys.executable, "-m", "lfo_bt", "eval", "--one-shot", "open-drawer", "--demos", "2", "--trials", "2", "--workers", "1",
           "--seed", "3", "--out", str(out), "--display", "lines"]
    env = {**os.environ, "MUJOCO_GL": "egl"}
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True)
    seen = []
    deadline = time.monotonic() + 90
    try:
        for line in p.stdout:
            seen.append(line)
            if line.startswith("[2/4]") or time.monotonic() > deadline:
                break
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the driver and every Ray process it started, mid-run
        p.wait()
    assert any(x.startswith("[2/4]") for x in seen), "".join(seen)
    first = [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]  # whole lines only
    assert 2 <= len(first) < 4
    assert not (out / "summary.json").exists()
    r = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, env=env, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"resuming: {len(first)} of 4 trials already done" in r.stdout
    ran_again = [x for x in r.stdout.splitlines() if x.startswith("[")]
    assert len(ran_again) == 4 - len(first)  # only the missing ones ran
    final = [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]
    assert sorted(x["id"] for x in final) == [f"open-drawer/d{d:02d}/t{t}" for d in range(2) for t in range(2)]
    assert {x["model"] for x in final} == {"models/open-drawer-d00.json", "models/open-drawer-d01.json"}
    assert all((out / x["model"]).exists() and x["criterion"]["kind"] == "drawer" and x["demo_seed"] is not None for x in final)
    kept = {x["id"]: x for x in final}
    assert all(kept[x["id"]] == x for x in first)  # finished trials were kept, not re-run
    assert json.loads((out / "summary.json").read_text())["trials"]["finished"] == 4


def test_the_success_plot_draws_a_group_that_never_failed():
    """10/10: Wilson's upper bound is 0.9999999999999999, a whisker of −1e-14 % (matplotlib
    refused it, and a benchmark of an all-success example died before its table)."""
    from lfo_bt.eval.plots import success_rate_png
    from lfo_bt.eval.stats import wilson

    lo, hi = wilson(10, 10)
    png = success_rate_png([{"group": "cup", "rate": 1.0, "ci_low": lo, "ci_high": hi, "successes": 10, "trials": 10}])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
