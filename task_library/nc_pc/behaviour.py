"""NC-PC (place): bring the held object along the axis until it rests on a surface, then press
it there with the model's force.

**The force** (``skill.force``, or ``lfo-bt run --force``) is the *press*: how hard the hand
pushes the object onto the surface along the axis, its weight excluded — measured as the
object–surface normal contact force minus the object's weight share
(:func:`lfo_bt.skills.press_force`; the weight is measured while the object is carried, as
what holds it up).  The press is regulated by the admittance loop of the public force skills
(:func:`lfo_bt.skills.press_in_place`) and must measure within ±30 % of the force (at least
±0.3 N) for the postcondition to hold; ``report.tasks[i].force`` gives both figures.
"""

from __future__ import annotations

from dataclasses import dataclass

from lfo_bt.skills import (
    Check,
    DecoderContext,
    ForceRecord,
    PressTrace,
    SurfaceContact,
    Task,
    TaskBehaviour,
    WorldState,
    move_until_contact,
    press_in_place,
    record_force,
    supported_weight_N,
)

MAX_DESCENT_M = 0.12  #: [m] no surface within this distance is a failure
AT_REST_M_S = 0.05  #: [m/s] vertical speed below which the placed object is still
MEANING = "press of the object on the surface along the axis, its weight excluded"


@dataclass(frozen=True)
class PlaceOutcome:
    """The contact the descent felt and the press measured after it."""

    contact: SurfaceContact
    press: PressTrace


class AttachBehaviour(TaskBehaviour):
    def run(self) -> None:
        ctx, side, skill = self.context, self.context.active_hand, self.task.skill
        obj = ctx.held_object(side)
        body = ctx.environment.object(obj).body
        force_N = ctx.force(skill)
        # carried still at the end of the last task: the hand holds all of its weight
        weight_N = supported_weight_N(ctx.world(), side, obj, body)
        record_force(ctx, self.task, ForceRecord(MEANING, float(skill.force), force_N, None))
        self.progress(f"place {obj}")
        contact = move_until_contact(ctx, side, obj, skill.axis, MAX_DESCENT_M, f"place {obj}")
        self.progress(f"{obj} down {contact.moved_m * 100:.1f} cm, on a surface; press {force_N:.1f} N")
        press = press_in_place(ctx, side, obj, body, skill.axis, force_N, weight_N, self.progress, label=f"press {obj}")
        self.outcome = PlaceOutcome(contact, press)
        record_force(ctx, self.task, ForceRecord(MEANING, float(skill.force), force_N, press.median_N, within=press.within))
        self.progress(f"{obj} pressed {press.median_N:.1f}/{force_N:.1f} N")


def behaviour(task: Task, context: DecoderContext) -> AttachBehaviour:
    return AttachBehaviour(task, context)


def postcondition(task: Task, world: WorldState, context: DecoderContext, outcome: object | None = None) -> Check:
    """PC: the object met a surface in the last descent, is nearly still, and was pressed
    within ±30 % (at least ±0.3 N) of the force."""
    side = context.active_hand
    obj = context.held_object(side)
    if obj is None or not isinstance(outcome, PlaceOutcome) or outcome.contact.object != obj:
        return Check(False, "no contact with a surface")
    v = float(abs(world.objects[obj].linear_velocity[2]))
    p = outcome.press
    ok = v < AT_REST_M_S and p.within
    return Check(ok, f"{obj} on a surface, vertical speed {v:.3f} m/s, pressed {p.median_N:.1f} N "
                     f"(asked {p.target_N:.1f} ± {p.band_N():.1f} N)")
