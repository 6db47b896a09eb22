"""Motion for the G1 upper body: kinematics, posture-aware whole-body IK, timing.

* :mod:`lfo_bt.motion.kinematics` – the model (joints, limits, frames, FK);
* :mod:`lfo_bt.motion.ik` – placo IK for hand targets + demonstrated arm postures;
* :mod:`lfo_bt.motion.timing` – toppra time-optimal joint trajectories;
* :mod:`lfo_bt.motion.online` – ruckig jerk-limited moves and safe stops.

Submodules are imported on demand (placo, toppra and ruckig are heavy imports).
"""

__all__: list[str] = []
