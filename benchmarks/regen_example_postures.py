"""Give the example task models postures that come from a person (issue 14 item 4).

The examples' skill parameters are hand-written; their postures were the arm directions of a
robot run in the same scene, so the robot agreeing with them proved nothing.  This replaces
each example's posture frames with those of the synthetic demonstrator: ``lfo-bt synth OP
--seed S`` (nominal tracker noise), encoded by the encoder (``lfo_bt.encoder``), each of its
tasks' frames mapped onto the example's task of the same type by proportional time (synth
task ``[c, d]`` s → example task ``[a, b]`` s), consecutive equal frames merged (lossless for
:meth:`PostureSequence.at`), a last frame at the task's end.  The examples that open and close
again in one grasp (close-fridge, close-drawer) take their first three tasks from the
``open-…`` demonstration and their last three from the ``close-…`` one.  When the encoded
person used the other hand than the example, the arms are swapped and mirrored, as
``lfo_bt.encoder.binding.bind_hand`` does.  Each file's ``provenance.notes`` says which.

    python benchmarks/regen_example_postures.py --seed 1          # rewrite task_library/examples/*.json
    python benchmarks/regen_example_postures.py --seed 1 --check  # exit 1 if a file would change

Landed for all six files.  ``wipe-table.json`` was the last: with the person's postures the
fixed-stand wipe held its force on 7 of 10 seeds until PC-PC's force loop became a PI loop
(``lfo_bt.skills.force``, 2026-12-17; docs/posture.md); since then 10/10.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "task_library" / "examples"

#: example file → [(synth operation, which of its encoded tasks, which of the example's tasks)]
SOURCES: dict[str, list[tuple[str, slice, slice]]] = {
    "pick-carry-place-cup.json": [("pick-carry-place-cup", slice(None), slice(None))],
    "open-fridge.json": [("open-fridge", slice(None), slice(None))],
    "open-drawer.json": [("open-drawer", slice(None), slice(None))],
    "wipe-table.json": [("wipe-table", slice(None), slice(None))],
    "close-fridge.json": [("open-fridge", slice(0, 3), slice(0, 3)), ("close-fridge", slice(1, 4), slice(3, 6))],
    "close-drawer.json": [("open-drawer", slice(0, 3), slice(0, 3)), ("close-drawer", slice(1, 4), slice(3, 6))],
}
SEGMENTS = ("right_upper_arm", "right_forearm", "left_upper_arm", "left_forearm")


def _mirror(code: str) -> str:
    return "-".join({"left": "right", "right": "left"}.get(w, w) for w in code.split("-"))


def encoded(op: str, seed: int, env, tmp: Path):
    """The encoded synthetic demonstration of ``op`` (its task-model document)."""
    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.synth import synthesize

    syn = synthesize(op, env, seed=seed)
    path = tmp / f"{op}-{seed}.json"
    path.write_text(json.dumps(syn.recording))
    return encode_demonstration(read_recording(path, env), env).document


def mapped_frames(src_task, a: float, b: float, mirror: bool) -> list[dict]:
    """``src_task``'s posture frames on the example task's span ``[a, b]`` s."""
    c, d = src_task.t_start, src_task.t_end
    out: list[dict] = []
    for f in src_task.posture.frames:
        codes = {s: f.code(s).value for s in SEGMENTS}
        if mirror:
            codes = {"right_upper_arm": _mirror(codes["left_upper_arm"]), "right_forearm": _mirror(codes["left_forearm"]),
                     "left_upper_arm": _mirror(codes["right_upper_arm"]), "left_forearm": _mirror(codes["right_forearm"])}
        t = a if d <= c else a + (min(max(f.t, c), d) - c) / (d - c) * (b - a)
        if out and all(out[-1][s] == codes[s] for s in SEGMENTS):
            continue
        out.append({"t": round(t, 3), **codes})
    if out[-1]["t"] < b:  # the code the task ends with, at its end
        out.append({**out[-1], "t": round(b, 3)})
    return out


def regenerate(name: str, seed: int, env, tmp: Path, cache: dict) -> dict:
    data = json.loads((EXAMPLES / name).read_text())
    tasks = [t for op in data["operations"] for t in op["tasks"]]
    hand = data["operations"][0]["tasks"][0]["skill"]["hand"]
    said = []
    for op, src_sel, dst_sel in SOURCES[name]:
        doc = cache.setdefault(op, encoded(op, seed, env, tmp))
        src = [t for o in doc.operations for t in o.tasks][src_sel]
        dst = tasks[dst_sel]
        if [t.type for t in src] != [t["type"] for t in dst]:
            raise SystemExit(f"{name}: synth {op} seed {seed} encodes {[t.type for t in src]}, not the example's {[t['type'] for t in dst]}")
        shown = doc.operations[0].tasks[0].skill.hand
        mirror = shown != hand
        for s, t in zip(src, dst):
            t["posture"] = {"frames": mapped_frames(s, t["t_start"], t["t_end"], mirror)}
        said.append(f"`lfo-bt synth {op} --seed {seed}` encoded, its {', '.join(t.type for t in src)} onto this file's "
                    f"tasks {dst_sel.start or 0}–{(dst_sel.stop or len(tasks)) - 1}"
                    + (f" (the person used the {shown} hand: arms swapped and mirrored)" if mirror else ""))
    data["provenance"]["notes"] = (
        "reference example in the kitchen's world frame; skill parameters hand-written; postures from a synthetic "
        "person, never a robot run: " + "; ".join(said) + ", each task's frames mapped by proportional time within "
        "the task, equal consecutive frames merged (benchmarks/regen_example_postures.py)")
    return data


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1, help="synth seed of the person (default 1)")
    ap.add_argument("--only", nargs="+", choices=sorted(SOURCES), help="these files only")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 when a file would change")
    args = ap.parse_args(argv)
    from lfo_bt.model.taskmodel import validate_document
    from lfo_bt.scene import load_environment

    env = load_environment("kitchen")
    changed = []
    with tempfile.TemporaryDirectory() as d:
        cache: dict = {}
        for name in args.only or sorted(SOURCES):
            data = regenerate(name, args.seed, env, Path(d), cache)
            validate_document(data, name)
            text = json.dumps(data, indent=2, ensure_ascii=False)  # as the files were written: no final newline
            if (EXAMPLES / name).read_text() != text:
                changed.append(name)
                if not args.check:
                    (EXAMPLES / name).write_text(text)
            n = sum(len(t["posture"]["frames"]) for op in data["operations"] for t in op["tasks"])
            print(f"{name}: {n} posture frames; {data['provenance']['notes'].split(': ', 1)[1][:160]}…")
    if args.check and changed:
        print("would change: " + ", ".join(changed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
