"""``lfo-bt synth OPERATION --seed N -o demo.json [--truth truth.json] [--noise LEVEL]``.

Writes a synthetic demonstration (Azure Kinect body-tracking JSON, millimetres, camera
frame) of a person performing OPERATION in the scene, and optionally its ground truth
(task sequence, grasp/release frames, skill parameters, noise-free posture codes) apart.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfo_bt.fileio import atomic_write

__all__ = ["register", "run"]


class _LazyChoices:
    """argparse choices read from a module only when this verb's arguments are parsed: the
    demonstrator imports scipy.optimize, and every ``lfo-bt`` launch builds every verb's
    parser (profiled: a third of ``lfo-bt run``'s launch went here)."""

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
    p = subparsers.add_parser("synth", help="synthesize a demonstration with ground truth", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("operation", choices=_LazyChoices("lfo_bt.synth", "OPERATIONS"), metavar="OPERATION",
                   help="a synthetic operation, e.g. pick-carry-place-cup, open-fridge-door (a wrong name lists them all)")
    p.add_argument("--seed", type=int, default=0, help="random seed (person, timing, placement, noise)")
    p.add_argument("-o", "--output", required=True, help="recording to write (Azure Kinect JSON)")
    p.add_argument("--truth", help="ground truth to write (JSON)")
    p.add_argument("--noise", default="nominal", choices=_LazyChoices("lfo_bt.synth.noise", "NOISE_LEVELS"), metavar="LEVEL",
                   help="body-tracker noise: none, nominal or high (default nominal)")
    p.add_argument("--scene", default="kitchen", help="scene name or environment.json path (default kitchen)")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="pad the clip to this length [s]")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfo_bt.synth import synthesize
    from lfo_bt.errors import BadInput
    from lfo_bt.scene import load_environment

    env = load_environment(args.scene)
    syn = synthesize(args.operation, env, seed=args.seed, noise=args.noise, duration_s=args.duration)
    out = Path(args.output)
    if not out.parent.exists():
        raise BadInput(str(out), "the output folder does not exist")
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
