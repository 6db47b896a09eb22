"""Does the demonstrated posture keep the arm off an obstacle the default arm hits? (issue 14)

The fridge opening demonstrated by the synthetic demonstrator with the elbow raised out to the
side (``elbow_swivel_rad`` 1.5) is encoded and run in ``scenes/kitchen/obstacle.py`` (a block
placed by hand where the posture-free arm's elbow passes), with the posture as an IK target
and without (``--posture-weight 0``), and, for comparison, the elbow-low demonstration (swivel
0) in the plain kitchen.  Printed per run: outcome, the manipulating elbow's median height in
RV-RV [m], and the robot bodies that touched the block (MuJoCo's contacts, every cycle) with
the task they first did.  ``--png PATH`` writes the two obstacle runs side by side, each at
its first contact with the block or else in the middle of RV-RV (camera ``obstacle``).

    python benchmarks/bench_posture_obstacle.py [--seeds 1000-1004] [--png docs/img/posture-obstacle.png]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from lfo_bt.decoder import execute  # noqa: E402
from lfo_bt.encoder.pipeline import encode_demonstration  # noqa: E402
from lfo_bt.encoder.recording import read_recording  # noqa: E402
from lfo_bt.plugins import get_registry  # noqa: E402
from lfo_bt.scene import load_environment  # noqa: E402
from lfo_bt.synth import synthesize  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "scenes" / "kitchen" / "obstacle.py")
BLOCK = "obstacle_block"

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_posture import _seeds  # noqa: E402  (the same "1000-1019,1030" seed lists)


def encode(seed: int, swivel: float, tmp: Path):
    env = load_environment("kitchen")
    syn = synthesize("open-fridge", env, seed=seed, elbow_swivel_rad=swivel)
    p = tmp / f"fridge-{seed}-{swivel}.json"
    p.write_text(json.dumps(syn.recording))
    return encode_demonstration(read_recording(p, env), env).document, syn.truth["hand"]


def run(doc, side: str, seed: int, scene: str, weight: float, snapshot: bool = False) -> dict:
    backend = get_registry().backend("mujoco")(scene, seed=seed + 1, randomize=False)
    m, d = backend.model, backend.data
    elbow = m.body(f"{side}_elbow_link").id
    block = m.body(BLOCK).id if scene == SCENE else -1
    z: list[float] = []
    touched: dict[str, str] = {}
    shot: list = []
    rv_cycles = [0]

    def cycle(ctx) -> None:
        r = ctx.running
        name = r.name if r is not None else ""
        if name.startswith("RV-RV"):
            z.append(float(d.xpos[elbow][2]))
            rv_cycles[0] += 1
        hit = False
        for c in d.contact[: d.ncon]:
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if block >= 0 and block in (b1, b2):
                touched.setdefault(m.body(b2 if b1 == block else b1).name, name or "between tasks")
                hit = True
        if snapshot and not shot and (hit or (name.startswith("RV-RV") and rv_cycles[0] == 300)):
            shot.append(backend._rgb("obstacle", 480, 400))

    try:
        ex = execute(doc, backend, display="quiet", posture_weight=weight, on_cycle=cycle)
    finally:
        backend.close()
    return {"outcome": ex.result.outcome, "reason": ex.result.reason, "elbow_z_m": statistics.median(z) if z else None,
            "touched": touched, "image": shot[0] if shot else None}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="1000", help="synth seeds (the scene seed is S + 1, not randomized)")
    ap.add_argument("--png", help="write the two obstacle runs of the first seed side by side here")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as t:
        for k, seed in enumerate(_seeds(args.seeds)):
            high, side = encode(seed, 1.5, Path(t))
            low, _ = encode(seed, 0.0, Path(t))
            snap = bool(args.png) and k == 0
            for label, doc, scene, w in (("elbow-high, obstacle", high, SCENE, 0.1), ("elbow-high, obstacle", high, SCENE, 0.0),
                                         ("elbow-high, kitchen", high, "kitchen", 0.1), ("elbow-low, kitchen", low, "kitchen", 0.1)):
                r = run(doc, side, seed, scene, w, snapshot=snap and scene == SCENE)
                rows.append((seed, label, w, r))
                print(f"seed {seed} {label:<22} weight {w:<4}: {r['outcome']:<8} elbow z in RV-RV {r['elbow_z_m'] if r['elbow_z_m'] is None else round(r['elbow_z_m'], 3)!s:>6} m"
                      f"  touched {r['touched'] or '-'}  {r['reason'][:80]}", flush=True)
    if args.png:
        imgs = [r["image"] for s, lab, w, r in rows if r["image"] is not None][:2]
        if len(imgs) == 2:
            from plugins.mujoco_render import png_bytes

            gap = np.full((imgs[0].shape[0], 8, 3), 255, np.uint8)
            Path(args.png).write_bytes(png_bytes(np.concatenate([imgs[0], gap, imgs[1]], axis=1)))
            print("wrote", args.png)
    summary = [{"seed": s, "run": lab, "weight": w, "outcome": r["outcome"], "elbow_z_m": r["elbow_z_m"], "touched": r["touched"]} for s, lab, w, r in rows]
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
