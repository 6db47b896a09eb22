"""The public API task plugins build on.  A plugin imports from here, never from the core's
internals (``lfo_bt.decoder.*``, ``lfo_bt.motion.*``, ``lfo_bt.encoder.*``).

* **Writing a task**: :class:`TaskSpec`, :class:`TaskPlugin`, :class:`TaskBehaviour`,
  :class:`Check`, :class:`TaskFailure`, :data:`TRANSITION_TRAVEL_M`.
* **Grasping** (:mod:`lfo_bt.skills.grasping`): grasp geometry, reach-and-close, open-and-retreat.
* **Contact moves** (:mod:`lfo_bt.skills.contact`): move a held object until a surface is felt.
* **Estimation** (:mod:`lfo_bt.skills.estimation`): the decoder's belief under noisy perception
  (felt while held, remembered after, averaged when seen; docs/perception-noise.md).
* **Articulations** (:mod:`lfo_bt.skills.articulation`): drive a held handle along an arc or a
  rail until the joint reads its target, guarded against a part that does not follow.
* **Force** (:mod:`lfo_bt.skills.force`): slide or press under an admittance-regulated force;
  limit the hand's force along an axis; record each task's demonstrated and measured force.
* **Encoding** (:mod:`lfo_bt.skills.encoding`): segments, fits, force directions, fit scores.
* **Retargeting**: :class:`Retargeted` — append ``.as_dict()`` to ``context.retargeted`` when a
  task executes less than was demonstrated (``report.retargeted``).
* **Motion** helpers for tool paths: :func:`line_poses`, :func:`arc_poses`,
  :func:`waypoint_poses`, :func:`rotation_about`.

The decoder context a behaviour receives is :class:`DecoderContext`; its documented members
are the ones listed under "For task plugins" in its docstring.
"""

from lfo_bt.backend import WorldState
from lfo_bt.decoder.behaviour import TaskBehaviour
from lfo_bt.decoder.context import DecoderContext
from lfo_bt.errors import PlanningError, TaskFailure
from lfo_bt.model.skills import SkillParameters, UnitVec3
from lfo_bt.model.taskmodel import Task
from lfo_bt.model.states import ContactState
from lfo_bt.motion.ik import PALM_NORMAL
from lfo_bt.motion.primitives import arc_poses, line_poses, rotation_about, waypoint_poses
from lfo_bt.motion.retarget import Retargeted
from lfo_bt.skills.articulation import ArticulationAim, closed_on_stop, articulation_feedback, drive_handle, force_limit, held_articulation, record_limit, slide_handle, turn_handle
from lfo_bt.skills.clearance import CLEARANCE_M, clear_surfaces, hand_parts
from lfo_bt.skills.contact import CONTACT_FORCE_N, SurfaceContact, move_until_contact, surface_force
from lfo_bt.skills.estimation import WorldEstimator, felt_articulation_value, perception_sigma
from lfo_bt.skills.force import (
    FORCE_MARGIN,
    ForceLimit,
    ForceRecord,
    ForceTrace,
    PressTrace,
    hand_force_along,
    press_force,
    press_in_place,
    record_force,
    regulated_slide,
    supported_weight_N,
)
from lfo_bt.skills.grasping import HAND_TURN, Displacement, GraspPlan, where_is, grasp_plan, grasp_point, handle_point, open_and_retreat, reach_and_grasp
from lfo_bt.skills.grasping import opening_direction, relax_arm  # issue 12: releases that leave the object where it is
from lfo_bt.tasks import TRANSITION_TRAVEL_M, Check, TaskPlugin, TaskSpec

__all__ = [
    "CLEARANCE_M",
    "clear_surfaces",
    "hand_parts",
    # writing a task
    "TaskSpec",
    "TaskPlugin",
    "TaskBehaviour",
    "DecoderContext",
    "Task",
    "WorldState",
    "Check",
    "TaskFailure",
    "PlanningError",
    "TRANSITION_TRAVEL_M",
    "SkillParameters",
    "UnitVec3",
    "ContactState",
    # grasping
    "GraspPlan",
    "grasp_plan",
    "grasp_point",
    "handle_point",
    "reach_and_grasp",
    "open_and_retreat",
    "HAND_TURN",
    "PALM_NORMAL",
    "Displacement",
    "where_is",
    "relax_arm",
    "opening_direction",
    # contact moves
    "SurfaceContact",
    "move_until_contact",
    # estimation under noisy perception (lfo_bt.skills.estimation)
    "WorldEstimator",
    "felt_articulation_value",
    "perception_sigma",
    "surface_force",
    "CONTACT_FORCE_N",
    # retargeting (report.retargeted)
    "Retargeted",
    # articulations
    "ArticulationAim",
    "closed_on_stop",
    "held_articulation",
    "articulation_feedback",
    "drive_handle",
    "turn_handle",
    "slide_handle",
    "force_limit",
    "record_limit",
    # force regulation
    "ForceTrace",
    "regulated_slide",
    # force: presses, limits, the report's per-task force
    "FORCE_MARGIN",
    "ForceLimit",
    "ForceRecord",
    "PressTrace",
    "hand_force_along",
    "press_force",
    "press_in_place",
    "record_force",
    "supported_weight_N",
    # tool paths
    "line_poses",
    "arc_poses",
    "waypoint_poses",
    "rotation_about",
]
