"""``lfo-bt run FILE``: execute a task model as a behaviour tree on the robot (MuJoCo, or a
hardware backend such as ``g1-dds``).

Shows the tree live (each node's status, elapsed robot time and feedback) on a terminal,
or one line per status change when stdout is not a TTY.  Exit 0 when every task
succeeded, 1 when the robot failed a task (the reason is printed and reported), 2 for bad
input; on SIGINT (Ctrl-C) or SIGTERM the arm brakes with the ruckig stop, the report is
written with outcome ``"interrupted"``, and the exit is 130 or 143.
"""

from __future__ import annotations

import argparse
import os
import sys

from lfo_bt.cli._signals import StopSignals
from lfo_bt.errors import BadInput, TaskFailure
from lfo_bt.fileio import check_output_path
from lfo_bt.model.bounds import MAX_HAND_FORCE_N
from lfo_bt.model.taskmodel import load_task_model
from lfo_bt.perception import MAX_SIGMA_M, with_perception_noise
from lfo_bt.plugins import get_registry, names_keyword


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="execute a task model on the robot", description=__doc__)
    p.add_argument("file", metavar="FILE", help="task-model JSON")
    p.add_argument("--scene", default="kitchen", help="scene to run in (default: kitchen)")
    p.add_argument("--backend", default="mujoco", help="backend plugin (default: mujoco)")
    p.add_argument("--seed", type=int, default=None, help="seed of the scene's randomization")
    p.add_argument("--randomize", nargs="?", const=True, default=False, metavar="VARIATION",
                   help="randomize the scene for --seed: the variation named (kitchen: `kitchen`, furniture ±8 cm and ±10°, "
                        "the robot's start ±10 cm and ±15°; `stand`, ±1 cm), or without a name the scene's default for the "
                        "mount (the kitchen's: `stand` on both mounts, for now); see docs/randomization.md")
    p.add_argument(
        "--mount", choices=["mobile", "fixed"], default=None,
        help="the robot on its planar walking base (default, where the backend has one) or bolted to a stand; see docs/mobile-base.md",
    )
    p.add_argument("--report", metavar="FILE", help="write a JSON report (outcome, reason, nodes, final world state)")
    p.add_argument("--video", metavar="FILE", help="render the run offscreen to an MP4")
    p.add_argument("--force", type=float, metavar="N", help=f"override every task's force [N], 0..{MAX_HAND_FORCE_N:g}: NC-PC's press, PC-NC's and the articulation tasks' limit (N + 40 %%), PC-PC's normal force")
    p.add_argument("--perception-noise", type=float, default=None, metavar="SIGMA",
                   help="see objects and door/drawer readings through a seeded, drifting tracker error of SIGMA [m] "
                        "(SIGMA/0.1 m in rad for angles); see docs/perception-noise.md")
    p.add_argument("--viewer", action="store_true", help="watch in the MuJoCo viewer (needs a display), at real time")
    p.add_argument("--posture-weight", type=float, default=0.1, metavar="W",
                   help="weight of the demonstrated arm posture in the IK (0: ignore it; default 0.1)")
    p.add_argument("--max-time", type=float, default=120.0, metavar="S", help="give up after S seconds of robot time")
    p.add_argument("--display", choices=["auto", "live", "lines", "quiet"], default="auto", help="tree display (auto: live on a TTY)")
    hw = p.add_argument_group("hardware backends (e.g. --backend g1-dds; see docs/hardware.md)")
    hw.add_argument("--network", metavar="IFACE", help="network interface that reaches the robot (lo: an emulator on this machine)")
    hw.add_argument("--domain", type=int, metavar="N", help="DDS domain id (the robot's is 0)")
    hw.add_argument("--dry-run", action="store_true", help="print every command instead of sending it")
    hw.add_argument("--backend-option", action="append", default=[], metavar="KEY=VALUE",
                    help="any other backend option, e.g. watchdog_ms=50 or weight_ramp_s=2 (repeatable)")
    p.set_defaults(func=run)


def backend_options(args: argparse.Namespace) -> dict:
    """The options given for the backend; only those given, so a backend that takes none
    (mujoco) is called as before.  Values are parsed as JSON when they can be (numbers,
    booleans), else kept as strings."""
    import json

    opts: dict = {}
    if args.network is not None:
        opts["network"] = args.network
    if args.domain is not None:
        opts["domain"] = args.domain
    if args.dry_run:
        opts["dry_run"] = True
    for item in args.backend_option:
        key, sep, value = item.partition("=")
        if not sep or not key.isidentifier():
            raise BadInput("--backend-option", f"{item!r} is not KEY=VALUE")
        try:
            opts[key] = json.loads(value)
        except ValueError:
            opts[key] = value
    return opts


def run(args: argparse.Namespace) -> int:
    doc = load_task_model(args.file)
    if args.force is not None and not (0.0 <= args.force <= MAX_HAND_FORCE_N):
        raise BadInput("--force", f"{args.force:g} N is outside 0..{MAX_HAND_FORCE_N:g} N, what the G1's hand can exert")
    if not (0.0 <= args.posture_weight <= 10.0):
        raise BadInput("--posture-weight", f"{args.posture_weight} is outside 0..10")
    if args.perception_noise is not None and not (0.0 <= args.perception_noise <= MAX_SIGMA_M):
        raise BadInput("--perception-noise", f"{args.perception_noise:g} m is outside 0..{MAX_SIGMA_M:g} m")
    if args.viewer and not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise BadInput("--viewer", "no display (DISPLAY is not set); use --video FILE to render offscreen")
    for flag in ("report", "video"):
        path = getattr(args, flag)
        if path:
            check_output_path(path, f"--{flag}")
    factory = get_registry().backend(args.backend)
    from lfo_bt.motion.timing import preload

    preload()  # toppra's import overlaps the scene's build instead of stalling the first path
    opts = backend_options(args)
    if args.viewer:
        opts["viewer"] = True  # a backend that has no viewer refuses the option
    if not (args.video or args.viewer) and names_keyword(factory, "visuals"):
        opts["visuals"] = False  # nothing is rendered: the robot's meshes need not be built (~1.7 s)
    if args.mount is not None or names_keyword(factory, "mount"):  # a backend without mounts (the fake one) keeps its own robot
        opts["mount"] = args.mount or "mobile"
    try:
        backend = factory(args.scene, seed=args.seed, randomize=args.randomize, **opts)
    except TypeError as exc:
        if not opts:
            raise
        given = sorted(k for k in opts if (k != "mount" or args.mount is not None) and k != "visuals")  # the defaults are not the user's
        raise BadInput("--backend", f"backend {args.backend!r} does not take {', '.join(given or sorted(opts))}: {exc}") from None
    except TaskFailure as exc:  # a robot that cannot start (no state, far from the start pose)
        print(f"error: {exc}", file=sys.stderr)
        return 1
    args.mount = getattr(backend, "mount", opts.get("mount", "fixed"))
    backend = with_perception_noise(backend, args.perception_noise, seed=args.seed)  # unchanged without the flag
    from lfo_bt.decoder import execute
    from lfo_bt.decoder.report import write_report

    with StopSignals() as stop:
        try:
            if args.video:
                backend.start_recording(args.video)
            ex = execute(doc, backend, force=args.force, display=args.display, max_time=args.max_time,
                         realtime=args.viewer, source=args.file, posture_weight=args.posture_weight,
                         interrupt=stop.reason)
            if args.video:
                backend.stop_recording()
        finally:
            backend.close()
        if args.report:
            ex.report.update(task_model=args.file, scene=args.scene, mount=args.mount, seed=args.seed, randomize=args.randomize,
                             force_override=args.force, perception_noise_m=args.perception_noise)
            if ex.result.outcome == "interrupted":
                ex.report["interrupt"] = {"signal": stop.signal_name, "exit_code": stop.exit_code}
            write_report(ex.report, args.report)
    if ex.result.outcome == "interrupted":
        return stop.exit_code
    return 0 if ex.result.outcome == "success" else 1
