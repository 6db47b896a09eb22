"""``lfo-bt encode DEMO -o taskmodel.json [--scene kitchen]``: a demonstration → a task model.

Reads any recording a format plugin understands, runs the encoder (grasp & release
detector, task detector, skill-parameter finder), validates the document with the same
checks as ``lfo-bt validate`` and writes it atomically; prints what it found.
"""

from __future__ import annotations

import argparse
import math

__all__ = ["register", "run", "summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("encode", help="encode a demonstration into a task model", description=__doc__)
    p.add_argument("demo", metavar="DEMO", help="recording (Azure Kinect JSON, Kinect v2 CSV, …)")
    p.add_argument("-o", "--output", required=True, help="task model to write (JSON)")
    p.add_argument("--scene", default=None, help="scene name or environment.json (default: the recording's scene)")
    p.add_argument("--instruction", default=None, help="override the recording's instruction text")
    p.add_argument("--format", default=None, help="recording format (default: sniffed)")
    p.set_defaults(func=run)


def _v(x) -> str:
    return "(" + ", ".join(f"{c:+.2f}" for c in x) + ")"


def _skill_line(task) -> str:
    s = task.skill
    t = task.type
    if t == "grasp":
        attrs = " ".join(s.attributes.values())
        return f"{s.hand} hand, {s.grasp_type} grasp of the {(attrs + ' ') if attrs else ''}{s.object} at {s.location}"
    if t == "release":
        return f"at {s.location}"
    if t == "NC-NC":
        return f"{len(s.waypoints)} waypoints {_v(s.waypoints[0])} → {_v(s.waypoints[-1])} m"
    if t == "PC-PC":
        return f"plane normal {_v([-c for c in s.axis])}, {len(s.trajectory)}-point stroke, press {s.force:.0f} N"
    if t == "PR-PR":
        return f"line {_v(s.axis)}, {s.distance * 100:.1f} cm"
    if t == "RV-RV":
        return (f"hinge {_v(s.hinge_axis)} through {_v(s.center)} m, radius {s.radius * 100:.1f} cm, "
                f"angle {math.degrees(s.angle):.0f}°")
    return f"force axis {_v(s.axis)}, {s.force:.0f} N"


def summary(enc) -> str:
    ev, det = enc.events, enc.detected
    lines = [f"instruction: \"{enc.document.instruction}\""]
    lines.append("verbs: " + ", ".join(f"{v.lemma} → {' or '.join(' '.join(c) for c in v.candidates)}" for v in det.verbs))
    if len(det.candidates) > 1:
        lines.append("candidates: " + "; ".join(f"{' '.join(c[1:-1])} (fit {s:.2f})" for c, s in zip(det.candidates, det.scores)))
    t = ev.hand.t
    lines.append(f"target: {ev.target.name} ({ev.target.kind}); {ev.hand.hand} hand; grasp at {t[ev.grasp_frame]:.2f} s "
                 f"(frame {ev.grasp_frame}), release at {t[ev.release_frame]:.2f} s (frame {ev.release_frame})")
    for task in enc.document.operations[0].tasks:
        lines.append(f"  {task.type:<8} {task.t_start:6.2f}–{task.t_end:5.2f} s  {_skill_line(task)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.errors import BadInput
    from lfo_bt.model.demonstration import Instruction
    from lfo_bt.scene import load_environment
    from lfo_bt.model.taskmodel import write_task_model

    out = Path(args.output)
    if not out.parent.exists():
        raise BadInput(str(out), "the output folder does not exist")
    env = load_environment(args.scene) if args.scene else None
    demo = read_recording(args.demo, env, fmt=args.format)
    if env is None:
        if not demo.scene:
            raise BadInput(args.demo, "the recording names no scene: pass --scene (e.g. --scene kitchen)")
        env = load_environment(demo.scene)
    if args.instruction is not None:
        demo = demo.model_copy(update={"instruction": Instruction(text=args.instruction)})
    enc = encode_demonstration(demo, env, source=str(args.demo))
    write_task_model(enc.document, out)
    print(summary(enc))
    print(f"wrote {out}")
    return 0
