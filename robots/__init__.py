"""Robot description packages: one per robot, used by simulation and kinematics alike.

Each registers a :class:`lfo_bt.robot.RobotDescription` through the ``lfo_bt`` entry-point
group (hook ``lfo_bt_register_robots``).  The engine (``lfo_bt/``) never imports them.
"""
