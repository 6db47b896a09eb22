"""Encoder daemon of grasp (paper Table II): object, spoken attributes, hand, grasp type (by affordance), grasp location (the area at the hand).
"""

from __future__ import annotations

import numpy as np

from lfo_bt.model.skills import GraspSkill
from lfo_bt.skills.encoding import EncoderContext, Segment, area_near, unit

APPROACH_FRAMES = 15  #: the approach direction is taken over this many frames before the grasp
FROM_ABOVE = -0.8  #: an approach whose direction's z is below this comes from above


__all__ = ["encode", "fit"]

def encode(segment: Segment, context: EncoderContext) -> GraspSkill:
    """A handle's grasp is at its handle area (power on a door, hook on a drawer); a free
    object's at the area under the hand, precision when a cylinder is taken from above."""
    tgt = context.target
    g = context.grasp_frame
    if tgt.kind == "articulation" and context.environment is not None:
        art = context.environment.articulation(tgt.name)
        location = art.handle_area
        grasp_type = "power" if art.kind == "revolute" else "hook"
    else:
        # where the object is (its track), else where the hand is: a hand taking a can from
        # above is over the next area up
        pts = ([tgt.positions[g]] if tgt.positions is not None else []) + [context.hand.p[g]]
        location = area_near(context, pts)
        approach = context.hand.p[g] - context.hand.p[max(0, g - APPROACH_FRAMES)]
        from_above = np.linalg.norm(approach) > 1e-3 and float(unit(approach)[2]) < FROM_ABOVE
        obj = next((o for o in context.environment.objects if o.name == tgt.name), None) if context.environment else None
        shape = obj.attributes.get("shape", "") if obj else ""
        grasp_type = "precision" if from_above and shape == "cylinder" else "power"
    return GraspSkill(object=tgt.name, attributes=dict(tgt.attributes), grasp_type=grasp_type,
                      hand=context.hand.hand, location=location)


def fit(segment: Segment, context: EncoderContext) -> float:
    """A grasp has no path shape: neutral (0 on the
    residual scale of :func:`lfo_bt.skills.encoding.residual_score`)."""
    return 0.0
