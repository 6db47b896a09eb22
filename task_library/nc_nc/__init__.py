"""NC-NC: Position goal: carry the held object along demonstrated waypoints, free in the air."""

from lfo_bt.model.skills import WaypointsSkill
from lfo_bt.model.states import ContactState
from lfo_bt.tasks import TaskPlugin, TaskSpec

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {v: (("NC-NC",),) for v in ("dip", "soak", "carry", "spray", "mix", "pour", "stir", "shake", "tilt", "hold")}


class NcNcTask(TaskPlugin):
    spec = TaskSpec(
        type="NC-NC",
        start=ContactState.NC,
        end=ContactState.NC,
        skill_model=WaypointsSkill,
        verbs=VERBS,
        control="position",
        summary=__doc__.split(": ", 1)[1],
        applies_to=("free",),
    )


plugin = NcNcTask()
