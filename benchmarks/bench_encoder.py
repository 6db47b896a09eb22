"""Encoder benchmark: accuracy against synthetic ground truth, and speed.

For every operation of the synthetic demonstrator and every tracker-noise level, ``--n``
seeded demonstrations are synthesized, written as Azure Kinect JSON, read back through the
recording plugin and encoded.  Figures per (operation, noise):

* ``seq``      task-sequence exact-match rate;
* ``grasp``/``release``  median |detected − true| frame of the grasp / release [frames];
* ``hinge``    median hinge-axis angle error of RV-RV [deg];  ``radius`` median |Δr| [cm];
* ``line``     median PR-PR line-direction error [deg];
* ``posture``  agreement of the encoder's (smoothed) posture codes with the noise-free
               skeleton's, over all segment-frames.

Speed: median / p95 wall time of ``encode_demonstration`` on a 10 s, 30 Hz demonstration
(reading excluded; reading reported apart).  The last printed line is one JSON object of
named figures (``--json`` prints only that line).

    python benchmarks/bench_encoder.py            # 20 seeds per cell
    python benchmarks/bench_encoder.py --n 5 --json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lfo_bt.encoder.pipeline import encode_demonstration
from lfo_bt.encoder.posture import SEGMENTS
from lfo_bt.synth import OPERATIONS, synthesize
from lfo_bt.synth.noise import NOISE_LEVELS
from lfo_bt.errors import BadInput
from lfo_bt.scene import load_environment
from lfo_bt.model.posture import direction_matrix
from lfo_bt.plugins import get_registry
from plugins.azure_kinect import AzureKinectReader


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.degrees(math.acos(float(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


def run_one(op: str, noise: str, seed: int, env, reader, tmp: Path) -> dict:
    syn = synthesize(op, env, seed=seed, noise=noise)
    tr = syn.truth
    path = tmp / f"{op}-{noise}-{seed}.json"
    path.write_text(json.dumps(syn.recording))
    out: dict = {"op": op, "noise": noise, "seed": seed}
    try:
        demo = reader.read(path, env)
        enc = encode_demonstration(demo, env)
    except BadInput as exc:
        out["error"] = str(exc)
        return out
    seq = [t.type for t in enc.document.operations[0].tasks]
    out["seq_ok"] = seq == tr["sequence"]
    out["grasp_err"] = abs(enc.events.grasp_frame - tr["grasp_frame"])
    out["release_err"] = abs(enc.events.release_frame - tr["release_frame"])
    by_type = {t.type: t.skill for t in enc.document.operations[0].tasks}
    if "RV-RV" in by_type and "RV-RV" in tr["skills"]:
        sk, ts = by_type["RV-RV"], tr["skills"]["RV-RV"]
        out["hinge_err"] = _angle_deg(sk.hinge_axis, ts["hinge_axis"])
        out["radius_err"] = abs(sk.radius - ts["radius"])
    if "PR-PR" in by_type and "PR-PR" in tr["skills"]:
        out["line_err"] = _angle_deg(by_type["PR-PR"].axis, tr["skills"]["PR-PR"]["axis"])
    codes, _ = direction_matrix()
    hits = total = 0
    for task in enc.document.operations[0].tasks:
        if task.posture is None:
            continue
    # posture agreement over every frame of the demonstration (each frame once)
    from lfo_bt.encoder.posture import PostureEncoder

    idx = PostureEncoder().codes(demo)
    for i, want in enumerate(tr["postures"]):
        for k, s in enumerate(SEGMENTS):
            hits += codes[idx[i, k]].value == want[s.value]
            total += 1
    out["posture_hits"], out["posture_total"] = hits, total
    return out


def _med(xs: list[float]) -> float:
    return float(np.median(xs)) if xs else float("nan")


def speed(env, reader, tmp: Path, repeats: int = 15) -> dict:
    syn = synthesize("open-fridge", env, seed=123, noise="nominal", duration_s=10.0)
    path = tmp / "speed.json"
    path.write_text(json.dumps(syn.recording))
    t0 = time.perf_counter()
    demo = reader.read(path, env)
    t_read = time.perf_counter() - t0
    encode_demonstration(demo, env)  # warm-up (registry, imports)
    times = []
    for _ in range(repeats):
        demo = reader.read(path, env)
        t0 = time.perf_counter()
        encode_demonstration(demo, env)
        times.append(time.perf_counter() - t0)
    return {"frames": len(demo.frames), "duration_s": float(demo.times()[-1]), "read_s": t_read,
            "encode_median_s": float(np.median(times)), "encode_p95_s": float(np.percentile(times, 95))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=20, help="demonstrations per operation and noise level")
    ap.add_argument("--scene", default="kitchen")
    ap.add_argument("--noise", nargs="*", default=list(NOISE_LEVELS))
    ap.add_argument("--ops", nargs="*", default=list(OPERATIONS))
    ap.add_argument("--json", action="store_true", help="print only the final JSON line")
    args = ap.parse_args(argv)
    env = load_environment(args.scene)
    get_registry()
    reader = AzureKinectReader()
    rows: list[dict] = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for noise in args.noise:
            for op in args.ops:
                for seed in range(args.n):
                    rows.append(run_one(op, noise, seed, env, reader, tmp))
        sp = speed(env, reader, tmp)

    def cell(rs: list[dict]) -> dict:
        ok = [r for r in rs if "error" not in r]
        ph = sum(r["posture_hits"] for r in ok)
        pt = sum(r["posture_total"] for r in ok)
        return {
            "n": len(rs), "errors": len(rs) - len(ok),
            "seq": sum(r.get("seq_ok", False) for r in rs) / max(len(rs), 1),
            "grasp": _med([r["grasp_err"] for r in ok]), "release": _med([r["release_err"] for r in ok]),
            "grasp_p95": float(np.percentile([r["grasp_err"] for r in ok], 95)) if ok else float("nan"),
            "hinge": _med([r["hinge_err"] for r in ok if "hinge_err" in r]),
            "radius_cm": _med([100 * r["radius_err"] for r in ok if "radius_err" in r]),
            "line": _med([r["line_err"] for r in ok if "line_err" in r]),
            "posture": ph / pt if pt else float("nan"),
        }

    def fmt(x: float, spec: str) -> str:
        return "-" if isinstance(x, float) and math.isnan(x) else format(x, spec)

    summary: dict = {}
    lines = [f"{'noise':<8} {'operation':<22} {'n':>3} {'err':>3} {'seq':>6} {'grasp':>5} {'relse':>5} "
             f"{'hinge°':>6} {'r cm':>5} {'line°':>5} {'posture':>7}"]
    for noise in args.noise:
        for op in args.ops + ["ALL"]:
            rs = [r for r in rows if r["noise"] == noise and (op == "ALL" or r["op"] == op)]
            c = cell(rs)
            lines.append(f"{noise:<8} {op:<22} {c['n']:>3} {c['errors']:>3} {c['seq']:>6.1%} {fmt(c['grasp'], '5.1f')} "
                         f"{fmt(c['release'], '5.1f')} {fmt(c['hinge'], '6.2f')} {fmt(c['radius_cm'], '5.2f')} "
                         f"{fmt(c['line'], '5.2f')} {fmt(c['posture'], '7.1%')}")
            if op == "ALL":
                for k in ("seq", "grasp", "release", "grasp_p95", "hinge", "radius_cm", "line", "posture", "errors"):
                    summary[f"{noise}.{k}"] = round(c[k], 4) if not math.isnan(c[k]) else None
    errors = [r for r in rows if "error" in r]
    summary.update({f"speed.{k}": round(v, 4) for k, v in sp.items()})
    summary["n_per_cell"] = args.n
    if not args.json:
        print("\n".join(lines))
        print(f"\nspeed: {sp['duration_s']:.1f} s demo ({sp['frames']} frames): encode median "
              f"{sp['encode_median_s'] * 1000:.0f} ms, p95 {sp['encode_p95_s'] * 1000:.0f} ms; read {sp['read_s'] * 1000:.0f} ms")
        for r in errors[:10]:
            print(f"refused: {r['op']} {r['noise']} seed {r['seed']}: {r['error']}")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
