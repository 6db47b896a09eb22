"""Grasp and release from hand–object contact in the image, tolerant of detection gaps.

A monocular camera cannot measure the gap between a hand and an object, but the image can
tell when they touch: a hand landmark within :data:`~plugins.video.objects.CONTACT_HL` hand
lengths of the object's box (a hand passing in front of the object reads as contact too).
Four moments make the two events, as the encoder defines them (the middle of the pause at
the object, :mod:`lfo_bt.encoder.grasp`):

* **contact** — the hand first touches the object, in the pause where it first closes;
* **lift-off** — the hand moves on after that pause (it moves the object: the grasp pause ends);
* **set-down** — the hand comes to rest for the last time before it lets go;
* **let-go** — the hand is :data:`AWAY_HL` hand lengths from the object's centre, or it
  opened (aperture over :data:`OPEN_APERTURE`) and is :data:`OPEN_AWAY_HL` away, for
  :data:`LETGO_S` (the aperture alone is not trusted: a hand seen from behind reads open
  while it holds);
* where the object's colours stand out (:mod:`plugins.video.appearance`), they decide instead
  of the aperture: the hand has let go when it leaves a rest (within :data:`LEAVE_S`) and
  the object is seen staying where the hand rested (within :data:`STAY_HL`, nearer the rest
  than the hand); an object seen by the hand has been carried, not let go, whatever the
  aperture reads.  Rests before such a let-go within :data:`REGRIP_HL` of it are re-grips on
  the set-down object (shelf: the open hand shifts on the can 3 s before it leaves);
* the pause edges are refined by position (where the palm comes within
  :data:`REST_HL` hand lengths of where it rests), not by a speed threshold, which a slowly
  settling door keeps crossing.

grasp = middle of contact … lift-off, release = middle of set-down … let-go.  A hand never
seen letting go holds the object when the clip ends: the release is put at the last frame
and flagged as inferred.  Where the hand is lost while it holds the object (a hand hidden
behind a drawer front), it moves with the tracked object (an object moves only when held):
the hand's path in the gap is the object's, offset as when last seen.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plugins.video.hands import HandTrack
from plugins.video.objects import CONTACT_HL, GraspCue, ObjectTrack2D, PAUSE_HL_S, _gap
from plugins.video.perception import Perception
from plugins.video.signals import fill_gaps, median_filter, runs, smooth

__all__ = ["ContactEvents", "contact_events", "OPEN_APERTURE", "AWAY_HL", "LETGO_S"]

OPEN_APERTURE = 0.9  #: a grip aperture over this has let go (MediaPipe's metric hand)
AWAY_HL = 2.5  #: a hand this far from the object's box centre [hand lengths] has let go …
OPEN_AWAY_HL = 1.0  #: … and an opened hand this far
OPENS_BY = 0.1  #: … the grip opening by at least this much over how it held
LEAVE_HL = 1.5  #: a hand that moves this far from where it rested [hand lengths], its grip open, has let go
LETGO_S = 0.3  #: for at least this long [s] (or until the clip ends)
REST_HL = 0.25  #: a palm within this of its resting point [hand lengths] rests
REGRIP_HL = 0.6  #: rests before the let-go within this of its resting point [hand lengths] are re-grips of the set-down object
LEAVE_S = 1.0  #: where the object's colours are checked, the hand leaves its rest within this [s] …
STAY_HL = 1.2  #: … and the object is seen within this of where the hand rested [hand lengths], nearer it than the hand
CONTACT_LEAD_S = 0.3  #: contact counts from this long before the hand's pause at the object [s]


@dataclass
class ContactEvents:
    contact: int  #: processed-frame indices
    lift_off: int
    set_down: int
    let_go: int
    inferred_release: bool  #: the clip ended while the object was held
    in_contact: np.ndarray  #: (N,) bool, the overlay's green box
    palm_px: np.ndarray  #: (N, 2) the hand's palm, filled from the object where the hand was lost while holding it
    filled: np.ndarray  #: (N,) bool, frames whose palm was filled so

    @property
    def grasp(self) -> int:
        return (self.contact + self.lift_off) // 2

    @property
    def release(self) -> int:
        return (self.set_down + self.let_go + 1) // 2 if not self.inferred_release else self.let_go


def contact_events(per: Perception, tr: HandTrack, obj: ObjectTrack2D, cue: GraspCue) -> ContactEvents:
    N, t = per.n, per.t
    hl = cue.hand_length_px
    found = tr.found
    dist = np.full(N, np.nan)
    for k in np.flatnonzero(found & np.isfinite(obj.box[:, 0])):
        dist[k] = _gap(tr.px[k], obj.box[k]) / hl
    touching = np.nan_to_num(dist, nan=np.inf) <= CONTACT_HL
    a, b = cue.pause
    lead = int(round(CONTACT_LEAD_S * per.info.fps / per.info.stride))
    window = [k for k in range(max(0, a - lead), b + 1) if touching[k]]
    contact = window[0] if window else a
    contact = max(contact, 0)
    lift_off = b + 1 if b + 1 < N else b

    # the palm, with gaps while holding filled from the object
    palm = tr.palm_px.copy()
    filled = np.zeros(N, bool)
    centre = obj.center
    last = None
    for k in range(contact, N):
        if found[k]:
            last = k
            continue
        if last is not None and np.isfinite(centre[k, 0]) and np.isfinite(centre[last, 0]):
            palm[k] = centre[k] + (tr.palm_px[last] - centre[last])
            filled[k] = True
    ap = median_filter(tr.aperture, 1)
    away = np.nan_to_num(np.linalg.norm(palm - centre, axis=1) / hl, nan=0.0)
    opened = np.nan_to_num(ap, nan=0.0) > OPEN_APERTURE
    min_len = max(2, int(round(LETGO_S * per.info.fps / per.info.stride)))
    p = fill_gaps(t, smooth(palm, 1), None)
    sp = np.linalg.norm(np.gradient(p, t, axis=0), axis=1) / hl
    # (1) the hand leaves a rest with its grip open
    cands: list[tuple[int, int]] = []  # (let_go, set_down)
    for a0, b0 in runs(sp < PAUSE_HL_S):
        if a0 <= lift_off or b0 - a0 + 1 < min_len or b0 >= N - 1:
            continue
        rest = np.nanmedian(p[a0:b0 + 1], axis=0)
        gone = [k for k in range(b0 + 1, N) if np.linalg.norm(p[k] - rest) / hl >= LEAVE_HL]
        if not gone or not found[gone[0]]:
            continue
        stays = _stays(obj, p, rest, gone[0], t, hl)
        if stays is not None:  # the object's colours tell: it stayed at the rest, or went with the hand
            if stays and t[gone[0]] - t[b0] <= LEAVE_S:
                cands.append((b0, a0, True))
                break
            continue
        seen, seen_after = ap[a0:b0 + 1], ap[b0:gone[0] + 1]
        if not np.isfinite(seen).any() or not np.isfinite(seen_after).any():
            continue  # the grip was not seen: this rule cannot tell
        held, after = float(np.nanmedian(seen)), float(np.nanmax(seen_after))
        if after > OPEN_APERTURE and after >= held + OPENS_BY:
            cands.append((b0, a0, False))
            break
    # (2) the hand is away from the object (or opened beside it) for LETGO_S
    away = np.nan_to_num(np.linalg.norm(palm - centre, axis=1) / hl, nan=0.0)
    letgo_now = found & ((opened & (away >= OPEN_AWAY_HL)) | (away >= AWAY_HL))
    for r0, r1 in runs(letgo_now):
        to_end = not found[r1 + 1:].any()  # the clip ends (or the hand leaves it) right after
        if r0 > lift_off and (r1 - r0 + 1 >= min_len or to_end):
            rests = [r for r in runs(sp < PAUSE_HL_S) if r[1] - r[0] + 1 >= min_len and r[0] > lift_off
                     and r[0] <= r0 - 1 and r[1] >= r0 - 1 - min_len]
            cands.append((r0 - 1, rests[-1][0] if rests else r0 - 1, False))
            break
    if cands:
        let_go, set_down, seen_staying = min(cands)
        inferred = False
        first_end = let_go
        # where the object was seen staying at the let-go: the hand may have shifted on it by less than
        # REGRIP_HL between rests before (a re-grip; shelf: 0.5 hand lengths, 4 s before the let-go);
        # the set-down is the first of those rests
        final = np.nanmedian(p[set_down:let_go + 1], axis=0)
        for a0, b0 in reversed([r for r in runs(sp < PAUSE_HL_S) if seen_staying and r[1] - r[0] + 1 >= min_len
                                and r[0] > lift_off and r[1] < set_down]):
            if np.all(np.linalg.norm(p[a0:set_down + 1] - final, axis=1) / hl <= REGRIP_HL):
                set_down, first_end = a0, b0
            else:
                break
        if first_end - set_down >= 4:  # the set-down edge by position: where the palm comes to its rest
            q = max(1, (first_end - set_down) // 4)
            mid = (set_down + first_end) // 2
            rest = np.nanmedian(p[mid - q:mid + q + 1], axis=0)
            k = mid
            while k - 1 > lift_off and np.linalg.norm(p[k - 1] - rest) / hl < REST_HL:
                k -= 1
            set_down = k
    else:
        let_go, set_down, inferred = N - 1, N - 1, True
    in_contact = np.zeros(N, bool)
    in_contact[contact:let_go + 1] = True
    return ContactEvents(contact, lift_off, set_down, let_go, inferred, in_contact, palm, filled)


def _stays(obj: ObjectTrack2D, p: np.ndarray, rest: np.ndarray, gone: int, t: np.ndarray, hl: float) -> bool | None:
    """Whether the object stayed where the hand rested when the hand left it (``gone``: the first
    frame :data:`LEAVE_HL` away), seen by the object's colours once the hand is :data:`AWAY_HL`
    from the rest (or as far as it gets within :data:`LEAVE_S`): True — an object-coloured blob
    within :data:`STAY_HL` of the rest, nearer it than the hand; False — one by the hand only;
    None — the colours do not tell (no look, or no blob near either)."""
    if obj.look is None:
        return None
    win = [k for k in range(gone, len(t)) if t[k] - t[gone] <= LEAVE_S]
    far = [k for k in win if np.linalg.norm(p[k] - rest) / hl >= AWAY_HL]
    e = far[0] if far else max(win, key=lambda k: float(np.linalg.norm(p[k] - rest)))
    blobs = obj.look_blobs(e)
    if blobs is None or not len(blobs):
        return None
    d_rest = np.linalg.norm(blobs - rest, axis=1) / hl
    d_hand = np.linalg.norm(blobs - p[e], axis=1) / hl
    if np.any((d_rest <= STAY_HL) & (d_rest < d_hand)):
        return True
    if np.any(d_hand <= STAY_HL):
        return False
    return None
