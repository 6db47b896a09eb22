"""The MuJoCo backend plugin: the G1 in a simulated scene, behind :class:`lfo_bt.backend.Backend`.

Registered through the entry point ``mujoco = "plugins.mujoco_backend"`` like any
third-party backend.  The scene is compiled once per backend; a reset with other seeds
moves furniture by writing the static bodies' ``model.body_pos`` and places the free
objects through their free joints — then only physics moves anything: the robot's
position actuators, and contact.

Control: one :meth:`MujocoBackend.step` is one control period (default 125 Hz) made of
physics substeps (default 4 ms each, implicitfast, elliptic friction cones).

Mounts: ``mount="fixed"`` holds the pelvis on a stand; ``mount="mobile"`` puts it on three
force-limited base joints (:mod:`robots.g1.mjcf`) driven like the real G1's locomotion
controller: :meth:`MujocoBackend.set_base_velocity` takes (forward, left, turn), clipped to
the walking limits; every control period the command is ramped by the acceleration limits
and integrated into the base actuators' position targets, with velocity feed-forward
``ctrl = x + (kv/kp)·v`` (a position actuator's kv damps absolute velocity: without it the
base lags 41 mm at 0.3 m/s, robots/g1/NOTES.md).  Contact still pushes the base: its
actuators give at most their force limit.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Mapping
from pathlib import Path

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on headless machines

import mujoco
import numpy as np

from lfo_bt import hookimpl
from lfo_bt.backend import ArticulationState, BaseState, HandContact, HandSide, ObjectPose, WorldState, hand_closure
from lfo_bt.errors import TaskFailure
from lfo_bt.model.environment import EnvironmentModel
from lfo_bt.robot import check_mount
from plugins.mujoco_render import Mp4Writer, offscreen_renderer, png_bytes
from lfo_bt.plugins import names_keyword
from lfo_bt.scene import get_scene
from robots.g1.joints import ARM_JOINTS, BASE_GAINS, BASE_JOINTS, BASE_LIMITS, HAND_BODIES, HAND_JOINTS, PALM_BODY, WAIST_JOINTS, hand_closure_targets

__all__ = ["MujocoBackend", "make_backend", "lfo_bt_register_backends"]

log = logging.getLogger("lfo_bt.plugins.mujoco")



class MujocoBackend:
    """The G1 in a MuJoCo scene.  See :class:`lfo_bt.backend.Backend` for the contract.

    ``model`` and ``data`` are public for tests and benchmarks that need simulator facts
    (e.g. to measure the real-time factor); task code must go through the protocol.
    """

    name = "mujoco"

    def __init__(
        self,
        scene: str = "kitchen",
        seed: int | None = None,
        randomize: bool = False,
        timestep: float = 0.004,
        control_rate: float = 125.0,
        settle_time: float = 0.2,
        mount: str = "fixed",
        viewer: bool = False,
        visuals: bool = True,
    ):
        substeps = round(1.0 / (control_rate * timestep))
        if substeps < 1 or abs(substeps * timestep * control_rate - 1.0) > 1e-6:
            raise ValueError(f"control period 1/{control_rate} s is not a multiple of the timestep {timestep} s")
        self.scene = scene
        self.mount = check_mount(mount)
        self.control_rate = float(control_rate)
        self.substeps = substeps
        self.settle_time = settle_time  # [s] physics run at reset so objects rest on their supports
        self.scene_plugin = get_scene(scene)  #: the :class:`lfo_bt.scene.Scene` (by name or file)
        self.scene = self.scene_plugin.name
        kw = {"mount": mount} if mount != "fixed" else {}  # a user's scene may know only the stand
        #: whether the robot's visual meshes were built: ``visuals=False`` (``lfo-bt run``
        #: without ``--video``/``--viewer``, the G1 emulator) skips their ~1.7 s compile; the
        #: physics is the same, and rendering is refused
        self.visuals = bool(visuals or viewer)
        if not self.visuals and names_keyword(self.scene_plugin.build, "visuals"):  # a user's scene may predate it
            kw["visuals"] = False
        else:
            self.visuals = True  # a scene that cannot leave them out is built whole
        self.built = self.scene_plugin.build(seed=seed, randomize=randomize, timestep=timestep, **kw)
        self.model: mujoco.MjModel = self.built.model
        self.data = mujoco.MjData(self.model)
        self.compile_time = self.built.compile_time
        self.environment: EnvironmentModel = self.built.environment
        self.layout = self.built.layout
        self._index()
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._video: Mp4Writer | None = None
        self._video_cfg: tuple[str, int, int, float] | None = None
        self._next_frame_t = 0.0
        #: wall-clock seconds spent in physics steps, and the robot time they covered [s]
        #: (for real-time-factor figures; reset them to measure a stretch)
        self.physics_wall_time = 0.0
        self.physics_sim_time = 0.0
        self._viewer = None
        self.reset(seed, randomize)
        if viewer:  # the passive MuJoCo viewer, synced every control period (needs a display)
            from mujoco import viewer as mj_viewer

            self._viewer = mj_viewer.launch_passive(self.model, self.data)

    # --- indexing -------------------------------------------------------------------------
    def _index(self) -> None:
        m = self.model
        self._act: dict[str, int] = {}
        self._base_act = np.zeros(0, dtype=int)  # actuators of base_x, base_y, base_yaw
        for a in range(m.nu):
            j = int(m.actuator_trnid[a, 0])
            self._act[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)] = a
        if self.mount == "mobile":
            self._base_act = np.array([self._act.pop(n) for n in BASE_JOINTS])
            self._base_q = np.array([int(m.jnt_qposadr[m.joint(n).id]) for n in BASE_JOINTS])
            self._base_v = np.array([int(m.jnt_dofadr[m.joint(n).id]) for n in BASE_JOINTS])
            #: velocity feed-forward gain kv/kp per base joint [s]
            self._base_ff = np.array([BASE_GAINS[n].kv / BASE_GAINS[n].kp for n in BASE_JOINTS])
        self._pelvis_id = m.body("pelvis").id
        self._joint_names = tuple(self._act)
        self._act_idx = np.array([self._act[n] for n in self._joint_names])
        self._jq = {n: int(m.jnt_qposadr[m.joint(n).id]) for n in self._joint_names}
        self._jv = {n: int(m.jnt_dofadr[m.joint(n).id]) for n in self._joint_names}
        self._q_idx = np.array([self._jq[n] for n in self._joint_names])
        self._v_idx = np.array([self._jv[n] for n in self._joint_names])
        self._geom_side = np.full(m.ngeom, -1, dtype=int)  # 0 right, 1 left
        self._geom_kind = np.zeros(m.ngeom, dtype=int)  # 1 thumb, 2 finger, 0 palm/wrist
        for k, side in enumerate(("right", "left")):
            for b in HAND_BODIES[side]:
                bid = m.body(b).id
                for g in np.flatnonzero(m.geom_bodyid == bid):
                    if m.geom_contype[g] or m.geom_conaffinity[g]:
                        self._geom_side[g] = k
                        self._geom_kind[g] = 1 if "thumb" in b else (2 if ("index" in b or "middle" in b) else 0)
        self._body_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) or f"body{i}" for i in range(m.nbody)]
        # plain lists: the contact loops index them per contact (numpy scalars are slow there)
        self._geom_side_l = self._geom_side.tolist()
        self._geom_kind_l = self._geom_kind.tolist()
        self._geom_body = m.geom_bodyid.tolist()
        self._palm_id = {s: m.body(PALM_BODY[s]).id for s in ("right", "left")}
        self._objects = {o.name: m.body(o.body).id for o in self.environment.objects}
        self._object_of_body = {bid: name for name, bid in self._objects.items()}
        self._obj_free = {}
        for o in self.environment.objects:
            bid = m.body(o.body).id
            jid = int(m.body_jntadr[bid])
            if jid < 0 or m.jnt_type[jid] != mujoco.mjtJoint.mjJNT_FREE:
                raise RuntimeError(f"object {o.name!r} (body {o.body!r}) has no free joint")
            self._obj_free[o.name] = (int(m.jnt_qposadr[jid]), int(m.jnt_dofadr[jid]))
        self._art = {a.name: (a, int(m.jnt_qposadr[m.joint(a.joint).id]), int(m.jnt_dofadr[m.joint(a.joint).id])) for a in self.environment.articulations}
        self._closure = {"right": 0.0, "left": 0.0}
        self._contacts_now: tuple = ([], [], [], np.zeros((0, 3)))
        self._resets = 0  #: resets so far: with the physics time, the key of the sensed state
        self._sensed_key: tuple | None = None
        self._hands_key: tuple | None = None
        self._reset_base()

    def _reset_base(self) -> None:
        self._base_cmd = np.zeros(3)  # (forward, left, turn) after the walking limits
        self._base_vel = np.zeros(3)  # the ramped command being executed, heading frame
        self._base_target = np.zeros(3)  # base joint targets (x, y in the mount frame, yaw)

    # --- protocol -------------------------------------------------------------------------
    def joint_names(self) -> tuple[str, ...]:
        return self._joint_names

    def reset(self, seed: int | None = None, randomize: bool = False) -> WorldState:
        m, d = self.model, self.data
        # the scene places its furniture and objects for this seed (the one moment poses are
        # written), and says what they mean
        self.environment, self.layout = self.scene_plugin.reset(m, d, seed, randomize)
        d.ctrl[:] = 0.0
        for n, a in self._act.items():
            lo, hi = m.actuator_ctrlrange[a]
            d.ctrl[a] = min(max(0.0, lo), hi)
            d.qpos[self._jq[n]] = d.ctrl[a]
        self._closure = {"right": 0.0, "left": 0.0}
        self._resets += 1
        self._reset_base()
        if self.mount == "mobile":  # the scene may start the robot off its mount: hold it there
            self._base_target = d.qpos[self._base_q].copy()
            d.ctrl[self._base_act] = self._base_target
        mujoco.mj_forward(m, d)
        for _ in range(int(round(self.settle_time / m.opt.timestep))):
            mujoco.mj_step(m, d)
        d.time = 0.0
        self._next_frame_t = 0.0
        return self.world()

    def world(self) -> WorldState:
        m, d = self.model, self.data
        # what only physics changes is read once per physics state: a tick reads the world
        # again after commanding joints (1.5 reads per control period, 17 % of a run's time)
        # (a scene edit that writes qpos and calls mj_forward, e.g. mujoco_faults.remove_object,
        # changes the key through qpos)
        key = (self._resets, d.time, d.qpos.tobytes())
        if self._sensed_key != key:
            self._contacts_now = self._contacts()
            self._sensed_key, self._sensed = key, self._read_sensed()
            self._hands_key = None
        hands_key = (key, self._closure["right"], self._closure["left"])
        if self._hands_key != hands_key:
            self._hands_key, self._hands = hands_key, self._hand_contacts()
        jp, jv, objects, arts, palms, object_contacts = self._sensed
        return WorldState(
            time=float(d.time),
            joint_positions=jp,
            joint_velocities=jv,
            joint_targets=dict(zip(self._joint_names, d.ctrl[self._act_idx].tolist())),
            objects=objects,
            articulations=arts,
            hands=self._hands,
            palms=palms,
            object_contacts=object_contacts,
            base=self.base_state(),
        )

    def _read_sensed(self) -> tuple:
        """Joints, objects, articulations, palms and object contacts of the physics state now."""
        d = self.data
        qpos, qvel = d.qpos, d.qvel
        names = self._joint_names
        jp = dict(zip(names, qpos[self._q_idx].tolist()))
        jv = dict(zip(names, qvel[self._v_idx].tolist()))
        objects = {}
        for name, (qa, va) in self._obj_free.items():
            objects[name] = ObjectPose(qpos[qa : qa + 3].copy(), qpos[qa + 3 : qa + 7].copy(), qvel[va : va + 3].copy())
        arts = {}
        for name, (a, qa, va) in self._art.items():
            arts[name] = ArticulationState(name, a.kind, float(qpos[qa]), float(qvel[va]), tuple(a.range))
        palms = {}
        for s, bid in self._palm_id.items():
            T = np.zeros((4, 4))
            T[:3, :3] = d.xmat[bid].reshape(3, 3)
            T[:3, 3] = d.xpos[bid]
            T[3, 3] = 1.0
            palms[s] = T
        return jp, jv, objects, arts, palms, self._object_contacts()

    # --- the planar base --------------------------------------------------------------------
    def base_state(self) -> BaseState:
        d = self.data
        R = d.xmat[self._pelvis_id].reshape(3, 3)
        p = d.xpos[self._pelvis_id]
        pose = np.array([p[0], p[1], math.atan2(R[1, 0], R[0, 0])])
        if self.mount == "mobile":
            v = d.qvel[self._base_v]
            m_yaw = pose[2] - d.qpos[self._base_q[2]]  # the mount's heading
            c, s_ = math.cos(m_yaw), math.sin(m_yaw)
            vel = np.array([c * v[0] - s_ * v[1], s_ * v[0] + c * v[1], v[2]])
        else:
            vel = np.zeros(3)
        return BaseState(self.mount, pose, vel, self._base_cmd.copy(), float(p[2]))  # type: ignore[arg-type]

    def set_base_velocity(self, forward: float, left: float, turn: float) -> None:
        if self.mount != "mobile":
            raise TaskFailure("the robot is on a fixed mount: it cannot walk (run with --mount mobile)")
        cmd = np.array([forward, left, turn], float)
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"base velocity must be finite, got {cmd!r}")
        lim = np.asarray(BASE_LIMITS.velocity)
        self._base_cmd = np.clip(cmd, -lim, lim)

    def _drive_base(self, dt: float) -> None:
        """One control period of the locomotion model: ramp, integrate, feed forward."""
        if self.mount != "mobile":
            return
        a = np.asarray(BASE_LIMITS.acceleration) * dt
        self._base_vel += np.clip(self._base_cmd - self._base_vel, -a, a)
        f, l_, w = self._base_vel
        yaw = self._base_target[2]
        c, s_ = math.cos(yaw), math.sin(yaw)
        v_joint = np.array([c * f - s_ * l_, s_ * f + c * l_, w])  # rates of base_x, base_y, base_yaw
        lo, hi = self.model.actuator_ctrlrange[self._base_act].T
        self._base_target = np.clip(self._base_target + v_joint * dt, lo, hi)
        self.data.ctrl[self._base_act] = np.clip(self._base_target + self._base_ff * v_joint, lo, hi)

    def _contacts(self) -> tuple[list[int], list[int], list[float], np.ndarray]:
        """Every contact of the physics state now: geom1, geom2, |normal force| [N] and the
        world-frame force on geom2 [N] (normal and friction), read once for both the objects'
        and the hands' contacts.  Plain lists, because a Python loop over numpy scalars cost
        more than the physics step (world reads were 1.8× an ``mj_step``, py-spy, cup example)."""
        m, d = self.model, self.data
        n = d.ncon
        if not n:
            return [], [], [], np.zeros((0, 3))
        con = d.contact
        forces = np.empty((n, 6))
        for i in range(n):
            mujoco.mj_contactForce(m, d, i, forces[i])
        # contact frame rows: normal (geom1 → geom2), two tangents; the force acts on geom2
        f_on_2 = np.einsum("nji,nj->ni", con.frame[:n].reshape(n, 3, 3), forces[:, :3])
        return con.geom1[:n].tolist(), con.geom2[:n].tolist(), np.abs(forces[:, 0]).tolist(), f_on_2

    def _object_contacts(self) -> dict[str, dict[str, float]]:
        """Normal force [N] between each free object and every non-hand body it touches."""
        out: dict[str, dict[str, float]] = {name: {} for name in self._objects}
        g1, g2, fn, _ = self._contacts_now
        if not g1:
            return out
        body_of, side_of, names = self._geom_body, self._geom_side_l, self._body_names
        by_body = self._object_of_body
        for a, b, f in zip(g1, g2, fn):
            for own, other in ((a, b), (b, a)):
                name = by_body.get(body_of[own])
                if name is None or side_of[other] >= 0:
                    continue
                body = names[body_of[other]]
                out[name][body] = out[name].get(body, 0.0) + f
        return out

    def _hand_contacts(self) -> dict[str, HandContact]:
        acc = {0: {}, 1: {}}
        thumb = {0: set(), 1: set()}
        finger = {0: set(), 1: set()}
        by_part = {k: ({}, {}, {}) for k in (0, 1)}  # per side: palm/wrist, thumb, finger → body → N
        net = {0: {}, 1: {}}  # per side: body → force vector the hand exerts on it [N, world]
        g1, g2, fn, f_on_2 = self._contacts_now
        side_of, kind_of, body_of, names = self._geom_side_l, self._geom_kind_l, self._geom_body, self._body_names
        for i, (a, b) in enumerate(zip(g1, g2)):
            sa, sb = side_of[a], side_of[b]
            if (sa < 0) == (sb < 0):
                continue  # no hand, or hand on hand: not contact with the world
            hand_g, other_g, side = (a, b, sa) if sa >= 0 else (b, a, sb)
            f = fn[i]
            body = names[body_of[other_g]]
            f_on_other = f_on_2[i] if hand_g == a else -f_on_2[i]
            net[side][body] = net[side].get(body, 0.0) + f_on_other
            acc[side][body] = acc[side].get(body, 0.0) + f
            kind = kind_of[hand_g]
            part = by_part[side][kind]
            part[body] = part.get(body, 0.0) + f
            if kind == 1:
                thumb[side].add(body)
            elif kind == 2:
                finger[side].add(body)
        out = {}
        for k, side in enumerate(("right", "left")):
            out[side] = HandContact(
                side=side,  # type: ignore[arg-type]
                force=float(sum(acc[k].values())),
                bodies=frozenset(acc[k]),
                force_by_body=dict(acc[k]),
                thumb_bodies=frozenset(thumb[k]),
                finger_bodies=frozenset(finger[k]),
                closure=self._closure[side],
                thumb_force_by_body=by_part[k][1],
                finger_force_by_body=by_part[k][2],
                palm_force_by_body=by_part[k][0],
                net_force_by_body=net[k],
            )
        return out

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        m, d = self.model, self.data
        for n, v in targets.items():
            a = self._act.get(n)
            if a is None:
                raise KeyError(f"no actuated joint {n!r}; e.g. {', '.join(WAIST_JOINTS + ARM_JOINTS['right'][:2])}, ...")
            lo, hi = m.actuator_ctrlrange[a]
            d.ctrl[a] = min(max(float(v), lo), hi)

    def set_hand(self, side: HandSide, closure: float | str) -> None:
        c = hand_closure(closure)
        self._closure[side] = c
        self.set_joint_targets(hand_closure_targets(side, c))

    def hand_joint_names(self, side: HandSide) -> tuple[str, ...]:
        return HAND_JOINTS[side]

    def step(self, n: int = 1) -> WorldState:
        self.advance(n)
        return self.world()

    def advance(self, n: int = 1) -> None:
        """Like :meth:`step` without building a :class:`WorldState` (fast streaming)."""
        m, d = self.model, self.data
        t0 = time.perf_counter()
        dt = 1.0 / self.control_rate
        for _ in range(int(n)):
            self._drive_base(dt)
            for _ in range(self.substeps):
                mujoco.mj_step(m, d)
            if self._video is not None and d.time + 1e-9 >= self._next_frame_t:
                self.physics_wall_time += time.perf_counter() - t0
                self._record_frame()
                t0 = time.perf_counter()
        self.physics_wall_time += time.perf_counter() - t0
        self.physics_sim_time += n / self.control_rate
        if self._viewer is not None:
            self._viewer.sync()

    def wait(self, seconds: float) -> WorldState:
        return self.step(max(1, int(round(seconds * self.control_rate))))

    # --- images ---------------------------------------------------------------------------
    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        if not self.visuals:
            raise RuntimeError("this MuJoCo backend was built without the robot's visual meshes (visuals=False, as `lfo-bt run` "
                               "does without --video or --viewer): build it with visuals=True to render")
        key = (width, height)
        if key not in self._renderers:
            self._renderers[key] = offscreen_renderer(self.model, width, height)
        return self._renderers[key]

    def _rgb(self, camera: str | None, width: int, height: int, shadows: bool = True) -> np.ndarray:
        r = self._renderer(width, height)
        r.update_scene(self.data, camera=camera or "overview")
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        return r.render()

    def render(self, path: str | Path | None = None, camera: str | None = None, width: int = 640, height: int = 480) -> bytes:
        png = png_bytes(self._rgb(camera, width, height))
        if path is not None:
            Path(path).write_bytes(png)
        return png

    def start_recording(self, path: str | Path, fps: float = 30.0, camera: str | None = None, width: int = 640, height: int = 480) -> None:
        self.stop_recording()
        self._video = Mp4Writer(path, width, height, fps)
        self._video_cfg = (camera or "overview", width, height, fps)
        self._next_frame_t = self.data.time
        self._record_frame()

    def _record_frame(self) -> None:
        assert self._video is not None and self._video_cfg is not None
        cam, w, h, fps = self._video_cfg
        # no shadows in videos: on a CPU (Mesa llvmpipe) they triple the cost of a frame
        self._video.add(self._rgb(cam, w, h, shadows=False))
        self._next_frame_t += 1.0 / fps

    def stop_recording(self) -> Path | None:
        if self._video is None:
            return None
        path = self._video.close()
        log.info("video %s: %d frames", path, self._video.frames)
        self._video = None
        return path

    def close(self) -> None:
        self.stop_recording()
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def __enter__(self) -> "MujocoBackend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_backend(scene: str = "kitchen", mount: str = "fixed", visuals: bool = True, **options) -> MujocoBackend:
    """Backend factory: ``make_backend("kitchen", seed=3, randomize=True, mount="mobile")``;
    ``visuals=False`` for a run that renders nothing (:class:`MujocoBackend`)."""
    return MujocoBackend(scene, mount=mount, visuals=visuals, **options)


@hookimpl
def lfo_bt_register_backends(register) -> None:
    """Offer the MuJoCo simulation as backend ``mujoco``."""
    register("mujoco", make_backend)
