"""``lfo-bt posture RECORDING [--json]``: the per-frame 26-direction codes of the four arm segments.

A window onto the posture half of the encoder: what the task model will store, frame by
frame, for any recording a format plugin reads.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["register", "run"]


def _width(text: str) -> int:
    """A majority-filter width: a whole number of frames, at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of frames, not {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1 frame, not {n}")
    return n


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("posture", help="print per-frame arm-posture codes of a recording",
                              description=__doc__)
    p.add_argument("recording", help="a recording (Azure Kinect JSON, Kinect v2 CSV, …)")
    p.add_argument("--json", action="store_true", help='print {"frames": [{"t", "right_upper_arm", …}]}')
    p.add_argument("--format", default=None, help="recording format (default: sniffed)")
    p.add_argument("--smooth", type=_width, default=1, metavar="FRAMES",
                   help="majority-filter width [frames] (the encoder stores 5; default 1 = per frame)")
    p.add_argument("--no-filter", action="store_true", help="skip the possible-posture table")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfo_bt.encoder.posture import SEGMENTS, PostureEncoder
    from lfo_bt.encoder.recording import read_recording
    from lfo_bt.model.posture import direction_matrix

    demo = read_recording(args.recording, fmt=args.format)
    idx = PostureEncoder(smooth_frames=args.smooth, filter_table=not args.no_filter).codes(demo)
    codes, _ = direction_matrix()
    t = demo.times()
    rows = [{"t": round(float(t[i]), 4), **{s.value: codes[idx[i, k]].value for k, s in enumerate(SEGMENTS)}}
            for i in range(len(t))]
    if args.json:
        json.dump({"frames": rows}, sys.stdout)
        sys.stdout.write("\n")
        return 0
    names = [s.value for s in SEGMENTS]
    print(f"{'t [s]':>8}  " + "  ".join(f"{n:<20}" for n in names))
    for r in rows:
        print(f"{r['t']:8.3f}  " + "  ".join(f"{r[n]:<20}" for n in names))
    return 0
