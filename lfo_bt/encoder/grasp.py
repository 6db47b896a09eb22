"""The grasp and release detector (paper Sec. IV-A): verbal focus of attention.

The instruction names the target ("the red *cup*", "the *fridge*"); the environment model
says what that is (a free object or an articulation's handle); the RGB-D side's object
track, or the handle's area, says where it is.  The manipulating hand is the one that
comes to it.  A person grasping or releasing holds the hand still for a moment, so

* the **grasp** is the middle of the first pause (hand speed under :data:`PAUSE_SPEED`)
  the hand makes within :data:`GRASP_RADIUS` of the target;
* the **release** is the middle of the last pause before the hand leaves the target for
  good (farther than :data:`GRASP_RADIUS` again), or — without an object track — the last
  pause away from where the hand rests at the end.

The middle of a pause, not its edges: a speed threshold crosses early at the start of a
pause and late at its end by the same amount, so the middle is unbiased.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from lfo_bt.encoder.segment import HandTrajectory, Target
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import Demonstration
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["GraspEvents", "GraspDetector", "PAUSE_SPEED", "GRASP_RADIUS", "MIN_PAUSE_S"]

#: A hand slower than this is pausing [m/s].
PAUSE_SPEED = 0.10
#: A hand closer than this to the target's tracked point is at it [m].
GRASP_RADIUS = 0.10
#: Shortest pause that counts as one [s].
MIN_PAUSE_S = 0.12
#: Without a track: a grasp pause is at least this far from where the hand started [m].
_REACH_MIN = 0.15
_WORD = re.compile(r"[a-z]+")


@dataclass(frozen=True)
class GraspEvents:
    """What the detector found."""

    target: Target
    hand: HandTrajectory
    grasp_frame: int
    release_frame: int
    grasp_pause: tuple[int, int]  #: first and last frame of the pause at the grasp
    release_pause: tuple[int, int]
    closest_m: float  #: closest approach of the manipulating hand to the target [m]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive [start, stop] runs where ``mask`` holds."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return [(int(a), int(b) - 1) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1))]


class GraspDetector:
    """Finds the target, the manipulating hand, and the grasp and release frames."""

    def __init__(self, environment: EnvironmentModel | None):
        self.environment = environment

    # -- the target (verbal half) ------------------------------------------------------------
    def target(self, demo: Demonstration) -> Target:
        """The object or articulation the instruction names; else the one the hands go to."""
        words = set(_WORD.findall(demo.instruction.text.lower()))
        env = self.environment
        named: list[tuple[str, str, dict[str, str]]] = []
        if env is not None:
            for o in env.objects:
                if set(o.name.lower().split("-")) & words:
                    named.append((o.name, "object", {k: v for k, v in o.attributes.items() if v.lower() in words}))
            for a in env.articulations:
                if set(a.name.lower().split("-")) & words:
                    named.append((a.name, "articulation", {}))
        if not named:
            for tr in demo.objects:  # no environment, or nothing named: the tracked objects
                if set(tr.name.lower().split("-")) & words:
                    named.append((tr.name, "object", {}))
        if not named and demo.objects:
            # Focus of attention without a noun ("Wipe the table."): the tracked thing a hand reaches
            best = min(demo.objects, key=lambda tr: self._closest(demo, tr.name)[0])
            kind = "articulation" if env is not None and any(a.name == best.name for a in env.articulations) else "object"
            attrs: dict[str, str] = {}
            if env is not None and kind == "object":
                o = next((o for o in env.objects if o.name == best.name), None)
                attrs = {k: v for k, v in (o.attributes if o else {}).items() if v.lower() in words}
            named.append((best.name, kind, attrs))
        if not named:
            known = ([o.name for o in env.objects] + [a.name for a in env.articulations]) if env else []
            raise BadInput(demo.sensor.source, [("lfo_bt.instruction", f"{demo.instruction.text!r} names nothing the "
                                                 f"scene knows to grasp ({', '.join(known) or 'no objects'}) and no "
                                                 "object is tracked")])
        # several named (a cup *on the shelf*): the one whose track the hands come closest to
        if len(named) > 1:
            named.sort(key=lambda n: self._closest(demo, n[0])[0])
        name, kind, attrs = named[0]
        return Target(name=name, kind=kind, attributes=attrs, positions=self._positions(demo, name, kind))

    def _positions(self, demo: Demonstration, name: str, kind: str) -> np.ndarray | None:
        tr = demo.track(name)
        t = demo.times()
        if tr is not None and len(tr.t) >= 1:
            ts, P = np.asarray(tr.t), np.asarray(tr.positions)
            return np.stack([np.interp(t, ts, P[:, k]) for k in range(3)], axis=1)
        if kind == "articulation" and self.environment is not None:
            art = self.environment.articulation(name)
            c = np.asarray(self.environment.area(art.handle_area).center, float)
            return np.repeat(c[None], len(t), axis=0)
        return None

    def _closest(self, demo: Demonstration, name: str) -> tuple[float, str]:
        tr = demo.track(name)
        if tr is None:
            return float("inf"), "right"
        t = demo.times()
        P = np.stack([np.interp(t, tr.t, np.asarray(tr.positions)[:, k]) for k in range(3)], axis=1)
        best = (float("inf"), "right")
        for hand in ("right", "left"):
            d = float(np.min(np.linalg.norm(demo.positions(f"HAND_{hand.upper()}") - P, axis=1)))
            best = min(best, (d, hand))
        return best

    # -- the events (visual half) ----------------------------------------------------------------
    def detect(self, demo: Demonstration) -> GraspEvents:
        target = self.target(demo)
        hands = {h: HandTrajectory.from_demo(demo, h) for h in ("right", "left")}
        src = demo.sensor.source
        dt = float(np.median(np.diff(demo.times()))) if len(demo.frames) > 1 else 1 / 30
        min_len = max(2, int(round(MIN_PAUSE_S / dt)))
        if target.positions is not None:
            dist = {h: np.linalg.norm(tr.p - target.positions, axis=1) for h, tr in hands.items()}
            hand = min(dist, key=lambda h: float(dist[h].min()))
            d = dist[hand]
            tr = hands[hand]
            closest = float(d.min())
            if closest > GRASP_RADIUS:
                raise BadInput(src, f"the grasp never happens: the {hand} hand comes no closer than {closest:.2f} m "
                                    f"to the {target.name} (a grasp needs {GRASP_RADIUS:.2f} m)")
            pauses = [r for r in _runs(tr.speed < PAUSE_SPEED) if r[1] - r[0] + 1 >= min_len]
            at = d < GRASP_RADIUS
            grasp = next((r for r in pauses if at[r[0]:r[1] + 1].any()), None)
            if grasp is None:
                raise BadInput(src, f"the grasp never happens: the {hand} hand reaches the {target.name} but never "
                                    f"stops there (no pause under {PAUSE_SPEED} m/s)")
            # the hand leaves the target for good: after the last frame it is at it
            last_at = int(np.flatnonzero(at)[-1])
            later = [r for r in pauses if r[0] > grasp[1] and r[0] <= last_at]
            release = later[-1] if later else None
            if release is None:
                raise BadInput(src, f"the release never happens: after the grasp at t = {tr.t[grasp[0]]:.2f} s the "
                                    f"{hand} hand does not pause again at the {target.name}")
        else:
            # no track: kinematics only.  The hand that travels farther manipulates.
            path = {h: float(np.linalg.norm(np.diff(t.p, axis=0), axis=1).sum()) for h, t in hands.items()}
            hand = max(path, key=path.get)
            tr = hands[hand]
            pauses = [r for r in _runs(tr.speed < PAUSE_SPEED) if r[1] - r[0] + 1 >= min_len]
            home0, home1 = tr.p[0], tr.p[-1]
            away = [r for r in pauses
                    if np.linalg.norm(tr.p[(r[0] + r[1]) // 2] - home0) > _REACH_MIN
                    and np.linalg.norm(tr.p[(r[0] + r[1]) // 2] - home1) > _REACH_MIN]
            if len(away) < 2:
                raise BadInput(src, f"the grasp never happens: the {hand} hand does not reach out and pause "
                                    f"({len(away)} pause(s) away from rest; need a grasp and a release)")
            grasp, release = away[0], away[-1]
            closest = float("nan")
        grasp, release = self._refine(tr, grasp), self._refine(tr, release)
        g = (grasp[0] + grasp[1] + 1) // 2
        r = (release[0] + release[1] + 1) // 2
        return GraspEvents(target, tr, g, r, grasp, release, closest)

    @staticmethod
    def _refine(tr: HandTrajectory, pause: tuple[int, int]) -> tuple[int, int]:
        """Move a pause's edges to where the hand is 1 % of the adjacent movement away.

        The fixed :data:`PAUSE_SPEED` finds pauses, but a slow drawer pull spends a long
        time under it and would lend the pause its tail, and tracker jitter makes a
        resting hand's speed flicker.  Positions do neither: the edge on each side is
        where the hand comes within 1 % of that side's movement amplitude of its resting
        point — the same point of both minimum-jerk profiles, so the pause's middle is
        unbiased.  The tolerance never drops under 3 × the tracker's jitter (per axis).
        """
        p = tr.p
        T = len(p)
        dt = float(np.median(np.diff(tr.t))) if T > 1 else 1 / 30
        w = int(round(1.5 / dt))
        a, b = pause
        c = (a + b) // 2
        q = max(1, (b - a) // 4)
        rest = np.median(p[max(a, c - q):min(b, c + q) + 1], axis=0)
        d = np.linalg.norm(p - rest, axis=1)
        floor = max(3.0 * tr.jitter, 0.004)
        tol_l = max(floor, 0.01 * float(d[max(0, a - w):c + 1].max()))
        tol_r = max(floor, 0.01 * float(d[c:min(T, b + w + 1)].max()))
        lo = c
        while lo > 0 and d[lo - 1] < tol_l:
            lo -= 1
        hi = c
        while hi < T - 1 and d[hi + 1] < tol_r:
            hi += 1
        return lo, hi
