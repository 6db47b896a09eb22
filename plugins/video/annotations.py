"""What a hand annotation of a clip (``tests/data/video/annotations.json``) means, in one place
for the tests and ``benchmarks/bench_video.py``.

An annotation gives frame numbers: ``contact`` (the hand closes on the object), ``lift_off``,
``set_down`` (the object comes to rest for good) and ``let_go`` (the hand last touches it).
The grasp is the middle of the grasp pause (contact … lift-off) and the release the middle of
the release pause (set-down … let-go); a clip that ends still holding (``release_inferred``)
has its release at the last frame, ``let_go``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["annotated_times_s", "encode_argv"]


def annotated_times_s(a: Mapping[str, Any], fps: float) -> tuple[float, float]:
    """(grasp, release) times [s] of an annotation ``a`` for a clip at ``fps``."""
    grasp = (a["contact"] + a["lift_off"]) / 2 / fps
    release = a["let_go"] / fps if a.get("release_inferred") else (a["set_down"] + a["let_go"]) / 2 / fps
    return grasp, release


def encode_argv(a: Mapping[str, Any], video_dir: Path, out: Path) -> list[str]:
    """The ``lfo-bt encode`` arguments an annotated clip is encoded with (its instruction,
    bindings and camera file)."""
    argv = ["encode", str(video_dir / a["file"]), "-o", str(out), "--scene", "kitchen", "--instruction", a["instruction"]]
    for b in a["bind"]:
        argv += ["--bind", b]
    if a["camera"]:
        argv += ["--camera", str(video_dir / a["camera"])]
    return argv
