"""``lfo-bt run FILE``: execute a task model as a behaviour tree on the robot (MuJoCo).

Shows the tree live (each node's status, elapsed robot time and feedback) on a terminal,
or one line per status change when stdout is not a TTY.  Exit 0 when every task
succeeded, 1 when the robot failed a task (the reason is printed and reported), 2 for bad
input.
"""

from __future__ import annotations

import argparse
import os
import sys

from lfo_bt.errors import BadInput
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.plugins import get_registry


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="execute a task model on the robot", description=__doc__)
    p.add_argument("file", metavar="FILE", help="task-model JSON")
    p.add_argument("--scene", default="kitchen", help="scene to run in (default: kitchen)")
    p.add_argument("--backend", default="mujoco", help="backend plugin (default: mujoco)")
    p.add_argument("--seed", type=int, default=None, help="seed of the scene's randomization")
    p.add_argument("--randomize", action="store_true", help="randomize object start poses and furniture offsets")
    p.add_argument(
        "--mount", choices=["mobile", "fixed"], default="mobile",
        help="the robot on its planar walking base (default) or bolted to a stand; see docs/mobile-base.md",
    )
    p.add_argument("--report", metavar="FILE", help="write a JSON report (outcome, reason, nodes, final world state)")
    p.add_argument("--video", metavar="FILE", help="render the run offscreen to an MP4")
    p.add_argument("--force", type=float, metavar="N", help="override every task's force magnitude [N]")
    p.add_argument("--viewer", action="store_true", help="watch in the MuJoCo viewer (needs a display), at real time")
    p.add_argument("--max-time", type=float, default=120.0, metavar="S", help="give up after S seconds of robot time")
    p.add_argument("--display", choices=["auto", "live", "lines", "quiet"], default="auto", help="tree display (auto: live on a TTY)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    doc = load_task_model(args.file)
    if args.force is not None and not (0.0 <= args.force <= 200.0):
        raise BadInput("--force", f"{args.force} N is outside 0..200 N")
    if args.viewer and not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise BadInput("--viewer", "no display (DISPLAY is not set); use --video FILE to render offscreen")
    for flag in ("report", "video"):
        path = getattr(args, flag)
        if path and not os.path.isdir(os.path.dirname(os.path.abspath(path))):
            raise BadInput(f"--{flag}", f"directory of {path!r} does not exist")
    factory = get_registry().backend(args.backend)
    backend = factory(args.scene, seed=args.seed, randomize=args.randomize, mount=args.mount)
    from lfo_bt.decoder import execute
    from lfo_bt.decoder.report import write_report

    viewer = None
    try:
        if args.video:
            backend.start_recording(args.video)
        on_cycle = None
        if args.viewer:
            import mujoco.viewer

            viewer = mujoco.viewer.launch_passive(backend.model, backend.data)
            on_cycle = lambda ctx: viewer.sync()  # noqa: E731
        ex = execute(
            doc, backend, force=args.force, display=args.display, max_time=args.max_time,
            realtime=args.viewer, on_cycle=on_cycle, source=args.file,
        )
        if args.video:
            backend.stop_recording()
    finally:
        if viewer is not None:
            viewer.close()
        backend.close()
    if args.report:
        ex.report.update(task_model=args.file, scene=args.scene, mount=args.mount, seed=args.seed, randomize=args.randomize, force_override=args.force)
        write_report(ex.report, args.report)
    return 0 if ex.result.outcome == "success" else 1
