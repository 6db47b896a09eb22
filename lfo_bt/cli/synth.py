"""``lfo-bt synth OPERATION --seed N -o demo.json [--truth truth.json] [--noise LEVEL]``, ``lfo-bt synth --list``.

Writes a synthetic demonstration (Azure Kinect body-tracking JSON, millimetres, camera
frame) of a person performing OPERATION in the scene, and optionally its ground truth
(task sequence, grasp/release frames, skill parameters, noise-free posture codes) apart.
OPERATION is a built-in one or one an installed task plugin demonstrates (the
``lfo_bt_synthetic_demonstrations`` hook); ``--list`` lists them all.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfo_bt.fileio import atomic_write

__all__ = ["register", "run"]


class _LazyChoices:
    """argparse choices read from a module only when this verb's arguments are parsed."""

    def __init__(self, module: str, name: str):
        self.module, self.name = module, name

    def _names(self) -> list[str]:
        import importlib

        return list(getattr(importlib.import_module(self.module), self.name))

    def __contains__(self, x: object) -> bool:
        return x in self._names()

    def __iter__(self):
        return iter(self._names())


def register(subparsers: argparse._SubParsersAction) -> None:
    # no import of the demonstrator here: every ``lfo-bt`` launch builds every verb's parser,
    # and the demonstrator brings scipy.optimize (0.5 s of ``lfo-bt run``'s launch, profiled)
    NOISE_LEVELS = _LazyChoices("lfo_bt.synth.noise", "NOISE_LEVELS")

    p = subparsers.add_parser("synth", help="synthesize a demonstration with ground truth", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("operation", nargs="?", metavar="OPERATION",
                   help="e.g. pick-carry-place-cup, open-fridge, open-drawer, wipe-table; --list gives every one, with who provides it")
    p.add_argument("--list", action="store_true", help="list every operation that can be synthesized, and who provides it")
    p.add_argument("--seed", type=int, default=0, help="random seed (person, timing, placement, noise)")
    p.add_argument("-o", "--output", help="recording to write (Azure Kinect JSON; required with OPERATION)")
    p.add_argument("--truth", help="ground truth to write (JSON)")
    p.add_argument("--noise", default="nominal", choices=NOISE_LEVELS, metavar="LEVEL", help="body-tracker noise: none, nominal or high (default nominal)")
    p.add_argument("--scene", default="kitchen", help="scene name or environment.json path (default kitchen)")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="pad the clip to this length [s]")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfo_bt.errors import BadInput
    from lfo_bt.fileio import check_output_path
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import OPERATIONS, demonstrators, synthesize

    known = demonstrators()
    if args.list:
        for name, plan in known.items():
            origin = "built in" if name in OPERATIONS else f"plugin {plan.__module__.split('.')[0]}"
            print(f"{name:<24} {origin}")
        return 0
    if args.operation is None:
        raise BadInput("lfo-bt synth", f"name an OPERATION (one of: {', '.join(known)}) or give --list")
    if args.operation not in known:
        raise BadInput("lfo-bt synth", f"unknown operation {args.operation!r}; known: {', '.join(known)}")
    if not args.output:
        raise BadInput("lfo-bt synth", "-o/--output is required: the recording to write")
    out = check_output_path(Path(args.output), "-o")
    if args.truth:
        check_output_path(Path(args.truth), "--truth")
    env = load_environment(args.scene, "--scene")
    syn = synthesize(args.operation, env, seed=args.seed, noise=args.noise, duration_s=args.duration)
    rec = json.dumps(syn.recording, separators=(",", ":"))
    truth = json.dumps(syn.truth, indent=1) if args.truth else None
    atomic_write(out, rec)
    if truth is not None:
        atomic_write(Path(args.truth), truth + "\n")
    t = syn.truth
    print(f"{args.operation} seed {args.seed} ({args.noise} noise): {t['frames']} frames at {t['rate_hz']:.0f} Hz, "
          f"{t['hand']} hand, grasp frame {t['grasp_frame']}, release frame {t['release_frame']}")
    print(f"  \"{t['instruction']}\" → {' → '.join(t['sequence'])}")
    print(f"  wrote {out}" + (f" and {args.truth}" if args.truth else ""))
    return 0
