"""Physical bounds and strict numbers for every model field a person or a fuzzer can write.

A task model says what a robot will do; a number it cannot mean (a 10⁶ N press, a waypoint
100 m away, ``"force": "5"`` read as 5.0, ``true`` read as 1.0) must be refused with its JSON
path, not executed.  The bounds are what the robot and a household scene allow, generously
— a value inside them can still be unreachable on the day (the robot then fails the task,
exit 1); a value outside them cannot be right (bad input, exit 2).

Strict numbers: a JSON number only (an integer is accepted as a float); a string, a
boolean or ``null`` is refused, never coerced.
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import Field

__all__ = [
    "MAX_HAND_FORCE_N",
    "MAX_COORDINATE_M",
    "MAX_LENGTH_M",
    "MAX_ANGLE_RAD",
    "MAX_WAYPOINTS",
    "MAX_DEMONSTRATION_S",
    "MAX_POSTURE_FRAMES",
    "SCENE_MARGIN_M",
    "Number",
    "Coordinate",
    "Length",
    "Seconds",
    "Force",
]

#: The most the G1's arm can push or pull with one hand [N].  Its wrist actuators saturate
#: at 5 N·m with the grasp point about 0.1 m from the wrist, and its shoulder and elbow at
#: 25 N·m with the hand 0.3–0.5 m away: 50 N either way.  ``lfo-bt run --force`` has the
#: same cap, so a model and the command line agree on what the robot can exert.
MAX_HAND_FORCE_N = 50.0
#: Largest |x|, |y|, |z| of any point in a task model [m]: a room around the world origin.
#: Scene-specific checks (``lfo_bt.model.scene_bounds``) are tighter.
MAX_COORDINATE_M = 10.0
#: Longest radius, travel distance or in-plane stroke coordinate a hand can make [m].
MAX_LENGTH_M = 3.0
#: Largest rotation of a hand about a hinge or its own axis [rad] (one full turn).
MAX_ANGLE_RAD = 2.0 * math.pi
#: Most waypoints of one path (1 mm apart along 10 m).
MAX_WAYPOINTS = 10_000
#: Longest demonstration a task's times refer to [s] (an hour).
MAX_DEMONSTRATION_S = 3600.0
#: Most posture frames of one task (an hour at 30 Hz).
MAX_POSTURE_FRAMES = 108_000
#: How far outside the box of a scene's areas and robot mount a position may lie and still
#: belong to the scene [m]: an arm's reach and more, so an unreachable target is still the
#: robot's failure (exit 1), while a position kilometres away is bad input (exit 2).
SCENE_MARGIN_M = 1.0

Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Coordinate = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_COORDINATE_M, le=MAX_COORDINATE_M)]
Length = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_LENGTH_M, le=MAX_LENGTH_M)]
Seconds = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0, le=MAX_DEMONSTRATION_S)]
Force = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0, le=MAX_HAND_FORCE_N,
                               description=f"force magnitude on the axis [N], at most {MAX_HAND_FORCE_N:g} N",
                               json_schema_extra={"unit": "N"})]
