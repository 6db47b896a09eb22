"""``lfo-bt encode DEMO -o taskmodel.json [--scene kitchen]``: a demonstration → a task model.

Reads any recording a format plugin understands — a Kinect body-tracking file, or a plain
video (``--instruction TEXT [--camera K.json] [--object NAME] [--bind DEMO=SCENE …]
[--overlay OUT.mp4]``) — runs the encoder (grasp & release detector, task detector,
skill-parameter finder), validates the document with the same checks as ``lfo-bt validate``
and writes it atomically; prints what it found.

Binding (``--bind spam=cup --bind tray=shelf-top``): the instruction's nouns name what the
person handled; each must stand for something of the scene — by a ``--bind``, or by itself
when the scene has it ("fridge").  A video's positions are then placed on the bound things
(:mod:`lfo_bt.encoder.binding`).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

__all__ = ["register", "run", "encode", "EncodeResult", "write_overlay", "summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("encode", help="encode a demonstration into a task model", description=__doc__)
    p.add_argument("demo", metavar="DEMO", help="recording (Azure Kinect JSON, Kinect v2 CSV, …)")
    p.add_argument("-o", "--output", required=True, help="task model to write (JSON)")
    p.add_argument("--scene", default=None, help="scene name or environment.json (default: the recording's scene)")
    p.add_argument("--instruction", default=None, help="what the person said (overrides the recording's)")
    p.add_argument("--format", default=None, help="recording format (default: sniffed)")
    p.add_argument("--camera", default=None, metavar="K.json", help="video: camera intrinsics (and table marker)")
    p.add_argument("--object", default=None, metavar="NAME", help="video: the demonstration's name of the grasped object")
    p.add_argument("--object-box", default=None, metavar="X,Y,W,H",
                   help="video: the object's box in the first frame [px], instead of where the hand first closes")
    p.add_argument("--bind", action="append", default=[], metavar="DEMO=SCENE",
                   help="bind a noun of the instruction to a scene object or area (repeatable)")
    p.add_argument("--overlay", default=None, metavar="OUT.mp4", help="video: write the video with what was seen on it")
    p.add_argument("--rate", type=float, default=None, metavar="HZ",
                   help="video: frames per second run through MediaPipe (default 15; every k-th frame)")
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


def _reader(args: argparse.Namespace):
    """The recording-format plugin for ``args.demo`` (named, else sniffed), configured with
    the video options when it takes them."""
    from pathlib import Path

    from lfo_bt.encoder.recording import TOP_LEVEL, recording_formats
    from lfo_bt.errors import BadInput, UnknownPlugin

    p = Path(args.demo)
    if not p.exists():
        raise BadInput(str(p), "no such file")
    formats = recording_formats()
    if args.format is not None:
        if args.format not in formats:
            raise UnknownPlugin("recording format", args.format, list(formats))
        name = args.format
    else:
        name = next((n for n, r in formats.items() if r.sniff(p)), None)
        if name is None:
            raise BadInput(str(p), [(TOP_LEVEL, f"not a recording in any known format ({', '.join(sorted(formats)) or 'none'}); "
                                                "name one with --format")])
    reader = formats[name]
    video_flags = {"--camera": args.camera, "--object": args.object, "--object-box": args.object_box,
                   "--overlay": args.overlay, "--rate": args.rate}
    if not hasattr(reader, "configure"):
        used = [f for f, v in video_flags.items() if v is not None]
        if used:
            raise BadInput(str(p), f"{', '.join(used)}: only for videos; this is a {name} recording")
        return name, reader
    box = None
    if args.object_box is not None:
        try:
            box = tuple(float(v) for v in args.object_box.split(","))
            if len(box) != 4 or box[2] <= 0 or box[3] <= 0:
                raise ValueError
        except ValueError:
            raise BadInput("--object-box", f"{args.object_box!r}: need X,Y,W,H in pixels, W and H positive") from None
    if args.camera is not None and not Path(args.camera).exists():
        raise BadInput(args.camera, "no such file (--camera)")
    if args.rate is not None and not 1.0 <= args.rate <= 120.0:
        raise BadInput("--rate", f"{args.rate:g} Hz: need 1–120 frames per second")
    return name, reader.configure(camera=args.camera, object_name=args.object, object_box=box,
                                  instruction=args.instruction, rate_hz=args.rate)


def _opens(text: str) -> bool | None:
    """Whether the instruction's verbs open an articulation (a sequence leaving the closed stop,
    OP-PR / OR-RV), close it (PR-OP / RV-OR), or say nothing of it (None)."""
    from lfo_bt.verbs import find_verbs

    seqs = [t for v in find_verbs(text) for c in v.candidates for t in c]
    opens, closes = any(t in ("OP-PR", "OR-RV") for t in seqs), any(t in ("PR-OP", "RV-OR") for t in seqs)
    return True if opens and not closes else False if closes and not opens else None


def _check_verbs(text: str, source: str) -> None:
    """Refuse an instruction without a known verb before the slow part (a video's perception)."""
    from types import SimpleNamespace

    from lfo_bt.encoder.tasks import TaskDetector
    from lfo_bt.plugins import get_registry

    TaskDetector(get_registry()).verbs(SimpleNamespace(instruction=SimpleNamespace(text=text),
                                                       sensor=SimpleNamespace(source=source)))


@dataclass
class EncodeResult:
    """What ``encode`` found: the encoding, the notes it added, and the reader (a video
    reader keeps its perception for the overlay and the figures)."""

    encoding: object
    demo: object
    notes: list[str]
    reader: object
    source: str
    video: bool
    open_end: bool


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from lfo_bt.model.taskmodel import write_task_model

    res = encode(args)
    enc, out = res.encoding, Path(args.output)
    write_task_model(enc.document, out)
    if args.overlay is not None and res.video:
        write_overlay(res, Path(args.overlay))
    print(summary(enc))
    for n in res.notes:
        print(f"  note: {n}")
    print(f"wrote {out}" + (f" and {args.overlay}" if args.overlay is not None and res.video else ""))
    return 0


def write_overlay(res: "EncodeResult", out) -> None:
    """The video with the skeleton, hands, object box, grasp/release and the current task on it."""
    enc = res.encoding
    t = enc.events.hand.t
    events = [(float(t[enc.events.grasp_frame]), "grasp"),
              (float(t[enc.events.release_frame]), "release (inferred)" if res.open_end else "release")]
    tasks = [(tk.t_start, tk.t_end, tk.type) for tk in enc.document.operations[0].tasks]
    res.reader.write_overlay(res.source, out, events, tasks)


def encode(args: argparse.Namespace) -> EncodeResult:
    """Read, bind, place and encode (no file written): the body of ``lfo-bt encode``."""
    from pathlib import Path

    from lfo_bt.encoder.binding import bind_nouns, parse_bindings, place_in_scene, rename_track
    from lfo_bt.encoder.pipeline import encode_demonstration
    from lfo_bt.encoder.recording import check_in_scene
    from lfo_bt.errors import BadInput
    from lfo_bt.fileio import check_output_path
    from lfo_bt.model.demonstration import Instruction
    from lfo_bt.scene import load_environment

    check_output_path(Path(args.output), "-o")
    if args.overlay is not None and not Path(args.overlay).parent.exists():
        raise BadInput(args.overlay, "the overlay's folder does not exist")
    given = parse_bindings(args.bind)
    env = load_environment(args.scene, "--scene") if args.scene else None
    fmt, reader = _reader(args)
    video = hasattr(reader, "grasp_detector")
    binding = None
    if video:
        if env is None:
            raise BadInput(args.demo, "a video names no scene: pass --scene (e.g. --scene kitchen)")
        if args.instruction is not None:
            _check_verbs(args.instruction, args.demo)
            binding = bind_nouns(args.instruction, env, given, args.demo)
        demo = _read_with_progress(reader, Path(args.demo), env)
    else:
        demo = reader.read(Path(args.demo), env)
        if env is not None:
            check_in_scene(demo, env)  # a video's positions are placed on the scene later
    if env is None:
        if not demo.scene:
            raise BadInput(args.demo, "the recording names no scene: pass --scene (e.g. --scene kitchen)")
        env = load_environment(demo.scene, str(args.demo), "lfo_bt.scene")
        check_in_scene(demo, env)
    if args.instruction is not None:
        demo = demo.model_copy(update={"instruction": Instruction(text=args.instruction)})
    src = str(args.demo)
    notes: list[str] = []
    detector, open_end = None, False
    if video:
        text = demo.instruction.text
        _check_verbs(text, src)
        if binding is None:
            binding = bind_nouns(text, env, given, src)
        an = reader.analysis(src)
        if binding.target is None:
            raise BadInput(src, [("--instruction", f"{text!r} names nothing to grasp that the scene has "
                                  f"({binding.describe()})")])
        demo = rename_track(demo, demo.objects[0].name, binding.target)
        detector = reader.grasp_detector(src, env)
        ev = detector.detect(demo)
        demo, placed = place_in_scene(demo, env, binding, ev.grasp_frame, ev.release_frame, ev.hand.hand,
                                      opening=_opens(text))
        notes = [f"bound: {binding.describe()}", *reader.provenance_notes(src), *placed]
        open_end = an.contact.inferred_release
    elif given:
        binding = bind_nouns(demo.instruction.text, env, given, src)
        if binding.target is not None and demo.objects and demo.track(binding.target) is None:
            demo = rename_track(demo, demo.objects[0].name, binding.target)
        notes = [f"bound: {binding.describe()}"]
    enc = encode_demonstration(demo, env, source=src, grasp_detector=detector, notes=notes, open_end=open_end)
    if video:
        arm = [f"{j}_{ev.hand.hand.upper()}" for j in ("SHOULDER", "ELBOW", "WRIST")]
        seen_t = [f.t for f in demo.frames if all(f.confidence.get(j, 0.0) > 0.0 for j in arm)]
        enc = _fit_to_scene(enc, env, binding, src, notes, seen_t)
    return EncodeResult(enc, demo, notes, reader, src, video, open_end)


def _fit_to_scene(enc, env, binding, src: str, notes: list[str], seen_t: list[float]):
    """What the scene decides of a video's model (:mod:`lfo_bt.encoder.binding`): lift-off /
    set-down axes that lean past what one camera can tell get the support's normal, the hand
    is the one on the operation's side of the robot, the carries lose the camera's jitter and
    end over a levelled set-down, the strokes lie on the scene's surface, and the postures are
    those of frames that saw the arm (``seen_t``: their times); every change is a note.  Re-validated."""
    import dataclasses

    from lfo_bt.encoder.binding import bind_hand, fit_carries, fit_strokes, level_transitions, seen_postures
    from lfo_bt.model.taskmodel import validate_document

    doc = enc.document.model_copy(deep=True)
    levelled: set[int] = set()
    extra = seen_postures(doc, seen_t)
    extra += level_transitions(doc, env, binding, levelled)
    extra += bind_hand(doc, env, binding)
    extra += fit_carries(doc, env, binding, levelled)
    extra += fit_strokes(doc, env, binding)
    if not extra:
        return enc
    notes.extend(extra)
    data = doc.model_dump(mode="json")
    data["provenance"]["notes"] = "; ".join([data["provenance"]["notes"], *extra])
    return dataclasses.replace(enc, document=validate_document(data, src))


def _read_with_progress(reader, path, env):
    """Read a video under a rich progress bar (perception, then object tracking) on stderr."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    console = Console(stderr=True)
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("frames"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=console, transient=True) as bar:
        ids: dict[str, int] = {}

        def progress(stage: str, done: int, total: int) -> None:
            if stage not in ids:
                ids[stage] = bar.add_task(f"{path.name}: {stage}", total=total)
            bar.update(ids[stage], completed=done, total=total)

        return _read(reader, path, env, progress)


def _read(reader, path, env, progress):
    """``reader`` is this command's own configured copy: it may carry the callback."""
    reader.progress = progress
    try:
        return reader.read(path, env)
    finally:
        reader.progress = None
