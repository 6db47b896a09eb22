"""Perception noise: what a behaviour sees of the world is what a camera tracker would report.

A simulator hands the decoder the exact pose of every object and the exact joint value of
every door and drawer.  A real robot sees them through a camera and a tracker whose error is
neither zero nor white: it is biased for a whole episode (calibration, a model fitted a bit
off) and drifts slowly around that bias (lighting, occlusion by the hand).
:class:`NoisyPerception` wraps any :class:`~lfo_bt.backend.Backend` — MuJoCo, fake, hardware —
and perturbs, in every :class:`~lfo_bt.backend.WorldState` it returns, the object poses and
the articulation readings with such an error.  Everything else passes through untouched.

The error model (docs/perception-noise.md), per object and per coordinate (x, y, z of the
position; the three components of an orientation error rotation vector, world frame) and
per articulation:

    e(t) = b + x(t),      b ~ N(0, σ²/2) drawn once per episode (reset),
    x(t+Δt) = a·x(t) + sqrt(1 − a²)·w,   a = exp(−Δt/τ),  w ~ N(0, σ²/2),   x(0) ~ N(0, σ²/2)

a first-order Gauss–Markov (Ornstein–Uhlenbeck) process of correlation time τ
(:data:`CORRELATION_TIME_S`) on top of a bias, so the stationary standard deviation of each
coordinate is σ.  σ is ``sigma_m`` [m] for positions and prismatic articulations (a drawer's
travel) and ``sigma_m / 0.1 m`` [rad] for orientations and revolute articulations (a door's
angle): a 1 cm tracker is 0.1 rad off in angle, as a 10 cm wide object seen 1 cm off at
its edge is.

Not perturbed — what the robot *feels* or knows of itself: its joints (positions,
velocities, targets), the measured palm poses (forward kinematics of those joints), the hand
contacts and contact forces, the base odometry, and what objects touch
(``object_contacts``).  Velocities (objects' ``linear_velocity``, articulations'
``velocity``) are passed through exact: a tracker's velocity is a low-passed difference
whose error is small beside its position error, and modelling it is left out.

Seeding: the error of each object and articulation is drawn from its own generator seeded
with the episode seed (the ``seed`` of :meth:`NoisyPerception.reset`, else the one given at
construction, else 0) and the entity's name, so a rerun sees the very same errors and an
object appearing later does not shift anyone else's.

Ground truth stays reachable: :meth:`NoisyPerception.true_world` (and :func:`true_world` for
any backend) is what the report's final world state and an evaluator's success criteria
read, so noise changes what the robot does, never how it is judged.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import replace
from typing import Any

import numpy as np

from lfo_bt.backend import ArticulationState, ObjectPose, WorldState

__all__ = [
    "CORRELATION_TIME_S",
    "ANGLE_PER_METRE",
    "MAX_SIGMA_M",
    "NoisyPerception",
    "with_perception_noise",
    "true_world",
    "last_true_world",
]

#: Correlation time τ of the drifting part of the error [s]: a tracker's error lives about
#: as long as what causes it (the hand occluding the object while it approaches).
CORRELATION_TIME_S = 1.0
#: Orientation / door-angle σ per metre of position σ [rad/m] (σ/0.1 m).
ANGLE_PER_METRE = 1.0 / 0.1
#: Largest σ the flag accepts [m]: beyond, "where the cup is" stops meaning anything.
MAX_SIGMA_M = 0.1
_HALF = math.sqrt(0.5)  # bias and drift each carry half the variance


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def _quat_from_rotvec(r: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = r / angle
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])


class _GaussMarkov:
    """Bias + Ornstein–Uhlenbeck drift of ``dim`` coordinates, each of stationary std ``sigma``."""

    def __init__(self, rng: np.random.Generator, sigma: np.ndarray, tau_s: float, t0: float):
        self.rng, self.sigma, self.tau_s = rng, np.asarray(sigma, float), tau_s
        self.bias = rng.normal(0.0, 1.0, self.sigma.shape) * self.sigma * _HALF
        self.drift = rng.normal(0.0, 1.0, self.sigma.shape) * self.sigma * _HALF
        self.t = t0

    def at(self, t: float) -> np.ndarray:
        """The error at time ``t`` [s]; the same value for every call at the same time."""
        dt = t - self.t
        if dt > 0.0:
            a = math.exp(-dt / self.tau_s)
            self.drift = a * self.drift + math.sqrt(1.0 - a * a) * self.rng.normal(0.0, 1.0, self.sigma.shape) * self.sigma * _HALF
            self.t = t
        return self.bias + self.drift


class NoisyPerception:
    """A backend whose :meth:`world` sees objects and articulations through a tracker's error.

    Everything not overridden here is the wrapped backend's own (attribute access is passed
    through), so it stays a :class:`~lfo_bt.backend.Backend` (and a
    :class:`~lfo_bt.backend.MobileBase` where the inner one is)."""

    _OWN = frozenset({"inner", "sigma_m", "correlation_time_s", "seed", "_errors", "_truth"})

    def __init__(self, inner: Any, sigma_m: float, seed: int | None = None, correlation_time_s: float = CORRELATION_TIME_S):
        if not (math.isfinite(sigma_m) and 0.0 <= sigma_m <= MAX_SIGMA_M):
            raise ValueError(f"perception noise σ must be within 0..{MAX_SIGMA_M:g} m, got {sigma_m!r}")
        if not (math.isfinite(correlation_time_s) and correlation_time_s > 0.0):
            raise ValueError(f"correlation time must be > 0 s, got {correlation_time_s!r}")
        object.__setattr__(self, "inner", inner)
        object.__setattr__(self, "sigma_m", float(sigma_m))
        object.__setattr__(self, "correlation_time_s", float(correlation_time_s))
        object.__setattr__(self, "seed", 0)
        object.__setattr__(self, "_errors", {})
        object.__setattr__(self, "_truth", None)
        self._restart(seed)

    # --- passing through ------------------------------------------------------------------
    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name in self._OWN:
            object.__setattr__(self, name, value)
        else:
            setattr(self.inner, name, value)

    # --- the episode ----------------------------------------------------------------------
    def _restart(self, seed: int | None) -> None:
        object.__setattr__(self, "seed", int(seed) if seed is not None else 0)
        self._errors.clear()

    def reset(self, seed: int | None = None, randomize: bool = False) -> WorldState:
        """Reset the inner backend and start a new episode of errors (new biases), seeded
        with ``seed``."""
        w = self.inner.reset(seed, randomize)
        self._restart(seed)
        return self._perceive(w)

    # --- reading the world ----------------------------------------------------------------
    def world(self) -> WorldState:
        return self._perceive(self.inner.world())

    def step(self, n: int = 1) -> WorldState:
        return self._perceive(self.inner.step(n))

    def wait(self, seconds: float) -> WorldState:
        return self._perceive(self.inner.wait(seconds))

    @property
    def perception_sigma_m(self) -> float:
        """The σ [m] of this perception's readings, as a tracker reports its uncertainty (the
        decoder's estimator, :mod:`lfo_bt.skills.estimation`, weighs readings by it)."""
        return self.sigma_m

    def true_world(self) -> WorldState:
        """The exact state (what the report and the evaluator judge), no time passes."""
        return self.inner.world()

    @property
    def last_truth(self) -> WorldState | None:
        """The exact state behind the last perceived one (no new read)."""
        return self._truth

    def _error(self, key: str, sigma: np.ndarray, t: float) -> np.ndarray:
        gm = self._errors.get(key)
        if gm is None or t < gm.t:  # a new entity, or time went back (a reset not through us)
            rng = np.random.default_rng([self.seed & 0xFFFFFFFF, zlib.crc32(key.encode())])
            gm = self._errors[key] = _GaussMarkov(rng, sigma, self.correlation_time_s, t)
        return gm.at(t)

    def _perceive(self, w: WorldState) -> WorldState:
        object.__setattr__(self, "_truth", w)
        if self.sigma_m == 0.0:
            return w
        s, s_rad = self.sigma_m, self.sigma_m * ANGLE_PER_METRE
        sig6 = np.array([s, s, s, s_rad, s_rad, s_rad])
        objects: dict[str, ObjectPose] = {}
        for name, pose in w.objects.items():
            e = self._error(f"object:{name}", sig6, w.time)
            q = _quat_mul(_quat_from_rotvec(e[3:]), np.asarray(pose.quaternion, float))
            objects[name] = ObjectPose(np.asarray(pose.position, float) + e[:3], q / np.linalg.norm(q), pose.linear_velocity)
        arts: dict[str, ArticulationState] = {}
        for name, a in w.articulations.items():
            sig = np.array([s_rad if a.kind == "revolute" else s])
            e = float(self._error(f"articulation:{name}", sig, w.time)[0])
            arts[name] = replace(a, value=float(a.value) + e)
        return replace(w, objects=objects, articulations=arts)


def with_perception_noise(backend: Any, sigma_m: float | None, seed: int | None = None,
                          correlation_time_s: float = CORRELATION_TIME_S) -> Any:
    """``backend`` seen through :class:`NoisyPerception` of ``sigma_m`` [m]; unchanged when
    ``sigma_m`` is None or 0 (so perfect perception costs nothing)."""
    if not sigma_m:
        return backend
    return NoisyPerception(backend, sigma_m, seed=seed, correlation_time_s=correlation_time_s)


def true_world(backend: Any) -> WorldState:
    """The exact world state of ``backend`` — through a :class:`NoisyPerception`, the inner
    backend's; any other backend's own :meth:`world`."""
    read = getattr(backend, "true_world", None)
    return read() if callable(read) else backend.world()


def last_true_world(backend: Any, perceived: WorldState) -> WorldState:
    """The exact state behind ``perceived`` (the last state ``backend`` returned): free for a
    backend without noise (it is ``perceived``)."""
    truth = getattr(backend, "last_truth", None) if isinstance(backend, NoisyPerception) else None
    if isinstance(truth, WorldState) and truth.time == perceived.time:
        return truth
    return perceived if not isinstance(backend, NoisyPerception) else backend.true_world()

