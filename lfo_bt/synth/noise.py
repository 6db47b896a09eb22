"""What a body tracker does to a clean skeleton: jitter, dropouts, swapped and flipped joints.

The synthetic demonstrator renders the person exactly, then passes the skeleton through
this model so the encoder meets what Azure Kinect body tracking really delivers:

* **jitter** — temporally correlated (AR(1), ρ = 0.6) Gaussian noise on every joint;
* **dropouts** — a joint reported with confidence NONE for a few frames (its position
  frozen at the last good value, as the SDK does), and now and then a frame with no body;
* **swaps** — left and right wrist+hand exchanged for a few frames;
* **flips** — an elbow reflected through the shoulder–wrist line for a few frames.

Every event is short (≤ 6 frames at 30 Hz, under the reader's 0.25 s repair limit):
longer ones are a different failure, tested on their own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["NoiseLevel", "NOISE_LEVELS", "apply_tracker_noise"]


@dataclass(frozen=True)
class NoiseLevel:
    """Rates are per frame; ``jitter_m`` is the standard deviation [m]."""

    name: str
    jitter_m: float
    dropout_rate: float
    body_loss_rate: float
    swap_rate: float
    flip_rate: float
    max_event_frames: int


NOISE_LEVELS: dict[str, NoiseLevel] = {
    "none": NoiseLevel("none", 0.0, 0.0, 0.0, 0.0, 0.0, 0),
    "nominal": NoiseLevel("nominal", 0.004, 0.003, 0.002, 0.002, 0.002, 3),
    "high": NoiseLevel("high", 0.010, 0.010, 0.006, 0.006, 0.006, 6),
}

_ARM_SWAP = ("WRIST", "HAND", "HANDTIP", "THUMB")


def apply_tracker_noise(P: np.ndarray, names: list[str], level: NoiseLevel,
                        rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Noisy copy of clean joints ``P`` (T, J, 3) [m, world].

    Returns ``(positions, confidence_level (T, J) ints 0..3, body_present (T,) bool, events)``;
    ``events`` lists what was done, for the ground-truth file.
    """
    T, J, _ = P.shape
    Q = P.copy()
    conf = np.full((T, J), 2, dtype=int)
    body = np.ones(T, bool)
    events: list[str] = []
    if level.jitter_m > 0:
        e = rng.normal(0.0, level.jitter_m, size=(T, J, 3))
        for t in range(1, T):
            e[t] = 0.6 * e[t - 1] + 0.8 * e[t]
        Q += e
    if level.max_event_frames == 0:
        return Q, conf, body, events
    idx = {n: i for i, n in enumerate(names)}

    def length() -> int:
        return int(rng.integers(1, level.max_event_frames + 1))

    margin = 3  # keep the first and last frames clean so every gap has two neighbours
    busy = np.zeros(J, int)  # per joint: no new event before this frame (events never merge)
    cool = 2 * level.max_event_frames + 4

    def free(js: list[int], t: int) -> bool:
        return all(busy[j] <= t for j in js)

    def take(js: list[int], t: int, n: int) -> None:
        for j in js:
            busy[j] = t + n + cool

    everyone = list(range(J))
    for t in range(margin, T - margin):
        if rng.random() < level.body_loss_rate and free(everyone, t):
            n = min(length(), T - margin - t)
            body[t:t + n] = False
            take(everyone, t, n)
            events.append(f"no body in frames {t}..{t + n - 1}")
        for j in range(J):
            if rng.random() < level.dropout_rate and free([j], t):
                n = min(length(), T - margin - t)
                Q[t:t + n, j] = Q[t - 1, j]
                conf[t:t + n, j] = 0
                take([j], t, n)
                events.append(f"{names[j]} dropped in frames {t}..{t + n - 1}")
        swap = [idx[f"{part}_{s}"] for part in _ARM_SWAP for s in ("LEFT", "RIGHT")]
        if rng.random() < level.swap_rate and free(swap, t):
            n = min(length(), T - margin - t)
            for part in _ARM_SWAP:
                a, b = idx[f"{part}_LEFT"], idx[f"{part}_RIGHT"]
                Q[t:t + n, [a, b]] = Q[t:t + n, [b, a]]
            take(swap, t, n)
            events.append(f"left/right wrist+hand swapped in frames {t}..{t + n - 1}")
        side = "LEFT" if rng.random() < 0.5 else "RIGHT"
        s, e_, w = idx[f"SHOULDER_{side}"], idx[f"ELBOW_{side}"], idx[f"WRIST_{side}"]
        if rng.random() < level.flip_rate and free([e_], t):
            n = min(length(), T - margin - t)
            for k in range(t, t + n):
                axis = Q[k, w] - Q[k, s]
                axis /= np.linalg.norm(axis)
                v = Q[k, e_] - Q[k, s]
                along = (v @ axis) * axis
                Q[k, e_] = Q[k, s] + 2 * along - v  # reflect through the shoulder–wrist line
            take([e_], t, n)
            events.append(f"{side.lower()} elbow flipped in frames {t}..{t + n - 1}")
    return Q, conf, body, events
