"""Reading and writing the user's files so that bad input is a clear ``BadInput``, never a
traceback, and a failed write leaves nothing half-written.

Every verb reads JSON and text through here, so one set of rules holds everywhere:

* a file that cannot be read (missing, a directory, no permission) names the file and why;
* text must be UTF-8; a stray byte names the line and column where it sits;
* JSON nested deeper than :data:`MAX_JSON_DEPTH` is refused (naming where), before
  Python's recursive parser or a validator recurses into it;
* an integer with more digits than a float holds (``"timestamp_usec": 1111…`` × 5000)
  becomes ``inf``, which the finite-number checks then refuse with the field's JSON path —
  Python would otherwise raise ``ValueError`` from its 4300-digit guard;
* outputs are checked before work starts (:func:`check_output_path`) and written through a
  temporary file and a rename (:func:`atomic_write`).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from lfo_bt.errors import TOP_LEVEL, BadInput

__all__ = ["atomic_write", "check_output_path", "read_text", "read_json", "parse_json", "MAX_JSON_DEPTH"]

#: Deepest nesting of arrays/objects any lfo-bt file needs is 6 (a recording's
#: frames[].bodies[].joint_positions[][]); 32 leaves room for extensions.
MAX_JSON_DEPTH = 32
#: Integers longer than this are parsed as floats (19 digits: past int64 anyway).
_INT_DIGITS = 18


def read_text(path: str | os.PathLike[str], source: str | None = None) -> str:
    """The file's text (UTF-8), or ``BadInput`` naming the file and, for a bad byte, where."""
    p = Path(path)
    src = source or str(p)
    try:
        data = p.read_bytes()
    except IsADirectoryError:
        raise BadInput(src, "is a directory, not a file") from None
    except FileNotFoundError:
        raise BadInput(src, "no such file") from None
    except OSError as exc:
        raise BadInput(src, f"cannot read: {exc.strerror or exc}") from None
    return decode_utf8(data, src)


def decode_utf8(data: bytes, source: str) -> str:
    """``data`` as UTF-8 text; a stray byte is ``BadInput`` at ``line L, column C``."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        bad = data[exc.start:exc.start + 1].hex()
        raise BadInput(source, [(f"line {line}, column {col}", f"not UTF-8 text (byte 0x{bad})")]) from None


def _too_deep_at(text: str, limit: int) -> tuple[int, int] | None:
    """Line and column where arrays/objects first nest deeper than ``limit`` (strings skipped)."""
    depth, line, col, in_str, esc = 0, 1, 0, False, False
    for ch in text:
        col += 1
        if ch == "\n":
            line, col = line + 1, 0
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return line, col
        elif ch in "]}":
            depth -= 1
    return None


def _deepest(data: Any, limit: int) -> str | None:
    """JSON path of the first container nested deeper than ``limit``, else None (iterative)."""
    stack: list[tuple[Any, int, tuple[Any, ...]]] = [(data, 1, ())]
    while stack:
        node, depth, path = stack.pop()
        if isinstance(node, (dict, list)):
            if depth > limit:
                return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path).lstrip(".") or TOP_LEVEL
            items = node.items() if isinstance(node, dict) else enumerate(node)
            stack.extend((v, depth + 1, (*path, k)) for k, v in items if isinstance(v, (dict, list)))
    return None


def _parse_int(digits: str) -> int | float:
    return int(digits) if len(digits.lstrip("-")) <= _INT_DIGITS else float(digits)


def parse_json(text: str, source: str) -> Any:
    """Parse JSON text; ``BadInput`` (naming line and column, or the JSON path) when it is not
    JSON or nests deeper than :data:`MAX_JSON_DEPTH`."""
    try:
        data = json.loads(text, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise BadInput(source, f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except RecursionError:
        at = _too_deep_at(text, MAX_JSON_DEPTH)
        where = f"line {at[0]}, column {at[1]}" if at else ""
        raise BadInput(source, [(where, f"arrays/objects nested deeper than {MAX_JSON_DEPTH} levels")]) from None
    path = _deepest(data, MAX_JSON_DEPTH)
    if path is not None:
        raise BadInput(source, [(path, f"arrays/objects nested deeper than {MAX_JSON_DEPTH} levels")])
    return data


def read_json(path: str | os.PathLike[str], source: str | None = None) -> Any:
    """Read and parse a JSON file with the rules above."""
    src = source or str(path)
    return parse_json(read_text(path, src), src)


def check_output_path(path: str | os.PathLike[str], flag: str | None = None) -> Path:
    """Refuse, before any work, an output that names a directory or lies in a missing folder."""
    p = Path(path)
    src = str(p)
    if p.is_dir():
        raise BadInput(src, f"{flag + ' ' if flag else ''}names a directory; give a file name inside it")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise BadInput(src, f"{flag + ': ' if flag else ''}the output folder {str(folder)!r} does not exist")
    return p


def _umask() -> int:
    """The process's umask, read from ``/proc`` where it can be (``os.umask`` can only read it
    by setting it, which races with other threads creating files)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    target = check_output_path(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise BadInput(str(target), f"cannot write: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8", "backslashreplace") if isinstance(data, str) else data)
            # mkstemp makes the file 0600; give it the mode a plain open() would (umask applied)
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise BadInput(str(target), f"cannot write: {exc.strerror or exc}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
