"""``lfo-bt show FILE [--report REPORT.json]``: a task model's operations and tasks as a tree,
with their key skill parameters (rounded, with units) and a summary of the demonstrated
postures.  With the JSON report of a run of that model (``lfo-bt run FILE --report R``), each
task also shows how the robot's manipulating arm took the posture (``report.posture``): the
whole-task agreement of its upper-arm and forearm codes with the demonstrated ones, the
median angle between them, and the demonstrated / executed code at the task's end."""

from __future__ import annotations

import argparse
import math
from collections import Counter
from typing import Any

from rich.console import Console
from rich.text import Text
from rich.tree import Tree

from lfo_bt.decoder.posture_watch import SEGMENTS, agreement_line
from lfo_bt.errors import BadInput
from lfo_bt.fileio import read_json
from lfo_bt.model.display import describe
from lfo_bt.model.posture import Direction
from lfo_bt.model.taskmodel import Task, TaskModelDocument, load_task_model

_CODES = {d.value for d in Direction}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help="print a task model as a tree", description=__doc__)
    p.add_argument("file", metavar="FILE")
    p.add_argument("--report", metavar="REPORT", help="a run's JSON report (lfo-bt run FILE --report REPORT): show the executed posture beside the demonstrated one")
    p.set_defaults(func=run)


def skill_lines(task: Task) -> list[str]:
    """The displayed skill parameters of a task, one ``name = value unit`` each, as its skill
    model declares them (:mod:`lfo_bt.model.display`)."""
    return [f"{name} = {value}" for name, value in describe(task.skill)]


def _manipulating_hand(op: Any) -> str:
    """The operation's manipulating hand: its first task's (the grasp's) ``hand``, else right."""
    hand = getattr(op.tasks[0].skill, "hand", None) if op.tasks else None
    return hand if hand in ("left", "right") else "right"


def _posture_summary(task: Task, side: str = "right") -> str | None:
    if not task.posture or not task.posture.frames:
        return None
    frames = task.posture.frames
    upper = Counter(f.code(f"{side}_upper_arm").value for f in frames).most_common(1)[0][0]
    fore = Counter(f.code(f"{side}_forearm").value for f in frames).most_common(1)[0][0]
    return f"posture: {len(frames)} frames, mostly {upper} / {fore} ({side} upper arm / forearm)"


# --- a run's report -------------------------------------------------------------------------
def _labels(doc: TaskModelDocument) -> dict[str, tuple[int, int]]:
    """The tree's node label of each task (as lfo_bt.decoder.builder names them), for reports
    written before ``report.posture`` carried each task's place; a label two operations share
    is left out (such a report cannot say which it meant)."""
    seen: Counter[str] = Counter()
    out: dict[str, tuple[int, int]] = {}
    for i, op in enumerate(doc.operations):
        prehensile = len(op.tasks) >= 2 and op.tasks[0].type == "grasp" and op.tasks[-1].type == "release"
        middle = op.tasks[1:-1] if prehensile else op.tasks
        first = 1 if prehensile else 0
        named = {0: "grasp", len(op.tasks) - 1: "release"} if prehensile else {}
        for j, t in enumerate(middle, start=first):
            named[j] = t.type if [m.type for m in middle].count(t.type) == 1 else f"{t.type} ({j})"
        for j, label in named.items():
            seen[label] += 1
            out[label] = (i, j)
    return {k: v for k, v in out.items() if seen[k] == 1}


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _check_entry(key: str, e: Any) -> list[tuple[str, str]]:
    where = f"posture[{key!r}]"
    if not isinstance(e, dict):
        return [(where, f"must be an object, not {type(e).__name__}")]
    problems = []
    if e.get("side") not in ("left", "right"):
        problems.append((f"{where}.side", f"must be 'left' or 'right', not {e.get('side')!r}"))
    for seg in SEGMENTS:
        sc = e.get(seg)
        if sc is None:
            continue
        if not isinstance(sc, dict):
            problems.append((f"{where}.{seg}", f"must be an object or null, not {type(sc).__name__}"))
            continue
        if not (_number(sc.get("agreement")) and 0.0 <= sc["agreement"] <= 1.0):
            problems.append((f"{where}.{seg}.agreement", f"must be a number in 0..1, not {sc.get('agreement')!r}"))
        if not (_number(sc.get("median_angle_deg")) and 0.0 <= sc["median_angle_deg"] <= 180.0):
            problems.append((f"{where}.{seg}.median_angle_deg", f"must be a number in 0..180, not {sc.get('median_angle_deg')!r}"))
        for k in ("demonstrated_end", "executed_end"):
            if sc.get(k) is not None and sc[k] not in _CODES:
                problems.append((f"{where}.{seg}.{k}", f"{sc[k]!r} is not one of the 26 posture codes"))
    if not isinstance(e.get("infeasible", []), list):
        problems.append((f"{where}.infeasible", "must be a list"))
    for k in ("operation", "task"):
        if k in e and not (isinstance(e[k], int) and not isinstance(e[k], bool) and e[k] >= 0):
            problems.append((f"{where}.{k}", f"must be a whole number ≥ 0, not {e[k]!r}"))
    return problems


def load_posture_report(path: str, doc: TaskModelDocument, model_path: str) -> dict[tuple[int, int], dict[str, Any]]:
    """``report.posture`` of a run of ``doc``, keyed by (operation, task); ``BadInput`` naming
    the report and the place in it when the file is not such a report, or is of another model."""
    rep = read_json(path)
    if not isinstance(rep, dict):
        raise BadInput(path, [("(top level)", f"must be a run's report (an object), not {type(rep).__name__}")])
    tasks = rep.get("tasks")
    mine = [t.type for op in doc.operations for t in op.tasks]
    if isinstance(tasks, list) and all(isinstance(t, dict) for t in tasks):
        theirs = [t.get("type") for t in tasks]
        if theirs != mine:
            raise BadInput(path, [("tasks", f"a run of a model with tasks {', '.join(map(str, theirs))}, not {model_path}'s {', '.join(mine)}")])
    if "posture" not in rep:
        raise BadInput(path, [("posture", "missing: not a report of `lfo-bt run --report` (or written before runs measured the posture)")])
    posture = rep["posture"]
    if not isinstance(posture, dict):
        raise BadInput(path, [("posture", f"must be an object, not {type(posture).__name__}")])
    problems = [p for key, e in posture.items() for p in _check_entry(key, e)]
    if problems:
        raise BadInput(path, problems)
    labels = _labels(doc)
    out: dict[tuple[int, int], dict[str, Any]] = {}
    for key, e in posture.items():
        if "operation" in e and "task" in e:
            place = (e["operation"], e["task"])
        elif key in labels:
            place = labels[key]
        else:
            raise BadInput(path, [(f"posture[{key!r}]", f"names no task of {model_path}")])
        i, j = place
        if i >= len(doc.operations) or j >= len(doc.operations[i].tasks):
            raise BadInput(path, [(f"posture[{key!r}]", f"names operations[{i}].tasks[{j}], which {model_path} does not have")])
        out[place] = e
    return out


def executed_lines(entry: dict[str, Any] | None) -> tuple[str, list[str]]:
    """One task's posture in the run (``report.posture``): a heading, and one line per segment
    (whole-task agreement with the demonstration, median angle, the demonstrated / the
    robot's code at the end) and for the waypoints that could not follow it."""
    if entry is None:
        return "posture in the run: the task did not run", []
    lines = []
    for seg in SEGMENTS:
        scored = agreement_line({seg: entry.get(seg)}, short=False)
        if scored is not None:
            lines.append(scored.replace("posture upper", "upper arm", 1).replace("posture fore", "forearm", 1))
    if not lines:
        return f"posture in the run ({entry['side']} arm): not scored (no demonstrated posture, or no samples)", []
    for w in entry.get("infeasible") or []:  # per planned path: which waypoints yielded, and why
        if isinstance(w, dict):
            n = len(w["waypoints"]) if isinstance(w.get("waypoints"), list) else "?"
            lines.append(f"{n} of {w.get('of', '?')} waypoints of {w.get('what', 'a path')!s} could not follow it: {w.get('why', '?')!s}")
    targeted = "" if entry.get("posture_targeted", True) else "; not an IK target in this task"
    return f"posture in the run ({entry['side']} arm; demonstrated / robot at the end{targeted})", lines


def run(args: argparse.Namespace) -> int:
    # Every label is a rich Text, never markup: a user's "[/]" or "[bold]" prints as written.
    doc = load_task_model(args.file)
    executed = load_posture_report(args.report, doc, str(args.file)) if args.report else None
    root = Tree(Text.assemble((str(args.file), "bold"), f"  “{doc.instruction}”  scene={doc.scene or '-'}"))
    for i, op in enumerate(doc.operations):
        branch = root.add(Text(f"operation {i}: {op.name or ''}".rstrip(": ")))
        side = _manipulating_hand(op)
        for j, task in enumerate(op.tasks):
            times = f" [{task.t_start:.2f}–{task.t_end:.2f} s]" if task.t_start is not None and task.t_end is not None else ""
            node = branch.add(Text.assemble((task.type, "bold"), times))
            for line in skill_lines(task):
                node.add(Text(line))
            posture = _posture_summary(task, side)
            if posture:
                node.add(Text(posture))
            if executed is not None:
                head, lines = executed_lines(executed.get((i, j)))
                sub = node.add(Text(head))
                for line in lines:
                    sub.add(Text(line))
    Console(soft_wrap=True, width=200, highlight=False, emoji=False).print(root)
    return 0
