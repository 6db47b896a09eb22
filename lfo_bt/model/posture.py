"""Human arm posture as the paper encodes it (Sec. III-B, Fig. 3).

Each arm segment direction (upper arm: shoulder → elbow, forearm: elbow → wrist) is
digitized to one of 26 directions on the unit sphere: 8 horizontal directions × 3 levels,
plus straight up (``place-high``) and straight down (``place-low``).  Directions live in a
*body frame* built from the spine and the shoulders, so the code does not depend on where
the camera stood.

Conventions, fixed here and nowhere else:

* body frame: ``x`` forward (normal to the plane through spine and shoulders), ``y`` to the
  demonstrator's own **left**, ``z`` up along the spine.  "left"/"right" in a code are
  always the demonstrator's own, never the camera's.
* levels sit at 45° (``high``), 90° (``middle``) and 135° (``low``) from straight up;
  azimuths every 45° from forward, counter-clockwise seen from above (forward → left).
* a vector digitizes to the direction with the largest dot product.

Digitizing removes sensor noise and lets us reject postures a human arm cannot take (a
forearm folded back through the upper arm, an upper arm crossing behind the back): see
:data:`POSSIBLE_POSTURES` and :func:`filter_implausible`.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfo_bt.model.bounds import MAX_POSTURE_FRAMES, Seconds

__all__ = [
    "HORIZONTAL_DIRECTIONS",
    "LEVELS",
    "Direction",
    "ArmSegment",
    "SEGMENT_JOINTS",
    "direction_vector",
    "direction_matrix",
    "digitize",
    "body_frame",
    "segment_vectors",
    "PostureFrame",
    "PostureSequence",
    "POSSIBLE_POSTURES",
    "is_possible",
    "filter_implausible",
]

#: The 8 horizontal directions, by azimuth from forward toward the demonstrator's left [deg].
HORIZONTAL_DIRECTIONS: dict[str, float] = {
    "forward": 0.0,
    "left-forward": 45.0,
    "left": 90.0,
    "left-backward": 135.0,
    "backward": 180.0,
    "right-backward": 225.0,
    "right": 270.0,
    "right-forward": 315.0,
}
#: Polar angle of each level, measured from straight up [deg].
LEVELS: dict[str, float] = {"high": 45.0, "middle": 90.0, "low": 135.0}


def _names() -> list[str]:
    names = [f"{d}-{lv}" for lv in ("low", "middle", "high") for d in HORIZONTAL_DIRECTIONS]
    return names + ["place-high", "place-low"]


Direction = enum.Enum(  # type: ignore[misc]
    "Direction",
    {n.replace("-", "_").upper(): n for n in _names()},
    type=str,
    module=__name__,
)
Direction.__doc__ = """One of the 26 posture directions; the value is its stable name
(``right-forward-high``, ``place-low``, …)."""


class ArmSegment(str, enum.Enum):
    """The four arm segments whose directions make a posture (Fig. 3b)."""

    RIGHT_UPPER_ARM = "right_upper_arm"
    RIGHT_FOREARM = "right_forearm"
    LEFT_UPPER_ARM = "left_upper_arm"
    LEFT_FOREARM = "left_forearm"


#: (from joint, to joint) of each segment, in the reference (Azure Kinect) joint names.
SEGMENT_JOINTS: dict[ArmSegment, tuple[str, str]] = {
    ArmSegment.RIGHT_UPPER_ARM: ("SHOULDER_RIGHT", "ELBOW_RIGHT"),
    ArmSegment.RIGHT_FOREARM: ("ELBOW_RIGHT", "WRIST_RIGHT"),
    ArmSegment.LEFT_UPPER_ARM: ("SHOULDER_LEFT", "ELBOW_LEFT"),
    ArmSegment.LEFT_FOREARM: ("ELBOW_LEFT", "WRIST_LEFT"),
}


def _angles(code: Direction) -> tuple[float, float]:
    """(polar from up, azimuth) of a code [deg]."""
    name = Direction(code).value
    if name == "place-high":
        return 0.0, 0.0
    if name == "place-low":
        return 180.0, 0.0
    horizontal, level = name.rsplit("-", 1)
    return LEVELS[level], HORIZONTAL_DIRECTIONS[horizontal]


def direction_vector(code: Direction | str, pole_offset_deg: float = 0.0) -> np.ndarray:
    """Unit vector of a code in the body frame (x forward, y left, z up).

    ``pole_offset_deg`` tilts ``place-high``/``place-low`` that many degrees forward, off the
    pole, which a decoder uses to stay clear of the IK singularity of an exactly vertical
    axis (Microsoft's robot aims at 5° / 175°).
    """
    polar, azimuth = _angles(Direction(code))
    if polar in (0.0, 180.0) and pole_offset_deg:
        polar = pole_offset_deg if polar == 0.0 else 180.0 - pole_offset_deg
    p, a = math.radians(polar), math.radians(azimuth)
    return np.array([math.sin(p) * math.cos(a), math.sin(p) * math.sin(a), math.cos(p)])


_CODES: list[Direction] = list(Direction)
_MATRIX = np.array([direction_vector(c) for c in _CODES])


def direction_matrix() -> tuple[list[Direction], np.ndarray]:
    """All codes and their unit vectors as a (26, 3) array, in the same order."""
    return list(_CODES), _MATRIX.copy()


def digitize(vector: Sequence[float] | np.ndarray) -> Direction:
    """The code whose direction has the largest dot product with ``vector`` (body frame).

    Raises ``ValueError`` for a zero or non-finite vector: a segment of zero length has no
    direction, and silently choosing one would hide a tracking failure.
    """
    v = np.asarray(vector, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-9:
        raise ValueError(f"cannot digitize {v!r}: need a finite, non-zero 3-vector")
    return _CODES[int(np.argmax(_MATRIX @ v))]


def body_frame(
    spine_base: np.ndarray,
    spine_top: np.ndarray,
    shoulder_left: np.ndarray,
    shoulder_right: np.ndarray,
) -> np.ndarray:
    """Rotation R (3×3, columns = body x/y/z in world) from spine and shoulders.

    Up runs along the spine; the forward axis is the normal of the plane that holds the
    spine and the shoulder line (Fig. 3a); left is re-orthogonalized from the shoulders.
    A world vector ``v`` has body coordinates ``R.T @ v``.
    """
    up = np.asarray(spine_top, float) - np.asarray(spine_base, float)
    across = np.asarray(shoulder_left, float) - np.asarray(shoulder_right, float)
    up /= np.linalg.norm(up)
    forward = np.cross(across, up)
    n = np.linalg.norm(forward)
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError("degenerate body frame: shoulders are parallel to the spine")
    forward /= n
    left = np.cross(up, forward)
    return np.column_stack([forward, left, up])


def segment_vectors(joints: Mapping[str, np.ndarray], frame: np.ndarray) -> dict[ArmSegment, np.ndarray]:
    """Body-frame direction (not normalized) of each arm segment from named joint positions."""
    out: dict[ArmSegment, np.ndarray] = {}
    for seg, (a, b) in SEGMENT_JOINTS.items():
        out[seg] = frame.T @ (np.asarray(joints[b], float) - np.asarray(joints[a], float))
    return out


class PostureFrame(BaseModel):
    """The four segment codes at one instant [s] of a demonstration."""

    model_config = ConfigDict(extra="forbid", use_enum_values=False)

    t: Seconds = Field(description="time since the start of the demonstration [s]")
    right_upper_arm: Direction
    right_forearm: Direction
    left_upper_arm: Direction
    left_forearm: Direction

    def code(self, segment: ArmSegment | str) -> Direction:
        return getattr(self, ArmSegment(segment).value)


class PostureSequence(BaseModel):
    """Per-frame postures of a task segment, the paper's posture skill parameter."""

    model_config = ConfigDict(extra="forbid")

    frames: list[PostureFrame] = Field(default_factory=list, max_length=MAX_POSTURE_FRAMES)

    def at(self, t: float) -> PostureFrame | None:
        """The frame in effect at time ``t`` (the last one at or before it)."""
        best = None
        for f in self.frames:
            if f.t <= t + 1e-9:
                best = f
            else:
                break
        return best if best is not None else (self.frames[0] if self.frames else None)


# --- the table of possible postures -------------------------------------------------------

#: Largest angle between the upper-arm and forearm directions a human elbow reaches [deg]
#: (flexion ~150°; a folded-back forearm beyond that is a tracking error).
ELBOW_MAX_FLEXION_DEG = 150.0


def _possible_upper_arm(side: str) -> set[Direction]:
    """Upper-arm codes a shoulder can take: not behind the back toward the other side, nor
    high behind (shoulder extension stops near 60°)."""
    other = "left" if side == "right" else "right"
    banned = {f"{other}-backward-{lv}" for lv in LEVELS} | {"backward-high", f"{other}-backward-high"}
    return {c for c in _CODES if c.value not in banned}


def _build_table() -> dict[str, dict[Direction, frozenset[Direction]]]:
    table: dict[str, dict[Direction, frozenset[Direction]]] = {}
    cos_limit = math.cos(math.radians(ELBOW_MAX_FLEXION_DEG)) - 1e-9
    for side in ("right", "left"):
        per_upper: dict[Direction, frozenset[Direction]] = {}
        for upper in _possible_upper_arm(side):
            u = direction_vector(upper)
            per_upper[upper] = frozenset(c for c in _CODES if float(u @ direction_vector(c)) >= cos_limit)
        table[side] = per_upper
    return table


#: ``POSSIBLE_POSTURES[side][upper_arm_code]`` → the forearm codes a human arm can pair with it.
POSSIBLE_POSTURES: dict[str, dict[Direction, frozenset[Direction]]] = _build_table()


def is_possible(side: str, upper_arm: Direction | str, forearm: Direction | str) -> bool:
    """Whether (upper arm, forearm) of the ``side`` arm is in the table of possible postures."""
    forearms = POSSIBLE_POSTURES[side].get(Direction(upper_arm))
    return forearms is not None and Direction(forearm) in forearms


def filter_implausible(
    side: str, upper: np.ndarray, fore: np.ndarray
) -> tuple[Direction, Direction]:
    """Digitize one arm's two segment vectors to the best *possible* code pair.

    The raw pair is kept when the table allows it; otherwise the pair with the largest summed
    dot product among the possible ones is taken — the smallest change that makes the arm
    human again.
    """
    cu, cf = digitize(upper), digitize(fore)
    if is_possible(side, cu, cf):
        return cu, cf
    un = np.asarray(upper, float) / np.linalg.norm(upper)
    fn = np.asarray(fore, float) / np.linalg.norm(fore)
    best, best_score = (cu, cf), -math.inf
    for u_code, forearms in POSSIBLE_POSTURES[side].items():
        su = float(un @ direction_vector(u_code))
        for f_code in forearms:
            s = su + float(fn @ direction_vector(f_code))
            if s > best_score:
                best, best_score = (u_code, f_code), s
    return best
