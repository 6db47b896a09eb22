"""Recording format ``video``: any clip OpenCV reads, through MediaPipe and CSRT, into a
:class:`~lfo_bt.model.demonstration.Demonstration`.

The reader is the only place that knows it is looking at pixels.  It produces what the Kinect
readers produce — the Azure Kinect joint set in metres, object tracks, time stamps and a
confidence per joint and frame — and keeps the per-frame perception for the overlay and for
the contact-based grasp detector (:class:`VideoGraspDetector`), which the encoder uses
instead of the Kinect's 3-D distance test: in one camera's image, contact is what can be
seen; distance is not.

Gaps are gaps: a joint MediaPipe did not find is NaN, gets confidence 0 and is interpolated
by :func:`~lfo_bt.encoder.recording.assemble_demonstration` with one line in ``repairs``;
nothing is ever set to zero.  Unlike a depth camera's, a video's body detections drop for
seconds (the pose is found in 16–90 % of the frames of the SRTI clips, the person being
half out of the picture), so the reader lets the assembly bridge gaps of any length — each
is listed, and its frames carry confidence 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo_bt.encoder.grasp import GraspEvents
from lfo_bt.encoder.recording import assemble_demonstration
from lfo_bt.encoder.segment import HandTrajectory, Target
from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import Demonstration, Instruction, ObjectTrack
from lfo_bt.model.environment import EnvironmentModel
from plugins.video.camera import Camera, default_camera, load_camera
from plugins.video.contact import ContactEvents, contact_events
from plugins.video.geometry import POSE_TO_AZURE, SHOULDER_WIDTH_M, TablePlane, find_table, world_rotation
from plugins.video.hands import PALM, HandTrack, hand_tracks, translation_from_landmarks
from plugins.video.objects import GraspCue, ObjectTrack2D, first_closing, manipulating_hand, track_object
from plugins.video.perception import PROCESS_RATE_HZ, Perception, Progress, open_video, perceive
from plugins.video.signals import fill_gaps, median_filter

__all__ = ["VideoReader", "VideoAnalysis", "VideoGraspDetector", "VIDEO_SUFFIXES"]

VIDEO_SUFFIXES = (".mp4", ".webm", ".avi", ".mov", ".mkv", ".m4v")
_JOINTS = ["PELVIS", "SPINE_NAVEL", "SPINE_CHEST", "NECK", "SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT",
           "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT", "HIP_LEFT", "HIP_RIGHT", "HEAD"]
_POSE_HAND = {"left": [15, 17, 19, 21], "right": [16, 18, 20, 22]}
#: The hand's depth is median-filtered over ± this long [s]: MediaPipe's hand model gives it to a
#: few centimetres frame to frame, where the image plane is good to a pixel — so a short lift or
#: set-down reads as the image shows it (up or down), not as a depth flicker.
DEPTH_SMOOTH_S = 0.5


@dataclass
class VideoAnalysis:
    """Everything the reader saw in one clip (for the detector, the overlay, the report)."""

    per: Perception
    camera: Camera
    hands: dict[str, HandTrack]
    manipulating: str
    cue: GraspCue
    obj: ObjectTrack2D
    contact: ContactEvents
    table: TablePlane | None
    object_name: str
    scale_note: str
    up_note: str
    notes: list[str] = field(default_factory=list)

    def figures(self) -> dict:
        """Per-clip numbers for the report and the benchmark."""
        return {
            "frames": int(self.per.n),
            "person_frames": int(self.per.pose_found().sum()),
            "hand_frames": int(self.hands[self.manipulating].found.sum()),
            "grasp_frame": int(self.per.index[self.contact.grasp]),
            "release_frame": int(self.per.index[self.contact.release]),
            "release_inferred": bool(self.contact.inferred_release),
        }


class VideoReader:
    """Reads a video file; ``configure`` returns a reader with the command line's options."""

    name = "video"

    def __init__(self, camera: str | None = None, object_name: str | None = None,
                 object_box: tuple[float, float, float, float] | None = None, instruction: str | None = None,
                 rate_hz: float = PROCESS_RATE_HZ, progress: Progress | None = None):
        self.camera_file, self.object_name, self.object_box = camera, object_name, object_box
        self.instruction, self.rate_hz, self.progress = instruction, rate_hz, progress
        self.analyses: dict[str, VideoAnalysis] = {}

    def configure(self, **options) -> "VideoReader":
        keep = {k: v for k, v in options.items() if k in ("camera", "object_name", "object_box", "instruction",
                                                           "rate_hz", "progress") and v is not None}
        return VideoReader(**{**dict(camera=self.camera_file, object_name=self.object_name, object_box=self.object_box,
                                     instruction=self.instruction, rate_hz=self.rate_hz, progress=self.progress), **keep})

    def sniff(self, path: Path) -> bool:
        return path.suffix.lower() in VIDEO_SUFFIXES

    # -- reading -------------------------------------------------------------------------------------
    def read(self, path: Path, environment: EnvironmentModel | None) -> Demonstration:
        src = str(path)
        info = open_video(Path(path), self.rate_hz)
        if not (64 <= info.width <= 4096 and 64 <= info.height <= 4096):
            raise BadInput(src, f"frame size {info.width}×{info.height} px is outside what the reader handles")
        cam = load_camera(self.camera_file, (info.width, info.height)) if self.camera_file else \
            default_camera(info.width, info.height)
        text = self._instruction(Path(path))
        per = perceive(info, self.progress)
        if not per.pose_found().any():
            raise BadInput(src, f"no person found: MediaPipe Pose finds no body in any of the {per.n} processed frames")
        hands = hand_tracks(per)
        manip = manipulating_hand(per, hands)
        cue = first_closing(per, manip)
        obj = track_object(per, manip, cue, self.object_box, self.progress)
        ev = contact_events(per, manip, obj, cue)
        table = find_table(per, cam)
        name = self.object_name or _first_noun(text) or "object"
        an = VideoAnalysis(per, cam, hands, manip.side, cue, obj, ev, table, name, "", "")
        demo = self._demonstration(src, an, text, environment)
        self.analyses[src] = an
        return demo

    def _instruction(self, path: Path) -> str:
        if self.instruction is not None:
            return self.instruction
        side = path.with_name(path.name + ".instruction.txt")
        if side.exists():
            try:
                return side.read_text().strip()
            except (OSError, UnicodeDecodeError) as exc:
                raise BadInput(str(side), f"cannot read the instruction: {exc}") from exc
        return ""

    def _demonstration(self, src: str, an: VideoAnalysis, text: str, env: EnvironmentModel | None) -> Demonstration:
        per, ev = an.per, an.contact
        K = an.camera.scaled(*per.info.size_px).K
        N = per.n
        # hands in the camera frame: MediaPipe's metric hand, translated onto its image
        hand_c: dict[str, np.ndarray] = {}
        wrist_c: dict[str, np.ndarray] = {}
        hand_conf: dict[str, np.ndarray] = {}
        for side, tr in an.hands.items():
            L = tr.camera_positions(K)
            palm = L[:, PALM].mean(axis=1)
            z = median_filter(palm[:, 2], max(1, int(round(DEPTH_SMOOTH_S * per.info.fps / per.info.stride))))
            ok = np.isfinite(z)
            palm_px = tr.palm_px
            conf = ok.astype(float)
            if side == an.manipulating:
                palm_px = ev.palm_px  # gaps while holding: the hand moves with the object
                zf = fill_gaps(per.t, z)
                fill = ev.filled & np.isfinite(zf)
                z = np.where(fill, zf, z)
                conf = np.where(fill, 0.5, conf)
            P = _backproject(palm_px, z, K)
            hand_c[side], hand_conf[side] = P, conf
            wrist_c[side] = L[:, 0]
        # the skeleton: MediaPipe's pose world landmarks, scaled to an adult's shoulders and hung on the hand's wrist
        W = per.pose_world
        sw = np.linalg.norm(W[:, 11] - W[:, 12], axis=1)
        pose_ok = per.pose_found() & np.isfinite(sw) & (sw > 1e-3)
        if not pose_ok.any():
            raise BadInput(src, "no person found: the pose has no shoulders in any frame")
        k_s = SHOULDER_WIDTH_M / float(np.median(sw[pose_ok]))
        Wc = np.full_like(W, np.nan)
        side = an.manipulating
        wi = POSE_TO_AZURE[f"WRIST_{side.upper()}"]
        for k in np.flatnonzero(pose_ok):
            X = W[k] * k_s
            if np.all(np.isfinite(wrist_c[side][k])):
                t = wrist_c[side][k] - X[wi]
            else:
                vis = per.pose_vis[k] > 0.5
                t = translation_from_landmarks(per.pose_px[k][vis], X[vis], K) if vis.sum() >= 4 else None
            if t is not None:
                Wc[k] = X + t
        # world frame: up, the person's left, origin
        if an.table is not None:
            up_c = an.table.up_c
            an.up_note = f"table plane from the ArUco marker (seen in {an.table.seen_in} of {an.table.looked_in} checks)"
        else:
            # MediaPipe's pose world frame is not gravity-aligned when the body is half out of the
            # picture (pick-place-can: shoulders "above" the wrists upside down), so without a
            # marker the camera is taken as level: up is the image's up
            up_c = np.array([0.0, -1.0, 0.0])
            an.up_note = "up = the image's up (no table marker: the camera is taken as level)"
        left = W[:, 11] - W[:, 12]
        left = left[pose_ok & np.all(np.isfinite(left), axis=1)]
        left_c = np.median(left, axis=0) if len(left) else None
        R = world_rotation(up_c, left_c)
        origin = an.table.origin_c if an.table is not None else hand_c[side][ev.grasp]
        if not np.all(np.isfinite(origin)):
            origin = np.nanmedian(hand_c[side], axis=0)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = -R @ origin
        an.scale_note = (f"metres from MediaPipe's metric hand model (an adult hand); skeleton scaled to "
                         f"{SHOULDER_WIDTH_M:.2f} m shoulders (×{k_s:.2f})")
        # joints (T, J, 3) in the camera frame, NaN where unseen
        P = np.full((N, len(_JOINTS), 3), np.nan)
        C = np.zeros((N, len(_JOINTS)))
        vis = per.pose_vis
        for j, name in enumerate(_JOINTS):
            if name in POSE_TO_AZURE:
                i = POSE_TO_AZURE[name]
                P[:, j], C[:, j] = Wc[:, i], np.where(np.isfinite(Wc[:, i, 0]), np.clip(vis[:, i], 0.05, 1.0), 0.0)
        hips = (Wc[:, 23] + Wc[:, 24]) / 2
        neck = (Wc[:, 11] + Wc[:, 12]) / 2
        cpose = np.where(np.isfinite(hips[:, 0]), np.clip(np.minimum(vis[:, 23], vis[:, 11]), 0.05, 1.0), 0.0)
        for name, a in (("PELVIS", 0.0), ("SPINE_NAVEL", 1 / 3), ("SPINE_CHEST", 2 / 3), ("NECK", 1.0)):
            j = _JOINTS.index(name)
            P[:, j] = hips + a * (neck - hips)
            C[:, j] = cpose
        for s in ("left", "right"):
            j = _JOINTS.index(f"HAND_{s.upper()}")
            h = hand_c[s]
            ph = Wc[:, _POSE_HAND[s]].mean(axis=1)
            use_pose = ~np.isfinite(h[:, 0]) & np.isfinite(ph[:, 0])
            P[:, j] = np.where(use_pose[:, None], ph, h)
            C[:, j] = np.where(use_pose, 0.3, hand_conf[s])
        for j in range(len(_JOINTS)):
            if not np.isfinite(P[:, j, 0]).any():
                raise BadInput(src, f"no person found: {_JOINTS[j]} is never seen (pose found in "
                                    f"{int(per.pose_found().sum())} of {N} processed frames)")
        # the object: the box centre at the hand's depth when held (before: at contact; after: at let-go)
        zh = fill_gaps(per.t, hand_c[side][:, 2])
        zk = zh.copy()
        zk[:ev.contact] = zh[ev.contact]
        zk[ev.let_go + 1:] = zh[ev.let_go]
        Oc = _backproject(fill_gaps(per.t, an.obj.center), zk, K)
        Ow = Oc @ R.T + T[:3, 3]
        t = per.t - per.t[0]
        track = ObjectTrack(name=an.object_name, t=t.tolist(), positions=[tuple(map(float, p)) for p in Ow])
        an.notes = [an.scale_note, an.up_note, f"object: {an.obj.source}",
                    f"handedness un-mirrored: the manipulating hand is the person's {side}"]
        if ev.inferred_release:
            an.notes.append(f"release inferred at the last frame ({int(per.index[-1])}): the clip ends while the "
                            f"{an.object_name} is held")
        return assemble_demonstration(
            source=src, fmt=self.name, times_s=per.t, joint_names=list(_JOINTS), positions_camera_m=P, confidence=C,
            T_world_camera=T, camera_pose_source="estimated from the video: " + an.up_note,
            native_units="px (MediaPipe landmarks) + MediaPipe metric hand/pose landmarks",
            native_frame="OpenCV camera: x right, y down, z forward",
            instruction=Instruction(text=text), scene=env.scene if env is not None else None, objects=[track],
            max_gap_s=math.inf,
        )

    # -- what the encoder and the CLI ask of it ------------------------------------------------------
    def analysis(self, source: str) -> VideoAnalysis:
        return self.analyses[source]

    def grasp_detector(self, source: str, environment: EnvironmentModel | None) -> "VideoGraspDetector":
        return VideoGraspDetector(self.analyses[source], environment)

    def provenance_notes(self, source: str) -> list[str]:
        return list(self.analyses[source].notes)

    def write_overlay(self, source: str, out: Path, events: list[tuple[float, str]],
                      tasks: list[tuple[float, float, str]]) -> None:
        from plugins.video.overlay import write_overlay

        write_overlay(self.overlay_data(source, events, tasks), out)

    def overlay_data(self, source: str, events, tasks):
        from plugins.video.overlay import OverlayData

        an = self.analyses[source]
        return OverlayData(an.per, an.hands, an.manipulating, an.obj, an.contact.in_contact, list(events), list(tasks))


class VideoGraspDetector:
    """Grasp and release from image contact (:mod:`plugins.video.contact`), as GraspEvents."""

    def __init__(self, analysis: VideoAnalysis, environment: EnvironmentModel | None):
        self.an, self.environment = analysis, environment

    def detect(self, demo: Demonstration) -> GraspEvents:
        an, ev = self.an, self.an.contact
        tr = demo.objects[0] if demo.objects else None
        if tr is None:
            raise BadInput(demo.sensor.source, "the video's object track is missing")
        kind = "object"
        if self.environment is not None and any(a.name == tr.name for a in self.environment.articulations):
            kind = "articulation"
        pos = np.asarray(tr.positions, float)
        target = Target(name=tr.name, kind=kind, attributes={}, positions=pos)
        hand = HandTrajectory.from_demo(demo, an.manipulating)
        closest = float(np.min(np.linalg.norm(hand.p - pos, axis=1)))
        return GraspEvents(target, hand, ev.grasp, ev.release, (ev.contact, max(ev.contact, ev.lift_off - 1)),
                           (ev.set_down, ev.let_go), closest)


def _backproject(px: np.ndarray, z: np.ndarray, K: np.ndarray) -> np.ndarray:
    out = np.full((len(px), 3), np.nan)
    out[:, 0] = (px[:, 0] - K[0, 2]) / K[0, 0] * z
    out[:, 1] = (px[:, 1] - K[1, 2]) / K[1, 1] * z
    out[:, 2] = z
    return out


def _first_noun(text: str) -> str | None:
    from lfo_bt.encoder.binding import noun_phrases

    phrases = noun_phrases(text)
    return phrases[0][-1] if phrases else None
