"""``lfo-bt eval``: success rates of task models, or of the one-shot loop, on randomized scenes.

  lfo-bt eval MODEL.json… --trials N
  lfo-bt eval --one-shot OPERATION… --demos N --trials M
  lfo-bt eval --one-shot OPERATION… --demo-seeds 1000-1099 [--trials M]

Runs on Ray: a local instance with --workers K (default: the cores), or a cluster with
--address ray://HOST:PORT.  Shows a progress bar, then per model/operation the successes with
a Wilson 95 % interval, robot time and real-time factor, and the failure reasons by failing
node.  Writes trials.jsonl, summary.json, summary.csv and PNGs to --out (atomically);
--resume finishes an interrupted evaluation without repeating a trial.  Exit 0 when every
planned trial has a result (whatever the success rate), 2 for bad input.
"""

from __future__ import annotations

import argparse
import os

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("eval", help="success rates on randomized scenes (Ray)", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="*", metavar="MODEL", help="task-model JSON files to evaluate")
    p.add_argument("--one-shot", nargs="+", metavar="OPERATION", default=[],
                   help="evaluate the one-shot loop (synth → encode → run) for these operations")
    p.add_argument("--demos", type=int, default=None, metavar="N", help="demonstrations per operation (--one-shot; default 1)")
    p.add_argument("--demo-seeds", default=None, metavar="A-B",
                   help="--one-shot: the synth seeds of the demonstrations (e.g. 1000-1099 or 3,7,9), each run on scenes S+1…S+M, "
                        "as `lfo-bt synth OP --seed S` → encode → `run --randomize --seed S+1` (instead of --demos)")
    p.add_argument("--trials", type=int, default=1, metavar="M", help="randomized scenes per model (default 1)")
    p.add_argument("--seed", type=int, default=0, help="root seed: every demonstration and scene seed derives from it (default 0)")
    p.add_argument("--scene", default="kitchen", help="scene (default kitchen)")
    p.add_argument("--backend", default="mujoco", help="backend plugin (default mujoco)")
    p.add_argument("--mount", choices=["fixed", "mobile"], default=None,
                   help="the robot's mount, for backends that have one (default: the backend's own, the fixed stand for mujoco)")
    p.add_argument("--variation", default=None, metavar="NAME",
                   help="the scene's variation by name (kitchen: `stand`, `kitchen`; default: the mount's; docs/randomization.md)")
    p.add_argument("--perception-noise", type=float, default=None, metavar="SIGMA",
                   help="behaviours see objects and articulations through a seeded tracker error of SIGMA [m] (docs/perception-noise.md)")
    p.add_argument("--workers", type=int, default=None, metavar="K", help="Ray workers (default: the cores, or the cluster's CPUs)")
    p.add_argument("--address", default=None, metavar="ray://HOST:PORT", help="run on a Ray cluster instead of a local instance")
    p.add_argument("--timeout", type=float, default=300.0, metavar="S", help="wall-clock limit per trial [s] (default 300)")
    p.add_argument("--max-time", type=float, default=120.0, metavar="S", help="robot-time limit per run [s] (default 120)")
    p.add_argument("--out", default="eval-out", metavar="DIR", help="output folder (default eval-out)")
    p.add_argument("--resume", action="store_true", help="finish the evaluation in --out, skipping finished trials")
    p.add_argument("--video-failures", action="store_true", help="render an MP4 of each failed trial (a re-run of its seeds)")
    p.add_argument("--display", choices=["auto", "live", "lines", "quiet"], default="auto", help="progress display (auto: bar on a TTY)")
    p.set_defaults(func=run)


def _backend_options(args: argparse.Namespace) -> dict:
    """The backend factory's options (the mount) and the perception-noise wrapper's σ."""
    from lfo_bt.errors import BadInput
    from lfo_bt.perception import MAX_SIGMA_M

    opts: dict = {"mount": args.mount} if args.mount else {}
    if args.variation:
        from lfo_bt.scene import get_scene

        get_scene(args.scene).environment(0, args.variation)  # an unknown variation is bad input here, not in every worker
        opts["variation"] = args.variation
    if args.perception_noise is not None:
        if not (0.0 <= args.perception_noise <= MAX_SIGMA_M):
            raise BadInput("--perception-noise", f"{args.perception_noise:g} m is outside 0..{MAX_SIGMA_M:g} m")
        if args.perception_noise > 0:
            opts["perception_noise"] = args.perception_noise
    return opts


def run(args: argparse.Namespace) -> int:
    from lfo_bt.errors import BadInput
    from lfo_bt.eval import EvalConfig, evaluate

    if args.demos is not None and not args.one_shot:
        raise BadInput("--demos", "only means something with --one-shot")
    demo_seeds = None
    if args.demo_seeds is not None:
        from lfo_bt.eval.specs import parse_seed_list

        if not args.one_shot:
            raise BadInput("--demo-seeds", "only means something with --one-shot")
        if args.demos is not None:
            raise BadInput("--demo-seeds", "give --demo-seeds or --demos, not both")
        try:
            demo_seeds = parse_seed_list(args.demo_seeds)
        except ValueError as exc:
            raise BadInput("--demo-seeds", str(exc)) from None
    if args.models and args.one_shot:
        raise BadInput("lfo-bt eval", "give task-model files or --one-shot OPERATION…, not both")
    import importlib.util

    missing = [m for m in ("ray", "matplotlib") if importlib.util.find_spec(m) is None]
    if missing:
        raise BadInput("lfo-bt eval", f"needs {' and '.join(missing)}: pip install 'lfo-bt[eval]'")
    os.environ.setdefault("MUJOCO_GL", "egl")
    cfg = EvalConfig(
        models=list(args.models), operations=list(args.one_shot), demos=args.demos or 1, trials=args.trials, seed=args.seed,
        scene=args.scene, backend=args.backend, backend_options=_backend_options(args), max_time_s=args.max_time, timeout_s=args.timeout, workers=args.workers,
        address=args.address, out=args.out, resume=args.resume, video_failures=args.video_failures, demo_seeds=demo_seeds,
    )
    live = {"auto": None, "live": True, "lines": False, "quiet": False}[args.display]
    evaluate(cfg, live=live, quiet=args.display == "quiet")
    return 0
