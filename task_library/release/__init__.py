"""release: Open the hand and retreat, leaving the object at rest in the release location (Table II)."""

from lfo_bt.model.skills import ReleaseSkill
from lfo_bt.tasks import TaskPlugin, TaskSpec

SUMMARY = __doc__.split(": ", 1)[1]  #: the one-line summary listings show

#: Verbs of Table III this task answers to, and their candidate task sequences.
VERBS = {"drop": (("release",),), "fall": (("release",),)}


class ReleaseTask(TaskPlugin):
    """Letting go without moving what was held (issue 12), in three steps
    (:func:`lfo_bt.skills.open_and_retreat`): the arm is first servoed to zero tension where
    it is (it stops pressing a sponge or pulling a door's handle); the fingers then open while
    the hand backs out the way that frees them (against its approach off a cup, off a flat
    object's side, off a drawer's bar sideways along its front then away from it; a door's bar
    opens in place); last the hand retreats off the object (off a handle: between off the bar
    and away from the face that carries it).  Off a door, no way out may bring the robot's trunk
    or idle arm nearer the panel (as it stands now) than 6 cm, or than they already are; failing
    every way with the waist free and held, the idle arm steps away from the panel first, and on
    a walking robot the base may step last.  Off a drawer, no way out may bring them more than
    1 cm nearer the drawer's centre line (in plan, from the handle into the cabinet).

    The postcondition measures the displacement the release caused (before opening vs
    settled after the retreat, ``notes["release"]``; ``moved_m`` at the handle for a door)
    and says it in its reason.  A release above the 5 mm target does not fail it (it judges
    the state left behind: let go, at rest, in place); the target is checked over seeds by
    ``benchmarks/bench_release.py`` and shown per example by ``lfo-bt eval`` /
    ``benchmarks/bench_run.py``."""

    spec = TaskSpec(
        type="release",
        start=None,
        end=None,
        skill_model=ReleaseSkill,
        verbs=VERBS,
        control="grasp",
        summary=SUMMARY,
    )


plugin = ReleaseTask()
