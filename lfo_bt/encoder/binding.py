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
  articulation's handle area; a free object's area), and — when there is a destination —
  so that the hand's position at the release lands over the destination area, as high above
  its support as the hand was above the object's own support at the grasp (the object is put
  down in the bound area as it was picked up from its own; the person's supports need not be
  the scene's).  Between grasp and release the shift is
  blended along the hand's path, so the demonstrated shape of the motion is kept.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from lfo_bt.errors import BadInput
from lfo_bt.model.demonstration import Demonstration, ObjectTrack, SkeletonFrame
from lfo_bt.model.environment import EnvironmentModel

__all__ = ["Binding", "parse_bindings", "noun_phrases", "bind_nouns", "place_in_scene", "rename_track", "level_transitions",
           "PLACE_PREPOSITIONS", "LEAN_MAX_DEG"]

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
    return c, float(c[2] - area.size[2] / 2)


def place_in_scene(demo: Demonstration, env: EnvironmentModel, binding: Binding, grasp_frame: int,
                   release_frame: int, hand: str, opening: bool | None = None) -> tuple[Demonstration, list[str]]:
    """Move an estimated-pose demonstration onto the scene (see the module's docstring).

    ``opening``: for an articulation, whether the instruction opens it (its tasks leave the
    closed stop: OP-PR, OR-RV) or closes it; None lets the hand's direction decide.
    Returns the moved demonstration (positions, object tracks) and a note per step.
    """
    if binding.target is None:
        return demo, []
    t = demo.times()
    track = demo.objects[0] if demo.objects else None
    H = demo.positions(f"HAND_{hand.upper()}")
    start_pt = np.asarray(track.positions[grasp_frame], float) if track is not None else H[grasp_frame]
    anchor0, support0 = _anchor_of(env, binding.target)
    d0 = anchor0 - start_pt
    notes = [f"placed in {env.scene!r}: the {binding.target_phrase or binding.target} at the grasp → "
             f"{binding.target} ({anchor0[0]:+.2f}, {anchor0[1]:+.2f}, {anchor0[2]:+.2f}) m"]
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


def level_transitions(document, env: EnvironmentModel, binding: Binding) -> list[str]:
    """Lift-offs (PC-NC) and set-downs (NC-PC) of a free object whose measured axis leans
    more than :data:`LEAN_MAX_DEG` from the normal of the scene's support they leave or
    reach get that normal instead (the scene's areas are level: up, +z), with a note that
    says so and keeps the measured axis.  Edits ``document`` in place; returns the notes.
    Only for a demonstration whose geometry was placed by the binding (a video's)."""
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
            what = "lift-off" if task.type == "PC-NC" else "set-down"
            notes.append(f"{task.type} at {task.t_start:.2f} s: the video's {what} axis ({axis[0]:+.2f}, {axis[1]:+.2f}, "
                         f"{axis[2]:+.2f}) leans {lean:.0f}° from the support's normal, more than one camera's depth can "
                         f"tell over a few cm (>{LEAN_MAX_DEG:.0f}°): the support's normal "
                         f"({'up' if task.type == 'PC-NC' else 'down'}) is used")
    return notes
