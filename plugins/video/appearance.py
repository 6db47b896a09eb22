"""The object's colours: did it stay where the hand let go of it, or go with the hand?

CSRT follows whatever texture fills its box.  When a hand closes over a small object, the
hand fills the box and the tracker follows the hand (shelf: it followed the wrist for 25 s,
also after the hand had left the can on the lower board), so the box cannot say whether the
object stayed behind when the hand moved off.  The object's colours can, where they stand out:

* the **look**: the object's hue × saturation histogram in its start box (the frame before
  the hand came near, the object unoccluded) over the rest of that frame's — a likelihood
  ratio; a pixel at least :data:`RATIO` times likelier in the object than in the scene has
  the object's colours;
* it is **used** only where it tells the object from its surroundings: the object's colours
  cover at least :data:`MIN_INSIDE` of the start box and at most :data:`MAX_RING` of the
  ring one box side wide around it (pick-place-can 63 % / 0 %, shelf 62 % / 3 %; a fridge
  or drawer handle against its door, 17–23 %, is not used);
* **where is the object?** the blobs of such pixels of at least :data:`MIN_AREA` of its
  start area (a hand covers part of it), nearest to a point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ObjectLook", "learn_look", "RATIO", "MIN_INSIDE", "MAX_RING", "MIN_AREA"]

H_BINS, S_BINS = 30, 32
RATIO = 16.0  #: a pixel this many times likelier in the object than in the scene has its colours
MIN_INSIDE = 0.5  #: the look is used if the object's colours fill this share of its start box …
MAX_RING = 0.05  #: … and at most this share of the ring (one box side wide) around it
MIN_AREA = 0.2  #: a blob of at least this share of the object's start area can be the object


@dataclass
class ObjectLook:
    """The object's colours (hue × saturation bins that are the object's)."""

    is_object: np.ndarray  #: (H_BINS, S_BINS) bool
    area0_px: float  #: pixels with the object's colours in the start box [px², processing size]

    def mask(self, img: np.ndarray) -> np.ndarray:
        """(H, W) bool: pixels with the object's colours."""
        import cv2

        hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
        hb = np.minimum((hsv[..., 0].astype(np.int32) * H_BINS) // 180, H_BINS - 1)
        sb = np.minimum((hsv[..., 1].astype(np.int32) * S_BINS) // 256, S_BINS - 1)
        return self.is_object[hb, sb]

    def blobs(self, mask: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """(n, 2) centroids of the object-coloured blobs large enough to be the object (a hand
        may cover most of it) [px of ``mask``]; ``scale`` = mask size / processing size."""
        import cv2

        m = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        n, _, stats, cents = cv2.connectedComponentsWithStats(m)
        keep = [i for i in range(1, n) if stats[i, 4] >= MIN_AREA * self.area0_px * scale ** 2]
        return cents[keep] if keep else np.zeros((0, 2))


def learn_look(img: np.ndarray, box: np.ndarray) -> ObjectLook | None:
    """The look of the object in ``box`` of ``img``; None where its colours do not stand out."""
    import cv2

    h, w = img.shape[:2]
    x0, y0 = int(max(0, round(box[0]))), int(max(0, round(box[1])))
    x1, y1 = int(min(w, round(box[0] + box[2]))), int(min(h, round(box[1] + box[3])))
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    inner = np.zeros((h, w), np.uint8)
    inner[y0:y1, x0:x1] = 1
    s = max(x1 - x0, y1 - y0)
    ring = np.zeros((h, w), np.uint8)
    ring[max(0, y0 - s):min(h, y1 + s), max(0, x0 - s):min(w, x1 + s)] = 1
    ring[inner > 0] = 0
    hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    fg = cv2.calcHist([hsv], [0, 1], inner, [H_BINS, S_BINS], [0, 180, 0, 256])
    bg = cv2.calcHist([hsv], [0, 1], (1 - inner).astype(np.uint8), [H_BINS, S_BINS], [0, 180, 0, 256])
    fg = fg / max(float(fg.sum()), 1.0)
    bg = (bg + 1.0) / (float(bg.sum()) + bg.size)  # one count per bin: a colour never seen is not infinitely rare
    look = ObjectLook(fg / bg >= RATIO, 0.0)
    m = look.mask(img)
    inside = float(m[inner > 0].mean())
    around = float(m[ring > 0].mean()) if ring.any() else 1.0
    if inside < MIN_INSIDE or around > MAX_RING:
        return None
    look.area0_px = float(m[inner > 0].sum())
    return look
