"""``lfo-bt scene NAME [--save FILE.xml] [--png FILE.png]``: build a scene, robot included.

``--save`` writes the compiled scene as one MJCF file that plain
``mujoco.MjModel.from_xml_path`` loads (mesh paths are absolute, into the installed
``example-robot-data``); ``--png`` renders it offscreen from the overview camera.
``--seed``/``--randomize`` pick the same layout a backend reset with those values gives.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo_bt.errors import BadInput
from lfo_bt.fileio import atomic_write

CAMERAS = ("overview", "side", "front", "top")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scene", help="build a MuJoCo scene: save its MJCF, render a PNG", description=__doc__)
    p.add_argument("name", metavar="NAME", help="scene name, e.g. kitchen")
    p.add_argument("--save", metavar="FILE.xml", help="write the compiled scene as one MJCF file")
    p.add_argument("--png", metavar="FILE.png", help="render the scene offscreen to a PNG")
    p.add_argument("--camera", default="overview", choices=CAMERAS, help="camera for --png (default: overview)")
    p.add_argument("--size", default="960x720", metavar="WxH", help="PNG size in pixels (default 960x720)")
    p.add_argument("--seed", type=int, default=None, help="seed for --randomize")
    p.add_argument("--randomize", nargs="?", const=True, default=False, metavar="VARIATION",
                   help="randomize the scene for --seed: the mount's variation, or the one named (kitchen: `kitchen`, `stand`)")
    p.add_argument("--mount", choices=["mobile", "fixed"], default="mobile", help="robot on its planar walking base (default) or on a stand")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        raise BadInput("lfo-bt scene", f"--size must look like 960x720, not {args.size!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise BadInput("lfo-bt scene", f"--size {w}x{h}: each side must be 1..8192 pixels")
    for flag in ("save", "png"):
        out = getattr(args, flag)
        if out and Path(out).is_dir():
            raise BadInput(out, f"--{flag} names a directory; give a file name inside it")
    from lfo_bt.plugins import get_registry
    from lfo_bt.scene import get_scene

    built = get_scene(args.name).build(seed=args.seed, randomize=args.randomize, mount=args.mount)
    backend = get_registry().backend("mujoco")(args.name, seed=args.seed, randomize=args.randomize, mount=args.mount) if args.png else None
    try:
        print(f"scene {built.name}: {built.model.nbody} bodies, {built.model.nu} actuators, compiled in {built.compile_time:.2f} s")
        if args.save:
            Path(args.save).parent.mkdir(parents=True, exist_ok=True)
            atomic_write(Path(args.save), built.spec.to_xml().encode())
            print(f"wrote {args.save}")
        if backend is not None:
            Path(args.png).parent.mkdir(parents=True, exist_ok=True)
            atomic_write(Path(args.png), backend.render(camera=args.camera, width=w, height=h))
            print(f"wrote {args.png}")
    finally:
        if backend is not None:
            backend.close()
    return 0
