"""Encode the five real clips of shared/data/video and print what the encoder found.

Per clip: frames processed, frames with a person (MediaPipe Pose) and with the manipulating
hand (Hands), the task sequence (✓ = the issue's), grasp and release errors against the hand
annotations (tests/data/video/annotations.json), and the encode time (wall and process CPU;
perception, tracking and encoding — the whole ``lfo-bt encode`` but for writing the file).
The clip of about 30 s at 30 fps is ``shelf`` (932 frames, 31 s) and ``wipe`` (883 frames).

    python benchmarks/bench_video.py [--clips wipe shelf] [--rate 15] [--sim] [--json]

``--rate`` is MediaPipe's processing rate [Hz]; the default is what ``lfo-bt encode`` uses by
default (``plugins.video.perception.PROCESS_RATE_HZ`` = 15 Hz: MediaPipe and CSRT run on every
2nd frame of a 30 fps clip, not on every frame; ``--rate 30`` runs them on every frame);
``--sim`` also runs each bound model in MuJoCo (``lfo-bt run --randomize --seed N``, the mobile
mount, for every seed of ``--seeds``, default 1 2 3 4 5) and judges each run from its report's
final world state (the cup on the shelf-top and upright, the door or drawer open, the sponge
released in its area), not from the exit code alone.
Timings depend on the machine's load: rerun on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
VIDEO = ROOT.parent / "shared" / "data" / "video"
ANN = json.loads((ROOT / "tests" / "data" / "video" / "annotations.json").read_text())["clips"]


def encode_clip(clip: str, rate: float, out: Path) -> dict:
    from lfo_bt.cli import build_parser
    from lfo_bt.cli.encode import encode

    from plugins.video.annotations import annotated_times_s, encode_argv

    a = ANN[clip]
    argv = encode_argv(a, VIDEO, out) + ["--rate", str(rate)]
    args = build_parser().parse_args(argv)
    w0, c0 = time.perf_counter(), time.process_time()
    res = encode(args)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    from lfo_bt.model.taskmodel import write_task_model
    write_task_model(res.encoding.document, out)
    an = res.reader.analysis(res.source)
    ev = res.encoding.events
    t = ev.hand.t
    fps = 30.0
    g_true, r_true = annotated_times_s(a, fps)
    seq = [tk.type for tk in res.encoding.document.operations[0].tasks]
    return {
        "clip": clip, "frames": an.per.n, "person": int(an.per.pose_found().sum()),
        "hand": int(an.hands[an.manipulating].found.sum()), "sequence": seq, "sequence_ok": seq == a["sequence"],
        "grasp_err_s": float(t[ev.grasp_frame]) - g_true, "release_err_s": float(t[ev.release_frame]) - r_true,
        "release_inferred": bool(an.contact.inferred_release), "wall_s": wall, "cpu_s": cpu,
        "duration_s": an.per.info.n_frames / an.per.info.fps, "model": str(out),
    }


def _world_ok(clip: str, report: dict) -> str:
    """What the reported final world state says of the clip's operation ('' = it happened)."""
    w = report.get("world") or {}
    objs, arts, areas = w.get("objects", {}), w.get("articulations", {}), w.get("areas", {})

    def inside(obj: str, area: str) -> bool:
        from lfo_bt.model.environment import Area
        a = areas[area]
        return Area(name=area, center=a["center"], size=a["size"], yaw=a.get("yaw", 0.0)).contains(objs[obj]["position"])

    if clip in ("pick-place-can", "shelf"):
        cup = objs["cup"]
        return "" if inside("cup", "shelf-top") and cup["tilt_deg"] < 30 else "cup not upright on shelf-top"
    if clip in ("fridge", "drawer"):
        name = "fridge-door" if clip == "fridge" else "drawer"
        return "" if arts[name]["fraction_open"] > 0.25 else f"{name} not open"
    if clip == "wipe":
        return "" if inside("sponge", "table-top") else "sponge not on the table"
    return ""


def run_sim(clip: str, model: str, seed: int) -> tuple[bool, str, float]:
    """One ``lfo-bt run MODEL --randomize --seed SEED`` (mobile mount): (success, why not, wall s).
    Success = exit 0, report outcome "success" and the world state the clip's operation leaves."""
    w0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        rep = Path(tmp) / "report.json"
        p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", model, "--randomize", "--seed", str(seed), "--display", "quiet",
                            "--report", str(rep)], capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"}, timeout=900)
        report = json.loads(rep.read_text()) if rep.exists() else {}
    last = (p.stdout.strip().splitlines() or [""])[-1]
    why = "" if p.returncode == 0 and report.get("outcome") == "success" else (report.get("reason") or last)[:160]
    if not why:
        why = _world_ok(clip, report)
    return not why, why, time.perf_counter() - w0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", nargs="*", default=list(ANN))
    from plugins.video.perception import PROCESS_RATE_HZ

    ap.add_argument("--rate", type=float, default=PROCESS_RATE_HZ)
    ap.add_argument("--sim", action="store_true")
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5], help="seeds of the --sim runs")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for clip in args.clips:
            r = encode_clip(clip, args.rate, Path(tmp) / f"{clip}.json")
            if args.sim:
                r["sim"] = {s: run_sim(clip, r["model"], s) for s in args.seeds}
            rows.append(r)
            print(f"{clip}: done in {r['wall_s']:.1f} s", file=sys.stderr, flush=True)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    load = os.getloadavg()
    print(f"MediaPipe at {args.rate:g} Hz ({'every frame' if args.rate >= 30 else f'every {round(30 / args.rate)}. frame of a 30 fps clip'}; "
          f"lfo-bt encode's default: {PROCESS_RATE_HZ:g} Hz); {os.cpu_count()} cores, load average {load[0]:.1f} / {load[1]:.1f} / "
          f"{load[2]:.1f}\ntimes: wall / process CPU (all threads) [s]; per 30 s: scaled to 30 s of video; errors vs hand annotations [s]\n")
    head = ("| clip | length | frames | person | hand | sequence | grasp err | release err | encode wall / CPU | "
            "per 30 s wall / CPU |")
    if args.sim:
        head += f" run --randomize, seeds {' '.join(map(str, args.seeds))} |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        line = (f"| {r['clip']} | {r['duration_s']:.1f} s | {r['frames']} | {r['person']} ({r['person'] / r['frames']:.0%}) | "
                f"{r['hand']} ({r['hand'] / r['frames']:.0%}) | {' '.join(r['sequence'])} {'✓' if r['sequence_ok'] else '✗'} | "
                f"{r['grasp_err_s']:+.2f} | {r['release_err_s']:+.2f}{' (inferred)' if r['release_inferred'] else ''} | "
                f"{r['wall_s']:.1f} / {r['cpu_s']:.1f} | {30 * r['wall_s'] / r['duration_s']:.1f} / "
                f"{30 * r['cpu_s'] / r['duration_s']:.1f} |")
        if args.sim:
            ok = [s for s, (good, _, _) in r["sim"].items() if good]
            line += f" {len(ok)}/{len(r['sim'])} ({' '.join('✓' if r['sim'][s][0] else '✗' for s in r['sim'])}) |"
        print(line)
    if args.sim:
        print("\nfailed runs:" if any(not v[0] for r in rows for v in r["sim"].values()) else "\nevery run succeeded")
        for r in rows:
            for seed, (good, why, wall) in r["sim"].items():
                if not good:
                    print(f"  {r['clip']} seed {seed}: {why}")
    long = [r for r in rows if r["duration_s"] >= 25.0]
    if long:
        w = max(30 * r["wall_s"] / r["duration_s"] for r in long)
        c = max(30 * r["cpu_s"] / r["duration_s"] for r in long)
        print(f"\n30 s of 30 fps video ({', '.join(r['clip'] for r in long)}): at most {w:.1f} s wall, {c:.1f} s CPU "
              f"(target ≤ 60 s: wall {'✓' if w <= 60 else '✗'}, CPU {'✓' if c <= 60 else '✗'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
