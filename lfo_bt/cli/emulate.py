"""``lfo-bt emulate ROBOT``: run a robot emulator — a separate process that speaks the
robot's side of its protocol — for a hardware backend to talk to.

Emulators are plugins in the entry-point group ``lfo_bt.emulators`` (``g1``: the Unitree G1
on its DDS topics, ``plugins.g1_dds.emulator``).  Example::

    lfo-bt emulate g1 --scene kitchen --network lo --domain 17 &
    lfo-bt run task_library/examples/pick-carry-place-cup.json --backend g1-dds --network lo --domain 17

It runs until interrupted (SIGINT/SIGTERM) or for ``--duration`` seconds of robot time.
"""

from __future__ import annotations

import argparse
import importlib.metadata as md

from lfo_bt.errors import UnknownPlugin

GROUP = "lfo_bt.emulators"
#: emulators whose entry point failed to load (a missing extra): told only to whoever asks for one
_FAILED: dict[str, str] = {}


def _emulators() -> dict[str, md.EntryPoint]:
    return {ep.name: ep for ep in md.entry_points(group=GROUP)}


class _LazyRobots(argparse.ArgumentParser):
    """The ``emulate`` parser loads its emulators only when ``emulate`` is the verb: loading
    one imports its simulator and transport (about 0.8 s for the G1), which every other verb
    (``run``, ``show``, …) would otherwise pay at launch."""

    _robots: argparse._SubParsersAction
    _loaded = False

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        if not self._loaded:
            self._loaded = True
            for name, ep in sorted(_emulators().items()):
                try:
                    cli = ep.load()
                except Exception as exc:  # a broken plugin must not take the verb down
                    _FAILED[name] = f"{type(exc).__name__}: {exc}"
                    continue
                rp = self._robots.add_parser(name, help=getattr(cli, "help", ""))
                cli.add_arguments(rp)
                rp.set_defaults(func=cli.run)
        return super().parse_known_args(args, namespace)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("emulate", help="run a robot emulator (e.g. the G1 over DDS)", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    base = type(p)
    p.__class__ = type("EmulateParser", (_LazyRobots, base), {})
    p._robots = p.add_subparsers(dest="robot", metavar="ROBOT", parser_class=base)
    p.set_defaults(func=lambda args: _unknown(args))


def _unknown(args: argparse.Namespace) -> int:
    robot = getattr(args, "robot", None) or "(none given)"
    if robot in _FAILED:
        from lfo_bt.errors import BadInput

        raise BadInput("lfo-bt emulate", f"emulator {robot!r} is installed but failed to load ({_FAILED[robot]}); "
                                         "for the G1: pip install 'lfo-bt[hardware]'")
    raise UnknownPlugin("emulator", robot, list(_emulators()))
