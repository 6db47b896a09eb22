"""The ``lfo-bt`` command line.

Each verb lives in its own module in this package and exposes
``register(subparsers) -> None``, which adds an ``argparse`` sub-parser whose
``func(args) -> int`` runs it.  Verbs are discovered, so adding one is adding a module.

Exit codes: 0 success, 1 the robot failed the task, 2 bad input or usage; 130 / 143 when
``run`` is interrupted (SIGINT / SIGTERM); 141 when the reader of stdout went away
(``lfo-bt posture X --json | head``), quietly, as a shell tool stopped by SIGPIPE.

Whatever a user's file holds, printing it never fails: stdout and stderr escape what they
cannot encode (a lone surrogate from a JSON ``"\ud800"`` or a non-UTF-8 file name) with
backslashes instead of raising.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import pkgutil
import sys

from lfo_bt import __version__
from lfo_bt.errors import BadInput

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_TASK_FAILED", "EXIT_BAD_INPUT"]

EXIT_OK, EXIT_TASK_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_BROKEN_PIPE = 128 + 13  # SIGPIPE


def _safe_streams() -> None:
    """Never crash on printing a user's string: escape what the stream cannot encode."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.reconfigure(errors="backslashreplace")  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):  # not a TextIOWrapper (a test's capture)
            pass


def _quiet_broken_pipe() -> int:
    """The reader of stdout left (``| head``): stop quietly, and keep the interpreter's
    final flush from raising again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
    return EXIT_BROKEN_PIPE


class _Parser(argparse.ArgumentParser):
    """argparse exits 2 on usage errors already; keep that, with our prefix."""


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lfo-bt", description="One-shot robot teaching: encode, inspect and run task models.")
    parser.add_argument("--version", action="version", version=f"lfo-bt {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    _safe_streams()
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
        format="%(levelname)s %(name)s: %(message)s",
    )
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()
        return code
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
