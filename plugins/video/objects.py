"""The manipulated object: found where the hand first closes, then tracked with CSRT.

Which object?  The one the hand first *closes on*: the first pause of the manipulating
hand away from where it started (slower than :data:`PAUSE_HL_S` hand lengths per second
for :data:`MIN_PAUSE_S`, at least :data:`AWAY_HL` hand lengths from its start) in which the
grip aperture drops under :data:`CLOSED_RATIO` of the open hand's.  The object's box is
centred on the grip (the palm and the thumb, index and middle fingertips), one hand
length a side, and the tracker starts on the last frame before the hand came near, where
the object is still unoccluded (objects do not move before they are grasped).  A first-
frame box (``--object-box X,Y,W,H`` in the video's pixels) overrides the search.

The tracker is OpenCV's CSRT (opencv-contrib): on pick-place-can it never lost the can,
where KCF lost it in half the frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo_bt.errors import BadInput
from plugins.video.appearance import ObjectLook, learn_look
from plugins.video.hands import HandTrack
from plugins.video.perception import Perception, Progress, frames
from plugins.video.signals import fill_gaps, median_filter, runs, smooth

__all__ = ["ObjectTrack2D", "GraspCue", "manipulating_hand", "first_closing", "track_object",
           "PAUSE_HL_S", "MIN_PAUSE_S", "AWAY_HL", "CLOSED_RATIO"]

PAUSE_HL_S = 1.0  #: a hand slower than this [hand lengths / s] pauses
MIN_PAUSE_S = 0.3
AWAY_HL = 1.5  #: a reach-out pause is this far from where the hand started [hand lengths]
CLOSED_RATIO = 0.88  #: grip aperture under this share of the open hand's is closed
TRACK_WIDTH_PX = 320  #: the tracker runs on frames this wide
CONTACT_HL = 0.3  #: a hand landmark this close to the object's box [hand lengths] touches it
HELD_APERTURE = 0.85  #: a grip aperture at most this holds (MediaPipe's metric hand, ~1 open)


@dataclass
class GraspCue:
    """Where and when the hand first closed on something."""

    pause: tuple[int, int]  #: processed-frame indices
    grip_px: np.ndarray  #: (2,) [px, processing size]
    hand_length_px: float


@dataclass
class ObjectTrack2D:
    box: np.ndarray  #: (N, 4) x, y, w, h [px, processing size]; NaN where lost
    start: int  #: processed frame the tracker started on
    source: str  #: how the first box was found
    look: ObjectLook | None = None  #: the object's colours, where they stand out (plugins.video.appearance)
    look_bits: list | None = None  #: per processed frame, the packed mask of the object's colours
    look_size: tuple[int, int] = (0, 0)  #: (width, height) of those masks [px]
    look_scale: float = 1.0  #: their size / the processing size

    def look_mask(self, k: int) -> np.ndarray | None:
        """(H, W) bool: the pixels of processed frame ``k`` with the object's colours (None: no look)."""
        if self.look is None or self.look_bits is None or self.look_bits[k] is None:
            return None
        w, h = self.look_size
        return np.unpackbits(self.look_bits[k], count=w * h).reshape(h, w).astype(bool)

    def look_blobs(self, k: int) -> np.ndarray | None:
        """(n, 2) centroids of object-coloured blobs in frame ``k`` [px, processing size]; None: no look."""
        m = self.look_mask(k)
        if m is None:
            return None
        return self.look.blobs(m, self.look_scale) / self.look_scale

    @property
    def center(self) -> np.ndarray:
        return self.box[:, :2] + self.box[:, 2:] / 2


def hand_speed(per: Perception, tr: HandTrack) -> tuple[np.ndarray, float]:
    """Image speed of the palm [hand lengths / s] (NaN where lost) and the median hand length [px]."""
    hl = float(np.nanmedian(tr.length_px))
    palm = smooth(tr.palm_px, 1)
    filled = fill_gaps(per.t, palm, 0.5)
    sp = np.linalg.norm(np.gradient(filled, per.t, axis=0), axis=1) / hl
    sp[~np.isfinite(palm[:, 0])] = np.nan
    return sp, hl


def manipulating_hand(per: Perception, tracks: dict[str, HandTrack]) -> HandTrack:
    """The hand that travels farthest in the image (hand lengths), among those seen."""
    def travel(tr: HandTrack) -> float:
        if tr.found.sum() < 3:
            return -1.0
        p = tr.palm_px[tr.found]
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum() / np.nanmedian(tr.length_px))
    best = max(tracks.values(), key=travel)
    if travel(best) < 0:
        raise BadInput(per.info.path, "no hand found: MediaPipe Hands detects a hand in "
                                      f"{max(int(t.found.sum()) for t in tracks.values())} of {per.n} processed frames")
    return best


def first_closing(per: Perception, tr: HandTrack) -> GraspCue:
    sp, hl = hand_speed(per, tr)
    ap = median_filter(tr.aperture, 2)
    found = np.flatnonzero(tr.found)
    open_level = float(np.nanpercentile(ap, 90))
    start = tr.palm_px[found[0]]
    palm = tr.palm_px
    for a, b in runs(np.nan_to_num(sp, nan=np.inf) < PAUSE_HL_S):
        if per.t[b] - per.t[a] < MIN_PAUSE_S:
            continue
        away = float(np.nanmedian(np.linalg.norm(palm[a:b + 1] - start, axis=1))) / hl
        closed = float(np.nanmedian(ap[a:b + 1])) / open_level
        if away >= AWAY_HL and closed <= CLOSED_RATIO:
            k = np.arange(a, b + 1)
            k = k[tr.found[k]]
            grip = np.nanmedian(np.concatenate([tr.px[k][:, [0, 5, 9, 13, 17]].mean(axis=1, keepdims=True),
                                                tr.px[k][:, [4, 8, 12]]], axis=1).mean(axis=1), axis=0)
            return GraspCue((a, b), grip, hl)
    raise BadInput(per.info.path, "the hand never closes on anything: no pause of the hand away from where it "
                                  f"starts with the grip closed (aperture under {CLOSED_RATIO:.0%} of the open hand's)")


def _gap(px: np.ndarray, box: np.ndarray) -> float:
    """Smallest distance from a hand landmark to the box (0 inside) [px]."""
    x, y, bw, bh = box
    dx = np.maximum(np.maximum(x - px[:, 0], px[:, 0] - (x + bw)), 0.0)
    dy = np.maximum(np.maximum(y - px[:, 1], px[:, 1] - (y + bh)), 0.0)
    return float(np.min(np.hypot(dx, dy)))


def _segment(img: np.ndarray, grip: np.ndarray, hand_length: float) -> np.ndarray | None:
    """The object's box around ``grip`` in an unoccluded frame: GrabCut in a square of
    ±1.2 hand lengths, the foreground component nearest the grip.  None if nothing stands out."""
    import cv2

    h, w = img.shape[:2]
    r = 1.2 * hand_length
    x0, y0 = int(max(0, grip[0] - r)), int(max(0, grip[1] - r))
    x1, y1 = int(min(w, grip[0] + r)), int(min(h, grip[1] + r))
    if x1 - x0 < 8 or y1 - y0 < 8:
        return None
    mask = np.zeros((h, w), np.uint8)
    bg, fg = np.zeros((1, 65)), np.zeros((1, 65))
    try:
        cv2.grabCut(img, mask, (x0, y0, x1 - x0, y1 - y0), bg, fg, 4, cv2.GC_INIT_WITH_RECT)
    except cv2.error:
        return None
    m = ((mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)).astype(np.uint8)
    n, _, stats, centres = cv2.connectedComponentsWithStats(m)
    cands = [i for i in range(1, n) if stats[i, 4] >= max(20, 0.05 * hand_length ** 2)]
    if not cands:
        return None
    i = min(cands, key=lambda i: float(np.linalg.norm(centres[i] - grip)))
    x, y, bw, bh = stats[i, :4]
    return np.array([x, y, bw, bh], float)


def track_object(per: Perception, tr: HandTrack, cue: GraspCue | None, first_box: tuple[float, ...] | None = None,
                 progress: Progress | None = None) -> ObjectTrack2D:
    """Run CSRT over the processed frames from the start box on (held before it)."""
    import cv2

    N = per.n
    img0 = None
    if first_box is not None:
        s = per.info.scale
        box0 = np.array(first_box, float) * s
        start, source = 0, "first-frame box given"
    else:
        assert cue is not None
        side = cue.hand_length_px
        box0 = np.array([cue.grip_px[0] - side / 2, cue.grip_px[1] - side / 2, side, side])
        # the last frame before the hand came within 3 hand lengths of the grip
        d = np.linalg.norm(tr.palm_px - cue.grip_px, axis=1) / side
        before = [k for k in range(cue.pause[0]) if np.isfinite(d[k]) and d[k] > 3.0]
        start = before[-1] if before else 0
        source = f"where the hand first closed (frames {int(per.index[cue.pause[0]])}–{int(per.index[cue.pause[1]])})"
        img0 = next((im for k, (_, im) in enumerate(frames(per.info)) if k == start), None)
        cut = _segment(img0, cue.grip_px, side) if img0 is not None else None
        if cut is not None:
            box0 = cut
            source += ", outlined by GrabCut"
    w, h = per.info.size_px
    box0[0] = np.clip(box0[0], 0, w - 2)
    box0[1] = np.clip(box0[1], 0, h - 2)
    box0[2] = np.clip(box0[2], 2, w - box0[0])
    box0[3] = np.clip(box0[3], 2, h - box0[1])
    out = np.full((N, 4), np.nan)
    out[:start + 1] = box0
    # CSRT costs ~70 ms a frame at 640 px: it runs on frames at most TRACK_WIDTH_PX wide
    f = min(1.0, TRACK_WIDTH_PX / w)
    tracker = None
    side0 = float(cue.hand_length_px) if cue is not None else float(max(box0[2], box0[3]))
    reinits = 0

    def new(img, box):
        t = cv2.TrackerCSRT.create() if hasattr(cv2, "TrackerCSRT") else cv2.TrackerCSRT_create()
        t.init(img, tuple(int(round(v * f)) for v in box))
        return t

    ap = tr.aperture
    look = learn_look(img0, box0) if img0 is not None else None
    bits: list[np.ndarray | None] = [None] * N
    small = (int(round(w * f)), int(round(h * f)))
    for k, (_, img) in enumerate(frames(per.info)):
        if k >= N:
            break
        if f < 1.0:
            img = cv2.resize(img, small, interpolation=cv2.INTER_AREA)
        if look is not None:
            bits[k] = np.packbits(look.mask(img))
        if k == start:
            tracker = new(img, box0)
        elif k > start and tracker is not None:
            ok, b = tracker.update(img)
            b = np.asarray(b, float) / f if ok else None
            prev = out[k - 1]
            held = (cue is not None and tr.found[k] and tr.found[k - 1] and np.isfinite(prev[0])
                    and ap[k - 1] <= HELD_APERTURE and _gap(tr.px[k - 1], prev) <= CONTACT_HL * side0)
            if held:
                # a held object moves with the hand: a box left behind is the tracker's mistake
                moved = float(np.linalg.norm(tr.palm_px[k] - tr.palm_px[k - 1]))
                box_moved = float(np.linalg.norm(b[:2] - prev[:2])) if b is not None else 0.0
                if b is None or (moved > 0.4 * side0 and box_moved < 0.25 * moved):
                    b = prev.copy()
                    b[:2] += tr.palm_px[k] - tr.palm_px[k - 1]
                    b[:2] = np.clip(b[:2], 0, [w - b[2], h - b[3]])
                    tracker = new(img, b)
                    reinits += 1
            if b is not None:
                out[k] = b
        if progress is not None:
            progress("object tracking", k + 1, N)
    if reinits:
        source += f"; moved with the hand where the tracker lost it ({reinits} restarts)"
    if look is not None:
        source += "; its colours stand out (checked at the let-go)"
    return ObjectTrack2D(out, start, source, look, bits if look is not None else None, small, f)
