"""From image landmarks to metres: the camera frame, the table plane, the world frame.

**Depth and scale.**  One camera cannot measure depth; three cues give it, in this order:

* the **hand**: MediaPipe's hand world landmarks are metric (a model of an adult hand) and
  oriented like the camera, so the translation that projects them onto the image landmarks
  puts the hand in the camera frame, depth included (:mod:`plugins.video.hands`).  Every
  position the encoder uses — the palm, the object it holds — rests on this;
* the **table marker** (ArUco, ``DICT_4X4_50`` id 0, 10 cm in the SRTI recordings): its pose
  gives the table plane in metres — the world's *up* and the table frame's origin;
* the **shoulder width** (:data:`SHOULDER_WIDTH_M`, an adult's biacromial breadth) scales
  MediaPipe's pose world landmarks, whose own scale drifts when the head is out of frame
  (0.22 m shoulders on pick-place-can); the skeleton is then hung on the hand's wrist.

**World frame** (the demonstration's, before it is placed in a scene): *z* up (the table's
normal, else the image's up: the camera is taken as level), *x* the person's forward (normal of
the shoulder line, horizontal), *y* their left; origin at the marker when there is one,
else at the palm where the hand first closes.  Left/right are the person's own throughout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plugins.video.camera import Camera, Marker
from plugins.video.perception import Perception, frames

__all__ = ["SHOULDER_WIDTH_M", "TablePlane", "find_table", "world_rotation", "POSE_TO_AZURE"]

#: Biacromial breadth of an adult, the documented fallback scale of the pose skeleton [m]
#: (ANSUR II, mean of women's 36.4 cm and men's 41.6 cm, rounded).
SHOULDER_WIDTH_M = 0.39
#: Every this-many processed frames the marker is looked for (it lies still on the table).
MARKER_EVERY = 10

#: MediaPipe Pose landmark indices of the Azure Kinect joints the encoder needs (the person's own sides).
POSE_TO_AZURE = {
    "SHOULDER_LEFT": 11, "ELBOW_LEFT": 13, "WRIST_LEFT": 15,
    "SHOULDER_RIGHT": 12, "ELBOW_RIGHT": 14, "WRIST_RIGHT": 16,
    "HIP_LEFT": 23, "HIP_RIGHT": 24, "NOSE": 0, "HEAD": 0,
}


@dataclass(frozen=True)
class TablePlane:
    """The marker's pose in the camera frame: centre [m] and the table's up normal."""

    origin_c: np.ndarray
    up_c: np.ndarray
    seen_in: int  #: processed frames it was found in
    looked_in: int


def find_table(per: Perception, camera: Camera) -> TablePlane | None:
    """The table marker's median pose over the frames it is found in, or None."""
    import cv2

    marker: Marker = camera.marker or Marker()
    try:
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, marker.dictionary))
    except AttributeError:
        return None
    det = cv2.aruco.ArucoDetector(dictionary, cv2.aruco.DetectorParameters())
    s = marker.size_m / 2
    obj = np.array([[-s, s, 0], [s, s, 0], [s, -s, 0], [-s, -s, 0]], np.float32)
    K = camera.scaled(*per.info.size_px).K
    origins, normals, looked = [], [], 0
    for k, (_, img) in enumerate(frames(per.info, every=per.info.stride * MARKER_EVERY)):
        looked += 1
        corners, ids, _ = det.detectMarkers(img)
        if ids is None:
            continue
        for c, i in zip(corners, ids.ravel()):
            if int(i) != marker.marker_id:
                continue
            ok, rvec, tvec = cv2.solvePnP(obj, c.reshape(4, 2).astype(np.float32), K, None,
                                          flags=cv2.SOLVEPNP_IPPE_SQUARE)
            if not ok:
                continue
            R, _ = cv2.Rodrigues(rvec)
            n = R[:, 2]
            if n[1] > 0:  # the normal that points up in the image (−y) is the table's up
                n = -n
            origins.append(tvec.ravel())
            normals.append(n)
    if not origins:
        return None
    n = np.median(np.array(normals), axis=0)
    return TablePlane(np.median(np.array(origins), axis=0), n / np.linalg.norm(n), len(origins), looked)


def world_rotation(up_c: np.ndarray, left_c: np.ndarray | None) -> np.ndarray:
    """R_world_camera: rows are the world's forward, left, up in camera coordinates."""
    up = up_c / np.linalg.norm(up_c)
    if left_c is None or np.linalg.norm(left_c - (left_c @ up) * up) < 1e-6:
        # no person seen: they face the camera, so their forward is the camera's backward
        fwd = -np.array([0.0, 0.0, 1.0])
        fwd = fwd - (fwd @ up) * up
        fwd /= np.linalg.norm(fwd)
        left = np.cross(up, fwd)
    else:
        left = left_c - (left_c @ up) * up
        left /= np.linalg.norm(left)
        fwd = np.cross(left, up)
    return np.vstack([fwd, left, up])
