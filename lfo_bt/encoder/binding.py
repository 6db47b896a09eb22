"""Binding a demonstration to a scene: its nouns to the scene's things, its geometry to their places.

A person shows the operation with what they have at hand — a spam can put on a tray — and
the robot does it with what its scene has — the kitchen's cup put on the shelf.
``--bind spam=cup --bind tray=shelf-top`` says which is which:

* **nouns** (:func:`noun_phrases`): the instruction's noun phrases ("the spam can", "the
  tray").  A phrase binds through a ``--bind`` whose key is one of its words, else by itself
  when one of its words names one of the scene's objects, articulations or areas ("fridge"
  → ``fridge-door``; "handle" → the handle area of the articulation the instruction names).
  An unbound phrase is refused, listing what the scene has.
* **roles**: the grasped thing is the first phrase bound to an object or an articulation;
  the destination is a phrase bound to an area that follows a placing preposition
  ("on the tray", "into the drawer").
* **places** (:func:`place_in_scene`): a demonstration whose camera pose was estimated (a
  video) has positions in its own table frame, not the scene's.  It is moved so that the
  grasped thing's position at the grasp lands on the bound thing in the scene (an
  articulation's handle area; a free object where the scene puts it), turned about the
  vertical so the carry heads for the destination (:func:`_heading_turn`), and — when there
  is a destination —
  so that the hand's position at the release lands over the destination area, as high above
  its support as the hand was above the object's own support at the grasp (the object is put
  down in the bound area as it was picked up from its own; the person's supports need not be
  the scene's).  Between grasp and release the shift is
  blended along the hand's path, so the demonstrated shape of the motion is kept.
* **what the scene decides** of the encoded model (:func:`bind_hand`, :func:`fit_carries`,
  :func:`fit_strokes`, :func:`seen_postures`, :func:`level_transitions`): the robot's hand
  on the operation's side, carries without the camera's jitter ending over the destination
  and lifted over the scene's raised supports beside them,
  strokes on the scene's level surface, postures only where the arm was seen.  Each change is
  a note for ``provenance.notes`` that keeps the measured value; no number is made up: what
  replaces a measurement is the scene's own geometry.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import Demonstration, ObjectTrack, SkeletonFrame
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["Binding", "parse_bindings", "noun_phrases", "bind_nouns", "place_in_scene", "rename_track", "level_transitions",
           "PLACE_PREPOSITIONS", "LEAN_MAX_DEG", "bind_hand", "fit_carries", "fit_strokes", "CARRY_NOISE_M",
           "SURFACE_LEAN_MAX_DEG", "seen_postures", "CHORD_MIN_M",
           "CARRY_HAND_REACH_M", "CARRY_CLEARANCE_M", "POSTURE_END_GAP_S",
           "STROKE_ROOM_MIN_M"]

_WORD = re.compile(r"[A-Za-z][A-Za-z'-]*")
_DETERMINERS = frozenset("the a an this that these those its his her their my your our".split())
_STOP = frozenset(("and or then it them to on onto into in from of at with by for up down back off over "
                   "under again please now first next").split())
PLACE_PREPOSITIONS = frozenset("on onto into in to inside over".split())


@dataclass
class Binding:
    """The demonstration's nouns and the scene names they stand for."""

    phrases: dict[str, str] = field(default_factory=dict)  #: noun phrase → scene name
    target: str | None = None  #: scene object / articulation grasped
    target_phrase: str | None = None
    destination: str | None = None  #: scene area it is put in, if the instruction says
    given: dict[str, str] = field(default_factory=dict)  #: the --bind pairs

    def describe(self) -> str:
        return ", ".join(f"{p!r} → {n}" for p, n in self.phrases.items()) or "nothing to bind"


def parse_bindings(pairs: list[str] | None, source: str = "--bind") -> dict[str, str]:
    """``["spam=cup", "tray=shelf-top"]`` → ``{"spam": "cup", "tray": "shelf-top"}``."""
    out: dict[str, str] = {}
    for raw in pairs or []:
        demo, sep, scene = raw.partition("=")
        demo, scene = demo.strip().lower(), scene.strip()
        if not sep or not demo or not scene or not _WORD.fullmatch(demo):
            raise BadInput(source, f"{raw!r}: need DEMO=SCENE, a word of the instruction and a scene name "
                                   "(e.g. --bind spam=cup)")
        if demo in out and out[demo] != scene:
            raise BadInput(source, f"{demo!r} bound twice ({out[demo]} and {scene})")
        out[demo] = scene
    return out


def noun_phrases(text: str) -> list[tuple[str, ...]]:
    """The instruction's noun phrases as word tuples: the words after a determiner up to the
    next function word or punctuation ("the spam can" → ("spam", "can"))."""
    phrases: list[tuple[str, ...]] = []
    for chunk in re.split(r"[.,;:!?]", text):
        words = [w.lower() for w in _WORD.findall(chunk)]
        i = 0
        while i < len(words):
            if words[i] in _DETERMINERS:
                j = i + 1
                cur: list[str] = []
                while j < len(words) and words[j] not in _STOP and words[j] not in _DETERMINERS:
                    cur.append(words[j])
                    j += 1
                if cur:
                    phrases.append(tuple(cur))
                i = j
            else:
                i += 1
    return phrases


def _preceded_by_place(text: str, phrase: tuple[str, ...]) -> bool:
    words = [w.lower() for w in _WORD.findall(text)]
    n = len(phrase)
    for i in range(len(words) - n + 1):
        if tuple(words[i:i + n]) == phrase:
            before = words[max(0, i - 3):i]
            if any(w in PLACE_PREPOSITIONS for w in before):
                return True
    return False


def bind_nouns(text: str, env: EnvironmentModel, given: dict[str, str], source: str) -> Binding:
    """Resolve every noun phrase of ``text`` to a scene name; BadInput (exit 2) for one that does not."""
    objects = [o.name for o in env.objects]
    arts = [a.name for a in env.articulations]
    areas = [a.name for a in env.areas]
    names = set(objects) | set(arts) | set(areas)
    for k, v in given.items():
        if v not in names:
            raise BadInput(source, [("--bind", f"{k}={v}: the scene {env.scene!r} has no {v!r} — objects: "
                                     f"{', '.join(objects + arts)}; areas: {', '.join(areas)}")])
    phrases = noun_phrases(text)
    words = {w for p in phrases for w in p}
    b = Binding(given=dict(given))
    unbound: list[str] = []
    for ph in phrases:
        key = " ".join(ph)
        if key in b.phrases:
            continue
        hit = next((given[w] for w in ph if w in given), None)
        if hit is None:
            hit = _by_itself(ph, words, env)
        if hit is None:
            unbound.append(key)
        else:
            b.phrases[key] = hit
    if unbound:
        raise BadInput(source, [("--instruction", f"{', '.join(repr(u) for u in unbound)}: not in the scene "
                                 f"{env.scene!r}; bind {'it' if len(unbound) == 1 else 'them'} with --bind "
                                 f"{unbound[0].split()[-1]}=NAME — objects: {', '.join(objects + arts)}; "
                                 f"areas: {', '.join(areas)}")])
    for ph in phrases:
        name = b.phrases[" ".join(ph)]
        if b.target is None and (name in objects or name in arts):
            b.target, b.target_phrase = name, " ".join(ph)
    for ph in phrases:
        name = b.phrases[" ".join(ph)]
        if name in areas and _preceded_by_place(text, ph) and not _is_handle(env, name):
            b.destination = name
            break
    return b


def _is_handle(env: EnvironmentModel, area: str) -> bool:
    return any(a.handle_area == area for a in env.articulations)


def _by_itself(ph: tuple[str, ...], words: set[str], env: EnvironmentModel) -> str | None:
    """A scene name one of whose parts is a word of the phrase.  Several: the one matching
    more of the phrase, then a thing (object, articulation) before an area ("fridge" →
    fridge-door, not fridge-inside), then the one sharing most words with the whole
    instruction ("handle" beside "fridge" → fridge-door-handle), then the shortest."""
    cands = []
    things = {o.name for o in env.objects} | {a.name for a in env.articulations}
    for n in [o.name for o in env.objects] + [a.name for a in env.articulations] + [a.name for a in env.areas]:
        parts = set(n.lower().split("-"))
        if parts & set(ph):
            cands.append((len(parts & set(ph)), n in things, len(parts & words), -len(parts), n))
    if not cands:
        return None
    cands.sort(reverse=True)
    if len(cands) > 1 and cands[0][:4] == cands[1][:4]:
        return None  # ambiguous: let the user bind it
    return cands[0][4]


# --- geometry ----------------------------------------------------------------------------------------


# --- geometry ----------------------------------------------------------------------------------------


def _anchor_of(env: EnvironmentModel, name: str) -> tuple[np.ndarray, float]:
    """Where a scene thing is (point [m]) and the height of the surface it rests on [m]."""
    arts = {a.name: a for a in env.articulations}
    if name in arts:
        area = env.area(arts[name].handle_area)
        c = np.asarray(area.center, float)
        return c, float(c[2] - area.size[2] / 2)
    objs = {o.name: o for o in env.objects}
    area = env.area(objs[name].area) if name in objs else env.area(name)
    c = np.asarray(area.center, float)
    support = float(c[2] - area.size[2] / 2)
    if name in objs and objs[name].position is not None:
        # an object where the scene puts it, not its area's centre: the area is where it may
        # be (the kitchen's table-top spans 46 × 58 cm; the cup stands 25 cm from its centre),
        # and a carry laid from the centre made the stance step walk toward a cup that was not
        # there, leaving the real one too close to the body for the approach
        return np.asarray(objs[name].position, float), support
    return c, support


def place_in_scene(demo: Demonstration, env: EnvironmentModel, binding: Binding, grasp_frame: int,
                   release_frame: int, hand: str, opening: bool | None = None) -> tuple[Demonstration, list[str]]:
    """Move an estimated-pose demonstration onto the scene (see the module's docstring).

    ``opening``: for an articulation, whether the instruction opens it (its tasks leave the
    closed stop: OP-PR, OR-RV) or closes it; None lets the hand's direction decide.
    Returns the moved demonstration (positions, object tracks) and a note per step.
    """
    if binding.target is None:
        return demo, []
    track = demo.objects[0] if demo.objects else None
    H = demo.positions(f"HAND_{hand.upper()}")
    start_pt = np.asarray(track.positions[grasp_frame], float) if track is not None else H[grasp_frame]
    anchor0, support0 = _anchor_of(env, binding.target)
    notes = [f"placed in {env.scene!r}: the {binding.target_phrase or binding.target} at the grasp → "
             f"{binding.target} ({anchor0[0]:+.2f}, {anchor0[1]:+.2f}, {anchor0[2]:+.2f}) m"]
    arts_ = {a.name for a in env.articulations}
    if binding.destination is not None and binding.target not in arts_:
        angle = _heading_turn(H[grasp_frame], H[max(release_frame, grasp_frame + 1)], anchor0 - start_pt,
                              _anchor_of(env, binding.destination)[0])
        if angle is not None:
            demo = _turned(demo, start_pt, angle)
            H = demo.positions(f"HAND_{hand.upper()}")
            notes.append(f"the demonstration turned {np.degrees(angle):+.0f}° about the vertical through the "
                         f"{binding.target_phrase or binding.target} at the grasp, so the carry heads where "
                         f"{binding.destination} lies from the {binding.target} (its detours turn with it)")
    t = demo.times()
    d0 = anchor0 - start_pt
    d1 = d0
    if binding.destination is not None:
        dest, support1 = _anchor_of(env, binding.destination)
        # the hand holds the object as it took it: at the release it is as high above the
        # destination's support as it was above the object's own at the grasp.  (Not the demo's
        # release height: the person's supports are not the scene's — shelf: picked from the top
        # board, put on the lower one, 25 cm down, where the kitchen's shelf is 12 cm up.)
        grasp_pt = H[grasp_frame] + d0
        goal = np.array([dest[0], dest[1], grasp_pt[2] + (support1 - support0)])
        d1 = goal - H[release_frame]
        notes.append(f"the hand at the release → over {binding.destination} ({goal[0]:+.2f}, {goal[1]:+.2f}, "
                     f"{goal[2]:+.2f}) m, as high above it as above the {binding.target}'s support at the grasp "
                     f"(the supports' height difference {100 * (support1 - support0):+.0f} cm)")
    # blend d0 → d1 along the hand's path between grasp and release
    s = np.zeros(len(t))
    g, r = grasp_frame, max(release_frame, grasp_frame + 1)
    seg = np.linalg.norm(np.diff(H[g:r + 1], axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    s[g:r + 1] = arc / max(arc[-1], 1e-9)
    s[r + 1:] = 1.0
    shift = (1.0 - s)[:, None] * d0 + s[:, None] * d1
    names = demo.joint_names()
    arts = {a.name: a for a in env.articulations}
    if binding.target in arts:
        shift, note = _onto_articulation(demo, arts[binding.target], anchor0, shift, grasp_frame,
                                         release_frame, hand, opening)
        notes.append(note)
    frames = []
    for i, f in enumerate(demo.frames):
        frames.append(SkeletonFrame.model_construct(
            t=f.t, joints={n: tuple(float(c) for c in np.asarray(f.joints[n]) + shift[i]) for n in names},
            confidence=dict(f.confidence)))
    objects = []
    for o in demo.objects:
        ot = np.asarray(o.t, float)
        sh = np.stack([np.interp(ot, t, shift[:, k]) for k in range(3)], axis=1)
        P = np.asarray(o.positions, float) + sh
        objects.append(ObjectTrack(name=o.name, t=list(o.t), positions=[tuple(map(float, p)) for p in P]))
    sensor = demo.sensor.model_copy(update={"camera_pose_source": demo.sensor.camera_pose_source +
                                            f"; placed in the scene by the binding ({binding.describe()})"})
    out = Demonstration.model_construct(schema_version=demo.schema_version, instruction=demo.instruction,
                                        scene=env.scene, sensor=sensor, frames=frames, objects=objects,
                                        repairs=list(demo.repairs))
    return out, notes


#: A carry's horizontal chord (grasp to release) shorter than this has no direction one camera
#: can tell (twice :data:`CARRY_NOISE_M`) [m]: the demonstration is not turned.
CHORD_MIN_M = 0.06


def _heading_turn(h_grasp: np.ndarray, h_release: np.ndarray, d0: np.ndarray, dest: np.ndarray) -> float | None:
    """The turn about the vertical [rad] that makes the person's carry (the hand from grasp to
    release, horizontally) head the way the scene's does (from the hand at the grasp, moved by
    ``d0``, to the destination ``dest``).  None when either chord is too short to have a
    direction (:data:`CHORD_MIN_M`).

    A person's layout is not the scene's: the shelf clip's person took the can 36 cm to their
    right and 26 cm down; the kitchen's cup goes 30 cm to the robot's left and 13 cm up.
    Shifted only, blended along the path, the person's path swung 17 cm to the robot's right
    first and then back across, 18 cm in front of its chest at 1.1 m, where the arm lost the
    cup; turned to the scene's heading, its detours lie along the way to the shelf."""
    cp = (np.asarray(h_release, float) - np.asarray(h_grasp, float))[:2]
    ck = (np.asarray(dest, float) - (np.asarray(h_grasp, float) + d0))[:2]
    if np.linalg.norm(cp) < CHORD_MIN_M or np.linalg.norm(ck) < CHORD_MIN_M:
        return None
    a = float(np.arctan2(ck[1], ck[0]) - np.arctan2(cp[1], cp[0]))
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def _turned(demo: Demonstration, center: np.ndarray, angle: float) -> Demonstration:
    """The demonstration turned by ``angle`` [rad] about the vertical through ``center``: every
    joint and object position, every frame (a rigid motion: postures, in the body's frame, keep)."""
    c, sn = np.cos(angle), np.sin(angle)
    R = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
    o = np.asarray(center, float)

    def tr(p) -> tuple[float, float, float]:
        q = R @ (np.asarray(p, float) - o) + o
        return (float(q[0]), float(q[1]), float(q[2]))

    frames = [SkeletonFrame.model_construct(t=f.t, joints={n: tr(v) for n, v in f.joints.items()},
                                            confidence=dict(f.confidence)) for f in demo.frames]
    objects = [ObjectTrack(name=ob.name, t=list(ob.t), positions=[tr(p) for p in ob.positions]) for ob in demo.objects]
    return Demonstration.model_construct(schema_version=demo.schema_version, instruction=demo.instruction,
                                         scene=demo.scene, sensor=demo.sensor, frames=frames, objects=objects,
                                         repairs=list(demo.repairs))


def _onto_articulation(demo: Demonstration, art, anchor: np.ndarray, shift: np.ndarray, g: int, r: int, hand: str,
                       opening: bool | None) -> tuple[np.ndarray, str]:
    """Put the hand's path between grasp and release on the bound articulation's motion.

    One camera sees a hinge radius only when the door swings across the picture; filmed
    end-on (the handle coming toward the camera) it cannot be told, nor a rail's exact
    direction.  The scene's articulation model knows both, so the demonstrated distance is
    kept and laid on it: along the rail for a drawer, on the hinge circle through the handle
    for a door, opening it (joint value up, as the articulation model counts) when the
    instruction opens, closing it when it closes, else in the sense the hand moved.  The encoder's
    line or circle fit then reads the scene's rail or hinge — what the decoder turns about
    on site anyway — and the distance or angle the person showed.
    """
    H = demo.positions(f"HAND_{hand.upper()}") + shift
    r = max(r, g + 1)
    p = H[g:r + 1]
    rel = p - p[0]
    # the direction the hand moved: principal direction of the path, oriented with its net displacement
    u, sv, vt = np.linalg.svd(rel - rel.mean(axis=0), full_matrices=False)
    d = vt[0] if float(vt[0] @ (rel[-1] - rel[0])) >= 0 else -vt[0]
    dist = np.maximum.accumulate(np.linalg.norm(rel, axis=1))  # never back: the hand holds the part
    ja = np.asarray(art.axis, float)
    out = np.empty_like(H)
    if art.kind == "prismatic":
        sign = (1.0 if opening else -1.0) if opening is not None else (1.0 if float(d @ ja) >= 0 else -1.0)
        path = anchor + sign * dist[:, None] * ja
        note = (f"the video cannot tell a rail's direction to a degree: the hand's {100 * dist[-1]:.0f} cm are laid on "
                f"the {art.name}'s rail ({'+' if sign > 0 else '-'}axis)")
    else:
        o = np.asarray(art.anchor, float)
        arm = anchor - o
        arm = arm - ja * float(arm @ ja)
        radius = float(np.linalg.norm(arm))
        tangent = np.cross(ja, arm)
        sign = (1.0 if opening else -1.0) if opening is not None else (1.0 if float(d @ tangent) >= 0 else -1.0)
        ang = sign * 2.0 * np.arcsin(np.clip(dist / (2.0 * radius), 0.0, 1.0))
        base = anchor - o
        path = np.array([o + _rotate(base, ja, a) for a in ang])
        note = (f"the video cannot tell the hinge radius (the handle moves mostly toward the camera): the hand's "
                f"{100 * dist[-1]:.0f} cm are laid on the {art.name}'s hinge circle in the scene (radius "
                f"{100 * radius:.0f} cm, {np.degrees(abs(ang[-1])):.0f}°), left to the decoder's on-site hinge")
    out[g:r + 1] = path
    # the hand before the grasp and after the release moves as shown, relative to the part
    out[:g] = H[:g] - H[g] + anchor
    out[r + 1:] = H[r + 1:] - H[r] + path[-1]
    return shift + (out - H), note


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * float(k @ v) * (1 - np.cos(angle))


def rename_track(demo: Demonstration, old: str, new: str) -> Demonstration:
    """The demonstration with its object track ``old`` named ``new`` (the scene's name)."""
    objs = [o.model_copy(update={"name": new}) if o.name == old else o for o in demo.objects]
    out = demo.model_copy(update={"objects": objs})
    out._cache = dict(demo._cache)
    return out


#: A lift-off or set-down axis leaning more than this from its support's normal is not taken
#: from a video [deg]: the transitions are the hand's first or last ~5 cm, and one camera's
#: depth (from the hand's apparent size) is good to a few centimetres, so such an axis is
#: mostly depth noise (pick-place-can's set-down read 70° off vertical: a place pushing
#: sideways into the shelf).
LEAN_MAX_DEG = 30.0


def level_transitions(document, env: EnvironmentModel, binding: Binding, levelled: set[int] | None = None) -> list[str]:
    """Lift-offs (PC-NC) and set-downs (NC-PC) of a free object whose measured axis leans
    more than :data:`LEAN_MAX_DEG` from the normal of the scene's support they leave or
    reach get that normal instead (the scene's areas are level: up, +z), with a note that
    says so and keeps the measured axis.  Edits ``document`` in place; returns the notes.
    Only for a demonstration whose geometry was placed by the binding (a video's).
    ``levelled``, if given, receives the indices of the levelled tasks."""
    if binding.target is None or any(a.name == binding.target for a in env.articulations):
        return []
    notes: list[str] = []
    up = np.array([0.0, 0.0, 1.0])
    for op in document.operations:
        for i, task in enumerate(op.tasks):
            if task.type not in ("PC-NC", "NC-PC"):
                continue
            normal = up if task.type == "PC-NC" else -up
            axis = np.asarray(task.skill.axis, float)
            lean = float(np.degrees(np.arccos(np.clip(axis @ normal / max(np.linalg.norm(axis), 1e-12), -1.0, 1.0))))
            if lean <= LEAN_MAX_DEG:
                continue
            op.tasks[i] = task.model_copy(update={"skill": task.skill.model_copy(update={"axis": tuple(normal)})})
            if levelled is not None:
                levelled.add(i)
            what = "lift-off" if task.type == "PC-NC" else "set-down"
            notes.append(f"{task.type} at {task.t_start:.2f} s: the video's {what} axis ({axis[0]:+.2f}, {axis[1]:+.2f}, "
                         f"{axis[2]:+.2f}) leans {lean:.0f}° from the support's normal, more than one camera's depth can "
                         f"tell over a few cm (>{LEAN_MAX_DEG:.0f}°): the support's normal "
                         f"({'up' if task.type == 'PC-NC' else 'down'}) is used")
    return notes


# --- the hand, the carry: what the scene decides ------------------------------------------------


def _mirror_code(code):
    """A posture direction seen in a mirror through the body's sagittal plane (left ↔ right).
    A :class:`~lfo_bt.model.posture.Direction`, not its string: ``model_copy(update=...)`` does
    not validate, and a plain string made pydantic warn on every write of the model."""
    from lfo_bt.model.posture import Direction

    if code is None:
        return None
    name = getattr(code, "value", code)
    return Direction("-".join({"left": "right", "right": "left"}.get(w, w) for w in name.split("-")))


def _mirrored_posture(posture):
    """The posture sequence of the other arm: each arm gets the other's codes, mirrored."""
    if posture is None:
        return None
    frames = [f.model_copy(update={"right_upper_arm": _mirror_code(f.left_upper_arm), "right_forearm": _mirror_code(f.left_forearm),
                                   "left_upper_arm": _mirror_code(f.right_upper_arm), "left_forearm": _mirror_code(f.right_forearm)})
              for f in posture.frames]
    return posture.model_copy(update={"frames": frames})


def bind_hand(document, env: EnvironmentModel, binding: Binding) -> list[str]:
    """The robot's hand for the operation: the one on the side of the robot where the operation
    lies in the scene — the bound thing where it is grasped and, if the instruction names one,
    the destination (their mean lateral offset from the robot's base, in its frame).

    A person takes the hand their own layout calls for (the eraser on their right, the right
    hand); the scene's layout is not theirs.  A hand reaching across the robot's midline carries
    its forearm through the space in front of the body, where the other side's furniture stands
    (the kitchen's sponge and shelf are left of the robot: the right hand's approach to the
    sponge was blocked, and the cup was lost on a carry across to the shelf).  When this differs
    from the demonstrated hand, the hand is changed and the postures mirrored (each arm takes the
    other's codes, left and right swapped), with a note.  Edits ``document`` in place."""
    if binding.target is None:
        return []
    pts = [_anchor_of(env, binding.target)[0]]
    if binding.destination is not None:
        pts.append(_anchor_of(env, binding.destination)[0])
    base = np.asarray(env.robot.base_position, float)
    w, x, y, z = env.robot.base_quaternion
    yaw = float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    lateral = float(np.mean([-np.sin(yaw) * (p[0] - base[0]) + np.cos(yaw) * (p[1] - base[1]) for p in pts]))
    side = "left" if lateral > 0 else "right"
    notes: list[str] = []
    for op in document.operations:
        grasp = op.tasks[0]
        shown = grasp.skill.hand
        if grasp.type != "grasp" or shown == side:
            continue
        op.tasks[0] = grasp.model_copy(update={"skill": grasp.skill.model_copy(update={"hand": side})})
        op.tasks[:] = [t.model_copy(update={"posture": _mirrored_posture(t.posture)}) for t in op.tasks]
        notes.append(f"hand: the person used their {shown} hand; in {env.scene!r} the {binding.target}"
                     f"{' and ' + binding.destination if binding.destination else ''} lie {100 * abs(lateral):.0f} cm to the "
                     f"robot's {side} of its midline, so the {side} hand (postures mirrored)")
    return notes


#: A video's hand path is good to a few centimetres (its depth comes from the hand's apparent
#: size): a carry's waypoints that deviate less than this from the straight line between their
#: neighbours are noise, not a shown move [m] (Ramer–Douglas–Peucker tolerance).
CARRY_NOISE_M = 0.03


def _simplified(P: np.ndarray, tol: float) -> np.ndarray:
    """Ramer–Douglas–Peucker: the fewest of ``P``'s points whose polyline stays within ``tol`` of it."""
    if len(P) < 3:
        return P
    a, b = P[0], P[-1]
    ab = b - a
    n = float(np.linalg.norm(ab))
    d = np.linalg.norm(P - a, axis=1) if n < 1e-9 else np.linalg.norm(np.cross(P - a, ab / n), axis=1)
    i = int(np.argmax(d))
    if d[i] <= tol:
        return np.vstack([a, b])
    return np.vstack([_simplified(P[:i + 1], tol)[:-1], _simplified(P[i:], tol)])


def fit_carries(document, env: EnvironmentModel, binding: Binding, levelled: set[int]) -> list[str]:
    """A video's carries (NC-NC) without the jitter one camera adds, ending over the set-down.

    * the waypoints are thinned to those that deviate more than :data:`CARRY_NOISE_M` from
      the line through their neighbours (shelf: 3–5 cm back-and-forth of the hand's depth
      reading, 32 waypoints in a 15 s carry);
    * when the set-down after the carry was levelled (:func:`level_transitions`: its measured
      axis leaned too far to be believed) and the instruction names where the object goes, the
      set-down is straight down, so the carry must end above that place — the destination
      area's centre, where the binding put the hand at the release: the carry's end is moved
      there horizontally, the move blended in along the carry (pick-place-can: the carry ended
      9 cm off the shelf's middle, 4 cm from its edge, and the cup was set down half on it).
    ``levelled``: indices (in each operation's task list) of the levelled set-downs.  Edits
    ``document`` in place; returns the notes."""
    notes: list[str] = []
    dest = _anchor_of(env, binding.destination)[0] if binding.destination is not None else None
    for op in document.operations:
        for i, task in enumerate(op.tasks):
            if task.type != "NC-NC":
                continue
            W = np.asarray(task.skill.waypoints, float)
            S = _simplified(W, CARRY_NOISE_M)
            if len(S) < len(W):
                notes.append(f"NC-NC at {task.t_start:.2f} s: {len(W)} waypoints thinned to {len(S)} (those within "
                             f"{100 * CARRY_NOISE_M:.0f} cm of the line through their neighbours are one camera's depth noise)")
            nxt = op.tasks[i + 1] if i + 1 < len(op.tasks) else None
            if dest is not None and nxt is not None and nxt.type == "NC-PC" and (i + 1) in levelled:
                off = np.zeros(3)
                off[:2] = dest[:2] - S[-1, :2]
                seg = np.linalg.norm(np.diff(S, axis=0), axis=1)
                s = np.concatenate([[0.0], np.cumsum(seg)]) / max(float(seg.sum()), 1e-9)
                S = S + s[:, None] * off[None, :]
                notes.append(f"NC-NC at {task.t_start:.2f} s: its end moved ({100 * off[0]:+.0f}, {100 * off[1]:+.0f}) cm "
                             f"to above the middle of {binding.destination}, where the object is set down (the set-down is "
                             "straight down now), blended in along the carry")
            if dest is not None and nxt is not None and nxt.type == "NC-PC" and len(S) > 2:
                # over the destination the object is held at least as high as where its set-down
                # starts: lower passes there were the person's object resting or sliding on their
                # own support (shelf: slid along the lower board), which over the scene's
                # destination drags it across that surface (the cup caught on the shelf's board)
                a = env.area(binding.destination)
                mid = S[1:-1]  # not the first: the lift-off's end, just off the object's own support
                half = np.asarray(a.size, float)[:2] / 2
                local = np.array([a.local(p)[:2] for p in mid]).reshape(-1, 2)  # in the area's own (turned) frame
                over = np.all(np.abs(local) <= half, axis=1) & (mid[:, 2] < S[-1, 2])
                if over.any():
                    S[1:-1, 2][over] = S[-1, 2]
                    notes.append(f"NC-NC at {task.t_start:.2f} s: {int(over.sum())} waypoint(s) over {binding.destination} "
                                 f"raised to the set-down's start ({S[-1, 2]:.2f} m): lower, the person's object rested on "
                                 "their own support there")
            S, note = _over_supports(S, env, binding)
            if note:
                notes.append(f"NC-NC at {task.t_start:.2f} s: {note}")
            op.tasks[i] = task.model_copy(update={"skill": task.skill.model_copy(update={"waypoints": [tuple(map(float, p)) for p in S]})})
    return notes


#: How far a hand holding an object reaches beyond the object's outline, horizontally [m]: the
#: hand is not in the model, only the object is.  A Dex3 hand holding the kitchen's 4 cm sponge
#: from the side has its palm's back 7 cm from the sponge's centre (5 cm beyond its face), its
#: fingers curled 1.5 cm round the far face; the cup's fingers wrap 2 cm round it.  (The
#: object's footprint is its half-diagonal, which for the sponge adds 3 cm across it.)
CARRY_HAND_REACH_M = 0.05
#: How far above a raised support the held object's underside passes [m]: the furniture's
#: per-reset offsets (≤ 1 cm), the object's sag in the grip (the sponge slid 1.4 cm down the
#: fingers without impratio) and the arm's tracking error on a 0.8× carry.
CARRY_CLEARANCE_M = 0.03
CARRY_SAMPLE_M = 0.01  #: [m] spacing of the samples the carry is checked on


def _over_supports(S: np.ndarray, env: EnvironmentModel, binding: Binding) -> tuple[np.ndarray, str]:
    """The carry ``S`` lifted over the scene's raised supports it would otherwise run through.

    A person's detours are in their own layout: where they swung the eraser left and right
    over an empty table, the kitchen has its shelf beside the wipe area (the bound carry, at
    the person's heights, ran the left wrist onto the shelf's board: 171 N on seed 1).  The scene knows its
    furniture by the areas on it: an area's underside is a support (a table top, a shelf
    board) with furniture below it.  Any area higher than the held object's own support, that
    is neither the destination nor a handle, is an obstacle: along the carry (sampled every
    :data:`CARRY_SAMPLE_M`), wherever the object's footprint (its half-diagonal plus
    :data:`CARRY_HAND_REACH_M`) overlaps that area's footprint and the object's underside is
    less than :data:`CARRY_CLEARANCE_M` above the support, the sample is raised to that
    height; the raised run is then thinned back to waypoints (:data:`CARRY_SAMPLE_M`
    tolerance).  The carry's first and last points stay as they are unless they are
    themselves in the way (the set-down starts where the fit put it).  Supports are taken as
    open from above (a shelf, a table): an enclosed area (inside a fridge or drawer) is not
    something a carry is lifted over, nor does the scene's model name every piece of
    furniture (the cabinet's top is no area) — only what it names is cleared.
    Returns the carry and a note ('' when nothing was in the way)."""
    if binding.target is None or len(S) < 2:
        return S, ""
    objs = {o.name: o for o in env.objects}
    obj = objs.get(binding.target)
    if obj is None or obj.size is None:
        return S, ""
    half_h = float(obj.size[2]) / 2
    reach = float(np.hypot(obj.size[0], obj.size[1])) / 2 + CARRY_HAND_REACH_M
    own = _anchor_of(env, binding.target)[1]
    obstacles = []
    for a in env.areas:
        c, sz = np.asarray(a.center, float), np.asarray(a.size, float)
        support = float(c[2] - sz[2] / 2)
        if a.name == binding.destination or _is_handle(env, a.name) or support <= own + 1e-6:
            continue
        obstacles.append((a.name, c[:2] - sz[:2] / 2, c[:2] + sz[:2] / 2, support + half_h + CARRY_CLEARANCE_M))
    if not obstacles:
        return S, ""
    # dense samples of the polyline, each segment's end kept
    P = [S[0]]
    for a, b in zip(S[:-1], S[1:]):
        n = max(1, int(np.ceil(float(np.linalg.norm(b - a)) / CARRY_SAMPLE_M)))
        P.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    P = np.array(P)
    raised: dict[str, float] = {}
    for name, lo, hi, z_min in obstacles:
        gap = np.linalg.norm(np.maximum(np.maximum(lo - P[:, :2], P[:, :2] - hi), 0.0), axis=1)
        hit = (gap < reach) & (P[:, 2] < z_min)
        if hit.any():
            raised[name] = max(raised.get(name, 0.0), float(np.max(z_min - P[hit, 2])))
            P[hit, 2] = z_min
    if not raised:
        return S, ""
    out = _simplified(P, CARRY_SAMPLE_M)
    what = ", ".join(f"{n} by up to {100 * d:.0f} cm" for n, d in raised.items())
    return out, (f"lifted over the scene's raised supports beside the path ({what}): the object's underside "
                 f"{100 * CARRY_CLEARANCE_M:.0f} cm above each support wherever it, with the hand "
                 f"({100 * CARRY_HAND_REACH_M:.0f} cm round it), would pass over that support's area; "
                 f"{len(S)} waypoints → {len(out)}")


#: A wiping plane that leans less than this from level is the scene's level surface, measured
#: with one camera's depth error (wipe: 26° over a 14 cm stroke is ±3 cm of depth) [deg].
SURFACE_LEAN_MAX_DEG = 45.0


#: [m] the least room a stroke is given along an axis of its area, when the held object is
#: as large as the area along it (then the stroke is a line across it, not a point)
STROKE_ROOM_MIN_M = 0.02


def fit_strokes(document, env: EnvironmentModel, binding: Binding) -> list[str]:
    """A video's wiping strokes (PC-PC) on the scene's surface.

    * the stroke's plane: the scene's areas are level, so a plane that leans less than
      :data:`SURFACE_LEAN_MAX_DEG` is taken as the level surface it was measured on: the stroke
      is projected onto it (its shape seen from above kept) and pressed straight down;
    * where: on the instruction's destination ("wipe the whiteboard" bound to an area), the
      stroke centred on the area (the person's whiteboard stood elsewhere than the kitchen's
      wipe-area) and, when it is larger than the area less the held object's footprint (the
      path is the object's centre; the object stays on the area), scaled down to fit that,
      its shape kept.
    Edits ``document`` in place; returns the notes."""
    notes: list[str] = []
    area = env.area(binding.destination) if binding.destination is not None else None
    objs = {o.name: o for o in env.objects}
    up = np.array([0.0, 0.0, 1.0])
    for op in document.operations:
        for i, task in enumerate(op.tasks):
            if task.type != "PC-PC":
                continue
            sk = task.skill
            u, v = (np.asarray(a, float) for a in sk.plane_axes)
            n = np.cross(u, v)
            n = n / np.linalg.norm(n)
            lean = float(np.degrees(np.arccos(min(1.0, abs(float(n @ up))))))
            if lean > SURFACE_LEAN_MAX_DEG:
                continue
            T = np.asarray(sk.trajectory, float)
            P = np.asarray(sk.origin, float) + T[:, :1] * u + T[:, 1:] * v
            c = P.mean(axis=0)
            c[:2] = (P.max(axis=0)[:2] + P.min(axis=0)[:2]) / 2  # the middle of its extent: it fits the area
            shift, scale = np.zeros(3), 1.0
            where = ""
            if area is not None:
                ext = P.max(axis=0)[:2] - P.min(axis=0)[:2]
                size = np.asarray(area.size, float)[:2]
                # the path is the held object's centre: the object itself stays on the area, so
                # the path fits the area less the object's own footprint (as it rests, in the
                # scene's axes).  The whole area was too much: the kitchen's 14 × 9 cm wipe-area
                # lies 8 cm from the shelf, and the sponge's centre at its edge put the hand
                # beside it against the shelf (the elbow on its board, the force out of band)
                held = objs.get(binding.target)
                foot = np.asarray(held.size, float)[:2] if held is not None and held.size is not None else np.zeros(2)
                room = np.maximum(size - foot, STROKE_ROOM_MIN_M)
                scale = float(min(1.0, *(room / np.maximum(ext, 1e-9))))
                shift[:2] = np.asarray(area.center, float)[:2] - c[:2]
                where = (f"; centred on {binding.destination} (moved {100 * shift[0]:+.0f}, {100 * shift[1]:+.0f} cm)" +
                         (f", scaled ×{scale:.2f} from {100 * ext[0]:.0f} × {100 * ext[1]:.0f} cm to fit its "
                          f"{100 * size[0]:.0f} × {100 * size[1]:.0f} cm less the {binding.target}'s own "
                          f"{100 * foot[0]:.0f} × {100 * foot[1]:.0f} cm" if scale < 1.0 else ""))
            Q = c + shift + scale * (P - c)
            Q[:, 2] = c[2]
            eu, ev = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
            origin = Q[0]
            traj = [(float((q - origin) @ eu), float((q - origin) @ ev)) for q in Q]
            op.tasks[i] = task.model_copy(update={"skill": sk.model_copy(update={
                "origin": tuple(map(float, origin)), "plane_axes": (tuple(eu), tuple(ev)), "trajectory": traj,
                "axis": (0.0, 0.0, -1.0)})})
            notes.append(f"PC-PC at {task.t_start:.2f} s: the stroke's plane leaned {lean:.0f}° (normal "
                         f"({n[0]:+.2f}, {n[1]:+.2f}, {n[2]:+.2f})): one camera's depth over its extent; laid on the level "
                         f"surface and pressed straight down{where}")
    return notes


def seen_postures(document, seen_t: np.ndarray) -> list[str]:
    """Keep only the posture frames of times at which the person's manipulating arm was seen.

    A video's skeleton has gaps (MediaPipe found the body in 16 % of the shelf clip's frames);
    the demonstration bridges them by interpolation, so the posture codes of a gap frame are
    the interpolation's, not the person's (shelf: none of the grasp's 65 frames saw the arm,
    and the interpolated "forward-high" reach sent the hand to the pre-grasp with the elbow up,
    past the cup).  ``seen_t``: the times [s] of the frames in which the arm's shoulder, elbow
    and wrist were all detected.  A task none of whose frames saw the arm has no posture (the
    decoder then leaves the arm to the IK), and so has a carry (NC-NC) or a free object's grasp
    whose arm was last seen more than :data:`POSTURE_END_GAP_S` before its end
    (:func:`_held_by_end_posture`).  Edits ``document`` in place; returns the notes."""
    seen_t = np.asarray(seen_t, float)
    notes: list[str] = []
    for op in document.operations:
        for i, task in enumerate(op.tasks):
            if task.posture is None or not task.posture.frames:
                continue
            keep = [f for f in task.posture.frames if seen_t.size and float(np.min(np.abs(seen_t - f.t))) < 1e-6]
            n_seen = len(keep)
            # a carry, or the grasp of a free object (not a handle's: issue 14 reaches a handle with
            # the arm shape shown on it), whose arm was last seen well before the task's end
            late = (_held_by_end_posture(op.tasks, i) and bool(keep) and task.t_end is not None
                    and task.t_end - keep[-1].t > POSTURE_END_GAP_S)
            if late:
                note = (f"{task.type} at {task.t_start:.2f} s: {n_seen} of its {len(task.posture.frames)} frames saw the arm, "
                        f"none within {POSTURE_END_GAP_S:.1f} s of the task's end (the last at {keep[-1].t:.2f} s, "
                        f"{task.t_end - keep[-1].t:.1f} s before it): no posture, the arm is left to the IK")
                keep = []
            elif len(keep) == len(task.posture.frames):
                continue
            else:
                note = (f"{task.type} at {task.t_start:.2f} s: posture from the {n_seen} of its {len(task.posture.frames)} "
                        "frames that saw the arm (the others are the skeleton's interpolation over a gap)")
            op.tasks[i] = task.model_copy(update={"posture": task.posture.model_copy(update={"frames": keep})})
            notes.append(note)
    return notes


def _held_by_end_posture(tasks, i: int) -> bool:
    """Whether the arm shape at the end of ``tasks[i]`` is what the decoder drives the arm to
    there: a carry (NC-NC, held along it), or the grasp of a free object, one the next task
    lifts off its support (PC-NC) — its reach follows the grasp's posture to the pre-grasp, and
    the lift, the carry, the place and a wipe start from the shape it ends with.  Past the last
    frame that saw the arm, that shape is the one seen then, with the person's hand still on
    its way.  Not a handle's grasp (followed by OR-RV or OP-PR): it is reached with the arm
    shape shown on the handle (issue 14), and the fridge's and the drawer's keep theirs."""
    t = tasks[i]
    return t.type == "NC-NC" or (t.type == "grasp" and i + 1 < len(tasks) and tasks[i + 1].type == "PC-NC")


#: A carry's posture must have been seen this close to the carry's end [s].  Why: the decoder
#: holds the arm along the whole carry as it was where the carry ends
#: (:meth:`~lfo_bt.decoder.context.DecoderContext.posture_targets` takes the frame at
#: ``t_end``), and a frame seen earlier, with the hand still on its way across the scene, is
#: not that.  Wipe: the carry's arm seen in 4 frames at 13.5–13.7 s of a carry to 15.3 s; the
#: person's raised right elbow, mirrored onto the robot's left arm, drove its elbow onto the
#: shelf beside the wipe area (88 N on seed 1, the carry lifted over the shelf) and the carry
#: ended 6 cm short.  Also a free object's grasp (:func:`_held_by_end_posture`): the wipe's
#: grasp was last seen 2.3 s before its end; with that posture the reach to the sponge was
#: blocked (the wrist on the shelf's board), the elbow-in retry took 26 s, and the arm shape it
#: left put the left elbow on the shelf's top board during the stroke (8–25 N, seeds 2 and 4:
#: the force in band for 71–72 % of it, 80 % asked); without it the reach went on seeds 1–5 and
#: the stroke was in band 91–94 % (2026-12-17, the sponge held through the carry; docs/video.md).
#: (An earlier session saw the carry's IK flip the wrist on 3 of 5 seeds without it; not seen
#: on main 8be5aca.)
POSTURE_END_GAP_S = 0.5
