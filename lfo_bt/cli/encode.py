"""``lfo-bt encode DEMO -o taskmodel.json [--scene kitchen]``: a demonstration → a task model.

Reads any recording a format plugin understands, runs the encoder (grasp & release
detector, task detector, skill-parameter finder), validates the document with the same
checks as ``lfo-bt validate`` and writes it atomically; prints what it found.
"""

from __future__ import annotations

import argparse

__all__ = ["register", "run", "summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("encode", help="encode a demonstration into a task model", description=__doc__)
    p.add_argument("demo", metavar="DEMO", help="recording (Azure Kinect JSON, Kinect v2 CSV, …)")
    p.add_argument("-o", "--output", required=True, help="task model to write (JSON)")
    p.add_argument("--scene", default=None, help="scene name or environment.json (default: the recording's scene)")
    p.add_argument("--instruction", default=None, help="override the recording's instruction text")
    p.add_argument("--format", default=None, help="recording format (default: sniffed)")
    p.set_defaults(func=run)


def _skill_line(task) -> str:
    """The skill's summary fields, as its model declares them (:mod:`lfo_bt.model.display`)."""
    from lfo_bt.model.display import describe

    return ", ".join(f"{name} {value}" for name, value in describe(task.skill, summary=True))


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
