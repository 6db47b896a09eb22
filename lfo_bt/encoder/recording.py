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

from pathlib import Path
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from lfo_bt.errors import TOP_LEVEL, BadInput
from lfo_bt.fileio import read_json
from lfo_bt.model.bounds import MAX_COORDINATE_M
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
    "numbers",
    "check_in_scene",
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


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def numbers(value: Any, shape: tuple[int | None, ...], source: str, where: str, what: str) -> np.ndarray:
    """``value`` as a float array of ``shape`` (``None`` = any length), or ``BadInput`` at
    ``where`` saying ``what`` was expected.  Strict: JSON numbers only — a string ``"1"``, a
    boolean or ``null`` is refused, not coerced (numpy would turn ``"1"`` and ``true`` into 1.0)."""
    def ok(v: Any, dims: tuple[int | None, ...]) -> bool:
        if not dims:
            return _is_number(v)
        n, rest = dims[0], dims[1:]
        if not isinstance(v, list) or (n is not None and len(v) != n):
            return False
        if not rest:
            return all(_is_number(x) for x in v)
        return all(ok(x, rest) for x in v)

    if not ok(value, shape):
        got = type(value).__name__ if not isinstance(value, list) else f"a list of {len(value)}"
        raise BadInput(source, [(where, f"expected {what} (got {got})")])
    arr = np.array(value, float)
    if arr.size == 0:
        arr = arr.reshape([0 if d is None else d for d in shape])
    return arr


def camera_pose(path: Path, embedded: Any, where: str = "lfo_bt.T_world_camera") -> tuple[np.ndarray, str]:
    """The camera-to-world transform (4×4, metres) of a recording, and where it came from.

    Looked up in order: the recording's own ``lfo_bt.T_world_camera`` extension field (the
    synthesizer writes it; a calibrated rig can too), a sidecar ``<file>.camera.json`` with
    the same key, else the identity — positions then stay in the camera frame, which is
    enough for postures (the body frame is built from the joints) but not for world-frame
    skill parameters.
    """
    if embedded is not None:
        return _check_pose(embedded, str(path), where), "recording"
    side = path.with_name(path.name + ".camera.json")
    if side.exists():
        data = read_json(side)
        if not isinstance(data, dict) or "T_world_camera" not in data:
            raise BadInput(str(side), [("T_world_camera", "missing: a camera sidecar is {\"T_world_camera\": [[4×4]]}")])
        return _check_pose(data["T_world_camera"], str(side), "T_world_camera"), str(side)
    return np.eye(4), "identity"


def _check_pose(value: Any, source: str, where: str) -> np.ndarray:
    """A 4×4 rigid transform in metres, or ``BadInput`` at ``where``."""
    T = numbers(value, (4, 4), source, where, "a 4×4 matrix of numbers [m]")
    if not np.all(np.isfinite(T)):
        raise BadInput(source, [(where, "need a finite 4×4 matrix")])
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-3) or np.linalg.det(R) < 0:
        raise BadInput(source, [(where, "rotation part is not a proper rotation")])
    if not np.allclose(T[3], [0, 0, 0, 1]):
        raise BadInput(source, [(where, "last row must be [0, 0, 0, 1]")])
    d = float(np.linalg.norm(T[:3, 3]))
    if d > MAX_COORDINATE_M:
        hint = " — it looks like millimetres" if d > 100 else ""
        raise BadInput(source, [(where, f"the camera is {d:.4g} m from the world origin; T_world_camera is in metres"
                                        f"{hint}, and a camera of a scene is within {MAX_COORDINATE_M:g} m")])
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
    joints_place: str = "joint_names",
    max_gap_s: float = MAX_GAP_S,
) -> Demonstration:
    """Validate, repair and convert one recording's arrays into a :class:`Demonstration`.

    ``positions_camera_m`` is (T, J, 3) in metres in the camera frame, NaN where a joint
    is missing; ``confidence`` (T, J) in [0, 1], 0 meaning not tracked.  ``place``
    names frame ``i`` in messages (default ``frames[i]``; a CSV reader says ``line i+1``),
    ``joints_place`` where the joint set comes from.  ``max_gap_s`` is the longest gap bridged
    (a video reader, whose body detections drop for seconds, passes ``math.inf``: every gap is
    then interpolated, listed in ``repairs`` and left at confidence 0).
    """
    where = place or (lambda i: f"frames[{i}]")
    t = np.asarray(times_s, float)
    if t.size == 0:
        raise BadInput(source, [(TOP_LEVEL, "empty recording: no frames")])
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
        raise BadInput(source, [(joints_place, f"not a body: the joint set lacks {', '.join(missing)} "
                               f"(got {', '.join(joint_names[:8])}{'…' if len(joint_names) > 8 else ''})")])
    unknown = [j for j in joint_names if j not in AZURE_KINECT_JOINTS]
    if unknown:
        raise BadInput(source, [(joints_place, f"not a body: unknown joints {', '.join(unknown)}")])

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


def check_in_scene(demo: Demonstration, env: EnvironmentModel) -> None:
    """Refuse a demonstration whose positions cannot belong to ``env``'s scene.

    The pelvis (a person stands in the scene) and every object-track sample must lie within
    the scene's workspace (:meth:`EnvironmentModel.workspace`).  The usual cause is the
    camera transform (in millimetres, or of another rig), so that is where the message points.
    """
    src = demo.sensor.source
    pose = demo.sensor.camera_pose_source
    where, blame = {
        "recording": ("lfo_bt.T_world_camera", "check the recording's T_world_camera (metres, camera → world)"),
        "identity": ("", "the recording has no camera pose, so positions are in the camera frame: "
                         f"give {Path(src).name}.camera.json with T_world_camera"),
    }.get(pose, ("T_world_camera", f"check T_world_camera in {pose}"))
    if pose not in ("recording", "identity"):
        src = pose
    lo, hi = env.workspace()
    box = f"({', '.join(f'{a:.1f}' for a in lo)})–({', '.join(f'{b:.1f}' for b in hi)}) m"
    pelvis = np.median(demo.positions("PELVIS"), axis=0)
    far = env.outside(pelvis)
    if far > 0:
        raise BadInput(src, [(where, f"the person stands {far:.4g} m outside scene {env.scene!r} (pelvis at "
                                     f"({', '.join(f'{x:.4g}' for x in pelvis)}) m, the scene spans {box}); {blame}")])
    for k, tr in enumerate(demo.objects):
        d = [env.outside(p) for p in tr.positions]
        if d and max(d) > 0:
            i = int(np.argmax(d))
            raise BadInput(demo.sensor.source, [(f"lfo_bt.object_tracks[{k}].positions[{i}]",
                                                 f"{tr.name!r} is {max(d):.4g} m outside scene {env.scene!r} "
                                                 f"(the scene spans {box}); {blame}")])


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
        demo = formats[fmt].read(p, environment)
        if environment is not None:
            check_in_scene(demo, environment)
        return demo
    for reader in formats.values():
        if reader.sniff(p):
            demo = reader.read(p, environment)
            if environment is not None:
                check_in_scene(demo, environment)
            return demo
    raise BadInput(str(p), [(TOP_LEVEL, f"not a recording in any known format ({', '.join(sorted(formats)) or 'none'}); "
                                        "name one with --format")])
