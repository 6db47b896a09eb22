"""The G1's URDF: where it is installed, and the mesh-free variant the IK loads.

The example-robot-data URDF ``g1_29dof_with_hand_rev_1_0.urdf`` references STL meshes for
every link; loading them takes seconds, and the IK needs none of them.  We read the URDF
text once, drop every ``<visual>`` and mesh ``<collision>``, drop the legs (not simulated),
and add the primitive hulls of :data:`robots.g1.collision.IK_PRIMITIVES`.  For the mobile
mount, three joints are added above the pelvis — a root link ``mount`` → ``base_x`` (slide
along the mount's x) → ``base_y`` (slide along y) → ``base_yaw`` (turn about z) → pelvis —
so the IK sees the base as joints with limits, named like MuJoCo's (NOTES, "A planar mobile
base").  The result is written once per content to a cache directory (with the
``collisions.json`` pair list placo reads) and loads in ~15 ms.
"""

from __future__ import annotations

import functools
import glob
import hashlib
import json
import logging
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from lfo_bt.robot import check_mount
from robots.g1.collision import IK_PRIMITIVES, ik_collision_pairs
from robots.g1.joints import BASE_JOINTS, BASE_LIMITS, URDF_NAME

__all__ = ["find_g1_urdf", "g1_description_dir", "kinematics_urdf", "urdf_joint_limits", "slim_urdf_text", "urdf_for_mujoco"]

log = logging.getLogger("robots.g1")

#: The root link of the mobile mount's kinematic URDF (placo's floating base, held fixed).
MOUNT_LINK = "mount"


@functools.lru_cache(maxsize=1)
def find_g1_urdf() -> Path:
    """Path of the G1 URDF shipped by example-robot-data (installed via cmeel).

    Searched under ``sys.prefix`` and every ``site-packages`` on ``sys.path``, so it works in
    a venv, a user install or a system install.  ``LFO_BT_G1_URDF`` overrides the search.
    """
    env = os.environ.get("LFO_BT_G1_URDF")
    if env:
        p = Path(env)
        if not p.is_file():
            raise FileNotFoundError(f"LFO_BT_G1_URDF={env} is not a file")
        return p
    rel = f"cmeel.prefix/share/example-robot-data/robots/g1_description/urdf/{URDF_NAME}"
    roots = [p for p in sys.path if p and p.endswith("site-packages")]
    roots += glob.glob(os.path.join(sys.prefix, "lib", "python3*", "site-packages"))
    for root in dict.fromkeys(roots):
        p = Path(root) / rel
        if p.is_file():
            return p
    for p in glob.glob(os.path.join(sys.prefix, "**", URDF_NAME), recursive=True):
        return Path(p)
    raise FileNotFoundError(f"{URDF_NAME} not found under {sys.prefix} or site-packages; install example-robot-data")


def g1_description_dir() -> Path:
    """Folder ``g1_description`` of the installed ``example-robot-data``: the meshes are read
    from the package, never copied into the repository."""
    return find_g1_urdf().resolve().parent.parent


def _drop_legs_and_meshes(root: ET.Element) -> None:
    children: dict[str, list[ET.Element]] = {}
    for j in root.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j)  # type: ignore[union-attr]
    doomed_links: set[str] = set()
    doomed_joints: set[str | None] = set()
    stack = [j for j in root.findall("joint") if j.get("name", "").endswith("hip_pitch_joint")]
    while stack:
        j = stack.pop()
        doomed_joints.add(j.get("name"))
        child = j.find("child").get("link")  # type: ignore[union-attr]
        doomed_links.add(child)
        stack.extend(children.get(child, []))
    for j in list(root.findall("joint")):
        if j.get("name") in doomed_joints:
            root.remove(j)
    for link in list(root.findall("link")):
        if link.get("name") in doomed_links:
            root.remove(link)
            continue
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)


def _add_primitives(root: ET.Element) -> None:
    links = {link.get("name"): link for link in root.findall("link")}
    for name, kind, size, xyz, rpy in IK_PRIMITIVES:
        col = ET.SubElement(links[name], "collision")
        ET.SubElement(col, "origin", xyz=" ".join(map(str, xyz)), rpy=" ".join(map(str, rpy)))
        geom = ET.SubElement(col, "geometry")
        if kind == "box":
            ET.SubElement(geom, "box", size=" ".join(map(str, size)))
        else:
            ET.SubElement(geom, "cylinder", radius=str(size[0]), length=str(size[1]))


def _add_planar_base(root: ET.Element) -> None:
    """``mount`` → base_x → base_y → base_yaw → pelvis, inserted above the URDF's root."""
    first = root.find("link")
    assert first is not None and first.get("name") == "pelvis", "G1 URDF must start with the pelvis"
    lim = BASE_LIMITS
    chain = [(MOUNT_LINK, None)]
    parent = MOUNT_LINK
    for k, (joint, axis) in enumerate(zip(BASE_JOINTS, ("1 0 0", "0 1 0", "0 0 1"))):
        child = "pelvis" if k == len(BASE_JOINTS) - 1 else f"{joint}_link"
        j = ET.Element("joint", name=joint, type="prismatic" if k < 2 else "revolute")
        ET.SubElement(j, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(j, "parent", link=parent)
        ET.SubElement(j, "child", link=child)
        ET.SubElement(j, "axis", xyz=axis)
        lo, hi = lim.position[k]
        ET.SubElement(j, "limit", lower=str(lo), upper=str(hi), velocity=str(lim.velocity[k]), effort=str(lim.force[k]))
        chain.append((child, j))
        parent = child
    idx = list(root).index(first)
    new = []
    for link_name, joint in chain:
        if link_name != "pelvis":
            link = ET.Element("link", name=link_name)
            inertial = ET.SubElement(link, "inertial")  # pinocchio wants a mass on every body
            ET.SubElement(inertial, "mass", value="0.001")
            ET.SubElement(inertial, "inertia", ixx="1e-6", ixy="0", ixz="0", iyy="1e-6", iyz="0", izz="1e-6")
            new.append(link)
        if joint is not None:
            new.append(joint)
    for k, el in enumerate(new):
        root.insert(idx + k, el)


def slim_urdf_text(text: str, mount: str = "fixed") -> str:
    """URDF text without visuals, mesh collisions and legs, plus the IK hulls (and the
    planar base joints on the mobile mount)."""
    check_mount(mount)
    root = ET.fromstring(text)
    _drop_legs_and_meshes(root)
    _add_primitives(root)
    if mount == "mobile":
        _add_planar_base(root)
    return ET.tostring(root, encoding="unicode")


@functools.lru_cache(maxsize=None)
def kinematics_urdf(mount: str = "fixed") -> Path:
    """The slimmed URDF (with ``collisions.json`` beside it) in a per-content cache dir.

    Written atomically once; later processes reuse it when the source and our recipe are
    unchanged (the directory name hashes both).
    """
    src = find_g1_urdf()
    slim = slim_urdf_text(src.read_text(), mount)
    pairs = ik_collision_pairs()
    digest = hashlib.sha1((slim + json.dumps(pairs)).encode()).hexdigest()[:12]
    base = Path(os.environ.get("LFO_BT_CACHE", Path(tempfile.gettempdir()) / f"lfo_bt-{os.getuid()}"))
    out_dir = base / f"g1-kin-{mount}-{digest}"
    urdf = out_dir / "g1_upper_body.urdf"
    if urdf.is_file() and (out_dir / "collisions.json").is_file():
        return urdf
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, content in (("collisions.json", json.dumps(pairs)), (urdf.name, slim)):
        fd, tmp = tempfile.mkstemp(dir=out_dir, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(content)
        os.replace(tmp, out_dir / name)
    log.debug("wrote slim G1 URDF to %s", urdf)
    return urdf


@functools.lru_cache(maxsize=1)
def urdf_joint_limits() -> dict[str, tuple[float, float, float, float]]:
    """(lower, upper, velocity, effort) of every revolute joint of the URDF, and of the
    planar base joints (their velocity is the walking limit)."""
    root = ET.fromstring(find_g1_urdf().read_text())
    out = {}
    for j in root.findall("joint"):
        lim = j.find("limit")
        if j.get("type") == "revolute" and lim is not None:
            out[j.get("name")] = (float(lim.get("lower")), float(lim.get("upper")), float(lim.get("velocity")), float(lim.get("effort")))
    for k, name in enumerate(BASE_JOINTS):
        lo, hi = BASE_LIMITS.position[k]
        out[name] = (lo, hi, BASE_LIMITS.velocity[k], BASE_LIMITS.force[k])
    return out


def urdf_for_mujoco(urdf: Path, meshdir: Path) -> str:
    """URDF text with a ``<mujoco><compiler/></mujoco>`` block: keep visuals, keep the
    fixed-joint links (palm, head) as bodies, and find meshes by file name in ``meshdir``
    (NOTES, "Gotchas": MuJoCo's URDF import fuses fixed-joint links and drops visuals)."""
    text = urdf.read_text()
    head_end = text.index(">", text.index("<robot")) + 1
    block = (
        f'<mujoco><compiler meshdir="{meshdir}" discardvisual="false" fusestatic="false" '
        f'strippath="true" balanceinertia="true"/></mujoco>'
    )
    return text[:head_end] + block + text[head_end:]
