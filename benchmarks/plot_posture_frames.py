"""The 26 posture directions in the person's and in the robot's torso frame (docs/posture.md).

Left: a synthetic person (``lfo-bt synth pick-carry-place-cup --seed S``, noise-free skeleton)
mid-carry, in the body frame the encoder builds from spine and shoulders
(:func:`lfo_bt.encoder.posture.body_axes`).  Right: the G1 in its torso frame
(:data:`lfo_bt.motion.kinematics.BODY_FRAME`, where the IK's posture tasks and the posture
watch read its arm), its manipulating arm set (a joint grid searched by forward kinematics)
to the same two codes the person's arm has.  Both panels draw the 26 directions around the
manipulating shoulder, coloured by level, with the arm's upper arm and forearm on top: the
same code is the same direction relative to either trunk.

    python benchmarks/plot_posture_frames.py --seed 1 --png docs/img/posture-frames.png
"""

from __future__ import annotations

import argparse
import itertools
import sys

import numpy as np


def person(seed: int):
    """Body-frame joint positions [m, origin mid-shoulder] of the synthetic person mid-carry,
    the manipulating side, and its two codes."""
    from lfo_bt.encoder.posture import body_axes
    from lfo_bt.encoder.recording import assemble_demonstration
    from lfo_bt.model.demonstration import AZURE_KINECT_JOINTS, Instruction
    from lfo_bt.model.posture import digitize
    from lfo_bt.scene import load_environment
    from lfo_bt.synth import synthesize

    env = load_environment("kitchen")
    syn = synthesize("pick-carry-place-cup", env, seed=seed, noise="none")
    side = syn.truth["hand"]
    a, b = syn.truth["task_frames"][1], syn.truth["task_frames"][2]  # the carry (NC-NC)
    J = syn.clean_joints
    demo = assemble_demonstration(
        source="<synth>", fmt="synth", times_s=np.arange(len(J)) / 30.0, joint_names=list(AZURE_KINECT_JOINTS),
        positions_camera_m=J, confidence=np.ones(J.shape[:2]), T_world_camera=np.eye(4), camera_pose_source="identity",
        native_units="m", native_frame="world", instruction=Instruction(text=""), scene=None)
    names = list(AZURE_KINECT_JOINTS)
    axes = body_axes(demo)
    S = side.upper()
    e, w = names.index(f"ELBOW_{S}"), names.index(f"WRIST_{S}")
    fwd = [float(axes[k][:, 0] @ (J[k, w] - J[k, e])) for k in range(a, b + 1)]
    i = a + int(np.argmax(fwd))  # the carry's frame where the forearm points most forward
    R = axes[i]
    P = {n: J[i, k] for k, n in enumerate(names)}
    origin = (P["SHOULDER_LEFT"] + P["SHOULDER_RIGHT"]) / 2
    body = {n: R.T @ (p - origin) for n, p in P.items()}
    codes = (digitize(body[f"ELBOW_{S}"] - body[f"SHOULDER_{S}"]), digitize(body[f"WRIST_{S}"] - body[f"ELBOW_{S}"]))
    return body, side, codes, i / 30.0


def robot(side: str, codes):
    """Torso-frame points of the G1 with its ``side`` arm at the two codes (grid search over
    shoulder pitch/roll/yaw and elbow, nearest in angle), and the codes it reached."""
    from lfo_bt.model.posture import digitize, direction_vector
    from lfo_bt.motion.kinematics import BODY_FRAME, CONTROLLED_JOINTS, SEGMENT_POINT_FRAMES, load_kinematics

    kin = load_kinematics(with_collisions=False)
    arm = [f"{side}_shoulder_pitch_joint", f"{side}_shoulder_roll_joint", f"{side}_shoulder_yaw_joint", f"{side}_elbow_joint"]
    want = [direction_vector(c) for c in codes]
    from lfo_bt.motion.kinematics import limits_arrays

    lim = limits_arrays(arm)
    grids = [np.linspace(lim["lower"][k], lim["upper"][k], 11) for k in range(4)]
    q = {n: 0.0 for n in CONTROLLED_JOINTS}
    best, best_q = -np.inf, None
    for vals in itertools.product(*grids):
        q.update(dict(zip(arm, vals)))
        kin.set_q(q)
        up, fo = kin.segment_vectors_body(side)
        score = up @ want[0] / np.linalg.norm(up) + fo @ want[1] / np.linalg.norm(fo)
        if score > best:
            best, best_q = score, dict(q)
    kin.set_q(best_q)
    R = kin.T_world_frame(BODY_FRAME)[:3, :3]
    pts = {}
    for s in ("left", "right"):
        for name, frame in zip(("SHOULDER", "ELBOW", "WRIST"), SEGMENT_POINT_FRAMES[s]):
            pts[f"{name}_{s.upper()}"] = kin.T_world_frame(frame)[:3, 3]
    pts["PELVIS"] = kin.T_world_frame("pelvis")[:3, 3]
    origin = (pts["SHOULDER_LEFT"] + pts["SHOULDER_RIGHT"]) / 2
    body = {n: R.T @ (p - origin) for n, p in pts.items()}
    up, fo = kin.segment_vectors_body(side)
    return body, (digitize(up), digitize(fo))


def draw(ax, body: dict, side: str, codes, title: str, links) -> None:
    from lfo_bt.model.posture import direction_matrix

    S = side.upper()
    sh = body[f"SHOULDER_{S}"]
    names, M = direction_matrix()
    colour = {"high": "tab:orange", "middle": "tab:green", "low": "tab:blue"}
    r = 0.22
    for name, v in zip(names, M):
        lvl = name.value.rsplit("-", 1)[1] if not name.value.startswith("place") else None
        c = colour.get(lvl, "tab:red")
        p = sh + r * v
        ax.plot(*zip(sh, p), color=c, lw=0.4, alpha=0.35)
        ax.scatter(*p, color=c, s=10)
        if name.value in ("forward-middle", "left-middle", "right-middle", "backward-middle", "place-high", "place-low", "forward-high", "forward-low"):
            ax.text(*(sh + 1.12 * r * v), name.value, fontsize=6)
    for a, b in links:
        if a in body and b in body:
            ax.plot(*zip(body[a], body[b]), color="0.45", lw=2)
    for (a, b), code, c in (((f"SHOULDER_{S}", f"ELBOW_{S}"), codes[0], "k"), ((f"ELBOW_{S}", f"WRIST_{S}"), codes[1], "m")):
        ax.plot(*zip(body[a], body[b]), color=c, lw=4)
    for k, (axis, c) in enumerate(zip(("x forward", "y left", "z up"), ("r", "g", "b"))):
        e = np.zeros(3)
        e[k] = 0.15
        ax.quiver(0, 0, 0, *e, color=c, arrow_length_ratio=0.2)
        ax.text(*(1.15 * e), axis, color=c, fontsize=7)
    ax.set_title(title, fontsize=8)
    ax.set_xlim(-0.35, 0.45)
    ax.set_ylim(-0.4, 0.4)
    ax.set_zlim(-0.6, 0.2)
    ax.set_box_aspect((0.8, 0.8, 0.8))
    ax.view_init(elev=15, azim=-60)
    ax.tick_params(labelsize=6)


SKELETON = [("PELVIS", "SPINE_NAVEL"), ("SPINE_NAVEL", "SPINE_CHEST"), ("SPINE_CHEST", "NECK"), ("NECK", "HEAD"),
            ("SHOULDER_LEFT", "SHOULDER_RIGHT"), ("SHOULDER_LEFT", "ELBOW_LEFT"), ("ELBOW_LEFT", "WRIST_LEFT"),
            ("SHOULDER_RIGHT", "ELBOW_RIGHT"), ("ELBOW_RIGHT", "WRIST_RIGHT"), ("PELVIS", "HIP_LEFT"), ("PELVIS", "HIP_RIGHT")]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1, help="synth seed of the person (default 1)")
    ap.add_argument("--png", default="docs/img/posture-frames.png")
    args = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hb, side, codes, t = person(args.seed)
    rb, rcodes = robot(side, codes)
    fig = plt.figure(figsize=(10, 5.2), dpi=100)
    draw(fig.add_subplot(1, 2, 1, projection="3d"), hb, side, codes,
         f"person: synth cup seed {args.seed}, carry t = {t:.1f} s\nbody frame from spine and shoulders\n"
         f"{side} upper arm {codes[0].value} (black), forearm {codes[1].value} (magenta)", SKELETON)
    draw(fig.add_subplot(1, 2, 2, projection="3d"), rb, side, rcodes,
         f"Unitree G1, arm set to the person's codes\ntorso_link frame (IK posture tasks, report.posture)\n"
         f"{side} upper arm {rcodes[0].value}, forearm {rcodes[1].value}",
         [("PELVIS", "SHOULDER_LEFT"), ("PELVIS", "SHOULDER_RIGHT")] + SKELETON[4:9])
    fig.text(0.5, 0.02, "26 directions around the manipulating shoulder: high (45° from up, orange), middle (90°, green), "
             "low (135°, blue), place-high / place-low (red); left and right are the body's own", ha="center", fontsize=8)
    fig.savefig(args.png, bbox_inches="tight")
    print(f"{args.png}: person {side} {codes[0].value}/{codes[1].value}; robot {rcodes[0].value}/{rcodes[1].value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
