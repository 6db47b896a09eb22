"""The hooks a plugin may implement.  Only specs live here.

Discovery: every entry point in the group ``lfo_bt`` is loaded and registered on one
``pluggy.PluginManager`` (see :mod:`lfo_bt.plugins`).  Implement a hook with
``from lfo_bt import hookimpl``.

Registration hooks receive a ``register`` callback, so the host validates and
deduplicates what plugins offer (llm's ``register_models(register)`` pattern).  The
per-task hooks are ``firstresult``: every task plugin sees the call and the one whose type
matches answers; the others return ``None``.  :class:`lfo_bt.tasks.TaskPlugin` implements
all four for a task plugin, so a plugin author writes methods, not hook plumbing; a
plugin object that implements the hooks directly works the same way (the core calls only
``pm.hook.*``).

Registration hooks for scenes (``lfo_bt_register_scenes``) let a package add a scene the
MuJoCo backend and ``lfo-bt scene`` find by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pluggy

hookspec = pluggy.HookspecMarker("lfo_bt")


@hookspec
def lfo_bt_register_tasks(register: Callable[[Any], None]) -> None:
    """Called once when the registry is built.  Call ``register(spec)`` with a
    :class:`lfo_bt.tasks.TaskSpec` for each task type the plugin provides (its name, contact
    states, skill-parameter model and verbs)."""


@hookspec
def lfo_bt_register_backends(register: Callable[[str, Callable[..., Any]], None]) -> None:
    """Called once.  Call ``register(name, factory)``; ``factory(scene="kitchen", **options)``
    returns an object implementing :class:`lfo_bt.backend.Backend`."""


@hookspec
def lfo_bt_register_robots(register: Callable[[Any], None]) -> None:
    """Called once.  Call ``register(description)`` with a :class:`lfo_bt.robot.RobotDescription`
    for each robot the plugin describes.  The engine finds a robot by the name of the entry
    point that provides it (``g1 = "robots.g1"``), so name the entry point as the robot."""


@hookspec
def lfo_bt_register_recording_formats(register: Callable[[str, Any], None]) -> None:
    """Called once.  Call ``register(name, reader)``; ``reader.sniff(path) -> bool`` says
    whether it reads a file, ``reader.read(path, environment)`` returns a demonstration."""


@hookspec(firstresult=True)
def lfo_bt_encode_skill(task_type: str, segment: Any, context: Any) -> Any:
    """Encoder daemon: called by the skill-parameter finder for each detected task.  Return the task's filled skill
    parameters (an instance of its skill model) from the demonstration ``segment``, or
    ``None`` if ``task_type`` is not yours."""


@hookspec(firstresult=True)
def lfo_bt_fit_score(task_type: str, segment: Any, context: Any) -> float | None:
    """Called by the task detector to disambiguate candidate task sequences ("open": line or arc?).  Return how
    well ``segment`` fits ``task_type`` — higher is better — or ``None`` if not yours."""


@hookspec(firstresult=True)
def lfo_bt_decoder_behaviour(task: Any, context: Any) -> Any:
    """Called by the tree builder for each task when the tree is built.  Return a ``py_trees`` behaviour that
    executes ``task`` on ``context.backend``, computing on-site parameters from the world
    state at ``initialise()`` — or ``None`` if the task type is not yours."""


@hookspec(firstresult=True)
def lfo_bt_postcondition(task: Any, world: Any, context: Any, outcome: Any) -> Any:
    """Called by the tree builder's check after the task's behaviour (and by evaluators).
    ``outcome`` is what the behaviour left in its ``outcome`` attribute (``None`` if it
    never ran).  Return a :class:`lfo_bt.tasks.Check` saying whether ``world`` is in the
    task's end state, or ``None`` if the task type is not yours."""


@hookspec
def lfo_bt_register_scenes(register: Callable[[str, Any], None]) -> None:
    """Called once.  Call ``register(name, scene)`` for each scene the plugin provides; a scene
    is an object with ``environment(seed=None, randomize=False) -> EnvironmentModel`` and,
    for the simulator, ``build(seed=None, randomize=False, timestep=...) -> BuiltScene``
    (see :mod:`lfo_bt.scene`)."""


@hookspec
def lfo_bt_synthetic_demonstrations(register: Callable[[str, Callable[..., Any]], None]) -> None:
    """Called once by ``lfo-bt synth`` (and :func:`lfo_bt.synth.synthesize`).  Call
    ``register(operation, plan)`` for each operation the plugin can demonstrate
    synthetically; ``plan(env, rng, base, yaw) -> lfo_bt.synth.DemoPlan`` lays out the
    person's hand path in the scene's geometry (``rng`` a ``numpy`` generator, ``base`` and
    ``yaw`` where the person stands), and the core's demonstrator turns it into the same
    Azure Kinect recording and ground truth as its built-in operations (body, tracker
    noise, camera, object track)."""
