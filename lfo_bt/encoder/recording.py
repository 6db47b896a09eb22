"""Reading recordings: the reader protocol and the repair every reader shares.

A recording-format plugin (``plugins/azure_kinect.py``, ``plugins/kinect_v2.py``…) parses
its sensor's native file into plain arrays — times, joint positions in the camera frame
with NaN where a joint is missing, per-joint confidence — and hands them to
:func:`assemble_demonstration`, which applies the camera-to-world transform and decides,
in one place for every sensor, what is repairable:

* a frame with no body, an untracked joint, a NaN: filled by linear interpolation in time
  when the gap is short (≤ :data:`MAX_GAP_S`), held at the ends of the clip;
* a joint that jumps away and back within a few frames (a body tracker swapping
  left and right, or flipping an elbow) is treated as missing and filled the same way;
* anything longer is refused with :class:`~lfo_bt.errors.BadInput` naming the file, the
  frame and the joint: the encoder would otherwise read postures that nobody made.
"""

from __future__ import annotations

import json
from pathlib import Path
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import (
    AZURE_KINECT_JOINTS,
    BODY_JOINTS,
    Demonstration,
    Instruction,
    ObjectTrack,
    SensorInfo,
    SkeletonFrame,
)
from lfo_bt.model.environment import EnvironmentModel

__all__ = [
    "RecordingReader",
    "MAX_GAP_S",
    "OUTLIER_M",
    "camera_pose",
    "assemble_demonstration",
    "recording_formats",
    "read_recording",
]

#: Longest gap in a joint's track the reader fills by interpolation [s].
MAX_GAP_S = 0.3
#: A joint that jumps farther than this in one frame and back is an outlier [m].
OUTLIER_M = 0.12
#: Longest excursion (swap, flip) treated as an outlier rather than motion [frames].
MAX_EXCURSION_FRAMES = 8


@runtime_checkable
class RecordingReader(Protocol):
    """What a recording-format plugin registers (``register(name, reader)``)."""

    def sniff(self, path: Path) -> bool:
        """Whether ``path`` looks like this format (cheap: extension and first bytes)."""
        ...

    def read(self, path: Path, environment: EnvironmentModel | None) -> Demonstration:
        """Parse ``path`` into a demonstration; raise ``BadInput`` naming file and place."""
        ...


def camera_pose(path: Path, embedded: list[list[float]] | None) -> tuple[np.ndarray, str]:
    """The camera-to-world transform (4×4, metres) of a recording, and where it came from.

    Looked up in order: the recording's own ``lfo_bt.T_world_camera`` extension field (the
    synthesizer writes it; a calibrated rig can too), a sidecar ``<file>.camera.json`` with
    the same key, else the identity — positions then stay in the camera frame, which is
    enough for postures (the body frame is built from the joints) but not for world-frame
    skill parameters.
    """
    if embedded is not None:
        return _check_pose(np.asarray(embedded, float), str(path), "lfo_bt.T_world_camera"), "recording"
    side = path.with_name(path.name + ".camera.json")
    if side.exists():
        try:
            data = json.loads(side.read_text())
            return _check_pose(np.asarray(data["T_world_camera"], float), str(side), "T_world_camera"), str(side)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise BadInput(str(side), f"T_world_camera: {exc}") from exc
    return np.eye(4), "identity"


def _check_pose(T: np.ndarray, source: str, where: str) -> np.ndarray:
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise BadInput(source, [(where, "need a finite 4×4 matrix")])
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-3) or np.linalg.det(R) < 0:
        raise BadInput(source, [(where, "rotation part is not a proper rotation")])
    return T


def _excursions(x: np.ndarray, valid: np.ndarray, jump: float, max_len: int) -> np.ndarray:
    """Frames where one joint's track leaves and comes back within ``max_len`` frames.

    A body tracker swapping left and right, or flipping an elbow, moves a joint by tens of
    centimetres in one frame and back again a few frames later; a hand never does (peak
    speeds of 2–3 m/s are under 0.1 m per frame at 30 Hz).  A jump over ``jump`` [m] that a
    later jump undoes — the track returns to where it left, give or take the motion in
    between — marks the frames in between.  Speed-independent, unlike a running median,
    so fast waves and wiping strokes are left alone.
    """
    T = len(x)
    out = np.zeros(T, bool)
    good = np.flatnonzero(valid)
    if good.size < 3:
        return out
    steps = np.linalg.norm(np.diff(x[good], axis=0), axis=1)
    spikes = np.flatnonzero(steps > jump)  # jump between good[k] and good[k+1]
    used = -1
    for a in spikes:
        if a <= used:
            continue
        before = x[good[a]]
        for b in spikes[spikes > a]:
            if good[b + 1] - good[a + 1] > max_len:
                break
            after = x[good[b + 1]]
            if np.linalg.norm(after - before) < jump * 0.5 + 0.03 * (good[b + 1] - good[a]):
                out[good[a + 1]:good[b + 1]] = True
                used = b
                break
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index runs where ``mask`` is True."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def assemble_demonstration(
    *,
    source: str,
    fmt: str,
    times_s: np.ndarray,
    joint_names: list[str],
    positions_camera_m: np.ndarray,
    confidence: np.ndarray,
    T_world_camera: np.ndarray,
    camera_pose_source: str,
    native_units: str,
    native_frame: str,
    instruction: Instruction,
    scene: str | None,
    objects: list[ObjectTrack] | None = None,
    place: Callable[[int], str] | None = None,
    max_gap_s: float = MAX_GAP_S,
) -> Demonstration:
    """Validate, repair and convert one recording's arrays into a :class:`Demonstration`.

    ``positions_camera_m`` is (T, J, 3) in metres in the camera frame, NaN where a joint
    is missing; ``confidence`` (T, J) in [0, 1], 0 meaning not tracked.  ``place``
    names frame ``i`` in messages (default ``frames[i]``; a CSV reader says ``line i+1``).
    ``max_gap_s`` is the longest gap bridged (a video reader, whose body detections drop for
    seconds, passes ``math.inf``: every gap is then interpolated, listed in ``repairs`` and
    left at confidence 0).
    """
    where = place or (lambda i: f"frames[{i}]")
    t = np.asarray(times_s, float)
    if t.size == 0:
        raise BadInput(source, "empty recording: no frames")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise BadInput(source, [(where(int(bad[0])), "timestamp is not a finite number")])
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise BadInput(
            source,
            [(where(i), f"timestamp {t[i]:.6f} s is not after the previous frame's {t[i - 1]:.6f} s "
              "(timestamps out of order)")],
        )
    missing = [j for j in BODY_JOINTS if j not in joint_names]
    if missing:
        raise BadInput(source, f"not a body: the joint set lacks {', '.join(missing)} "
                               f"(got {', '.join(joint_names[:8])}{'…' if len(joint_names) > 8 else ''})")
    unknown = [j for j in joint_names if j not in AZURE_KINECT_JOINTS]
    if unknown:
        raise BadInput(source, f"not a body: unknown joints {', '.join(unknown)}")

    P = np.array(positions_camera_m, float)  # (T, J, 3)
    C = np.array(confidence, float)
    P[C <= 0] = np.nan
    C[~np.all(np.isfinite(P), axis=2)] = 0.0
    P[C <= 0] = np.nan
    # camera → world, once
    P = P @ T_world_camera[:3, :3].T + T_world_camera[:3, 3]

    repairs: list[str] = []
    T = t.size
    for j, name in enumerate(joint_names):
        out = _excursions(P[:, j], np.isfinite(P[:, j, 0]), OUTLIER_M, MAX_EXCURSION_FRAMES)
        if out.any():
            repairs.append(f"{name}: {int(out.sum())} frame(s) jumped > {OUTLIER_M} m and back (tracker swap or "
                           "flip), treated as missing")
            P[out, j] = np.nan
            C[out, j] = 0.0

    rate = 1.0 / float(np.median(np.diff(t))) if T > 1 else 30.0
    keep = np.ones(len(joint_names), bool)
    body_idx = [joint_names.index(j) for j in BODY_JOINTS]
    no_body = ~np.any(np.isfinite(P[:, body_idx, 0]), axis=1)
    for a, b in _runs(no_body):
        dur = (t[min(b, T - 1)] - t[max(a - 1, 0)]) if T > 1 else 0.0
        if b - a == T or dur > max_gap_s + 1e-9:
            raise BadInput(source, [(where(a), f"no body tracked in frames {a}..{b - 1} "
                                     f"(t = {t[a]:.3f}–{t[b - 1]:.3f} s), longer than the {max_gap_s} s the reader "
                                     "repairs")])
    for j, name in enumerate(joint_names):
        gone = ~np.isfinite(P[:, j, 0])
        if not gone.any():
            continue
        valid = np.flatnonzero(~gone)
        for a, b in _runs(gone):
            lo, hi = a - 1, b  # neighbours
            span = (t[min(hi, T - 1)] - t[max(lo, 0)]) if T > 1 else 0.0
            if valid.size == 0 or span > max_gap_s + 1e-9:
                if name in BODY_JOINTS:
                    raise BadInput(source, [(where(a), f"joint {name} missing in frames {a}..{b - 1} "
                                             f"(t = {t[a]:.3f}–{t[b - 1]:.3f} s), longer than the {max_gap_s} s "
                                             "the reader repairs")])
                keep[j] = False
                repairs.append(f"{name}: dropped (missing in frames {a}..{b - 1})")
                break
        if not keep[j]:
            continue
        for k in range(3):
            P[gone, j, k] = np.interp(t[gone], t[valid], P[valid, j, k])
        repairs.append(f"{name}: {int(gone.sum())} frame(s) interpolated")

    names = [n for n, k in zip(joint_names, keep) if k]
    idx = np.flatnonzero(keep)
    Pk, Ck = P[:, idx], np.clip(C[:, idx], 0.0, 1.0)
    t0 = t[0]
    frames = [
        SkeletonFrame.model_construct(
            t=float(t[i] - t0),
            joints={n: (float(x), float(y), float(z)) for n, (x, y, z) in zip(names, Pk[i].tolist())},
            confidence=dict(zip(names, Ck[i].tolist())),
        )
        for i in range(T)
    ]
    sensor = SensorInfo(
        format=fmt, source=source, rate_hz=rate, native_units=native_units, native_frame=native_frame,
        T_world_camera=T_world_camera.tolist(), camera_pose_source=camera_pose_source,
    )
    demo = Demonstration.model_construct(
        schema_version="1.0", instruction=instruction, scene=scene, sensor=sensor, frames=frames,
        objects=list(objects or []), repairs=repairs,
    )
    demo._cache["t"] = t - t0
    for n, j in zip(names, range(len(names))):
        demo._cache[("p", n)] = Pk[:, j].copy()
    return demo


def recording_formats() -> dict[str, RecordingReader]:
    """Registered recording formats by name (through the plugin registry)."""
    try:
        from lfo_bt.plugins import get_registry
    except ImportError:  # the registry is not there yet: load the entry points ourselves
        return _entry_point_formats()
    return dict(get_registry().recording_formats)


def _entry_point_formats() -> dict[str, RecordingReader]:
    from importlib.metadata import entry_points

    found: dict[str, RecordingReader] = {}
    for ep in entry_points(group="lfo_bt"):
        try:
            mod = ep.load()
        except Exception:  # a broken plugin is skipped, not fatal
            continue
        hook = getattr(mod, "lfo_bt_register_recording_formats", None)
        if hook is not None:
            hook(register=lambda name, reader: found.setdefault(name, reader))
    return found


def read_recording(path: str | Path, environment: EnvironmentModel | None = None,
                   fmt: str | None = None) -> Demonstration:
    """Read any supported recording: ``fmt`` names the format, else each reader sniffs."""
    p = Path(path)
    if not p.exists():
        raise BadInput(str(p), "no such file")
    formats = recording_formats()
    if fmt is not None:
        if fmt not in formats:
            from lfo_bt.errors import UnknownPlugin

            raise UnknownPlugin("recording format", fmt, list(formats))
        return formats[fmt].read(p, environment)
    for reader in formats.values():
        if reader.sniff(p):
            return reader.read(p, environment)
    raise BadInput(str(p), f"not a recording in any known format ({', '.join(sorted(formats)) or 'none'})")
