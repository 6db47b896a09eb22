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
``--sim`` also runs each bound model once in MuJoCo (``lfo-bt run --randomize --seed 1``).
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


def run_sim(model: str) -> tuple[bool, str, float]:
    w0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "lfo_bt", "run", model, "--randomize", "--seed", "1", "--display", "quiet"],
                       capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"}, timeout=900)
    last = (p.stdout.strip().splitlines() or [""])[-1]
    return p.returncode == 0, last[:120], time.perf_counter() - w0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", nargs="*", default=list(ANN))
    from plugins.video.perception import PROCESS_RATE_HZ

    ap.add_argument("--rate", type=float, default=PROCESS_RATE_HZ)
    ap.add_argument("--sim", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for clip in args.clips:
            r = encode_clip(clip, args.rate, Path(tmp) / f"{clip}.json")
            if args.sim:
                r["sim_ok"], r["sim_last"], r["sim_s"] = run_sim(r["model"])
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
        head += " run --randomize |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        line = (f"| {r['clip']} | {r['duration_s']:.1f} s | {r['frames']} | {r['person']} ({r['person'] / r['frames']:.0%}) | "
                f"{r['hand']} ({r['hand'] / r['frames']:.0%}) | {' '.join(r['sequence'])} {'✓' if r['sequence_ok'] else '✗'} | "
                f"{r['grasp_err_s']:+.2f} | {r['release_err_s']:+.2f}{' (inferred)' if r['release_inferred'] else ''} | "
                f"{r['wall_s']:.1f} / {r['cpu_s']:.1f} | {30 * r['wall_s'] / r['duration_s']:.1f} / "
                f"{30 * r['cpu_s'] / r['duration_s']:.1f} |")
        if args.sim:
            line += f" {'success' if r['sim_ok'] else 'FAILURE'} ({r['sim_s']:.0f} s) |"
        print(line)
    long = [r for r in rows if r["duration_s"] >= 25.0]
    if long:
        w = max(30 * r["wall_s"] / r["duration_s"] for r in long)
        c = max(30 * r["cpu_s"] / r["duration_s"] for r in long)
        print(f"\n30 s of 30 fps video ({', '.join(r['clip'] for r in long)}): at most {w:.1f} s wall, {c:.1f} s CPU "
              f"(target ≤ 60 s: wall {'✓' if w <= 60 else '✗'}, CPU {'✓' if c <= 60 else '✗'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
