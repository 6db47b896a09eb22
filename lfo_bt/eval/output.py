"""What an evaluation leaves in ``--out DIR``, written so a kill at any instant leaves every
file whole: each write goes to a temporary file in the same folder and is renamed over the
old one (:func:`lfo_bt.fileio.atomic_write`).

* ``run.json`` — the configuration (what ``--resume`` must match);
* ``trials.jsonl`` — one line per finished trial, rewritten whole after each trial;
* ``summary.json``, ``summary.csv`` — per group: successes/trials, Wilson interval, robot
  time, real-time factor; the failure histogram;
* ``models/`` — the task models the one-shot loop encoded (re-run one with ``lfo-bt run``);
* ``videos/`` — with ``--video-failures``, an MP4 per failed trial;
* ``success_rate.png``, ``durations.png``, ``failure_reasons.png``.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any

from lfo_bt.errors import BadInput
from lfo_bt.fileio import atomic_write

__all__ = ["OutDir"]


def _write(path: Path, data: str | bytes) -> None:
    """Atomic write, then the permissions a plain ``open()`` would have given (the temporary
    file it was renamed from is private)."""
    atomic_write(path, data)
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)

CSV_FIELDS = ["group", "trials", "successes", "rate", "ci_low", "ci_high", "robot_s_median", "robot_s_p95", "rtf_median",
              "demos", "encode_failures", "retried", "lost", "criterion",
              "grasp_mm_median", "grasp_mm_max", "release_mm_median", "release_mm_max"]


class OutDir:
    """The output folder of one evaluation."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def prepare(self, config: dict[str, Any], resume: bool) -> dict[str, dict[str, Any]]:
        """Check the folder against ``config`` and return the finished trials (by id) to skip.

        A folder with results is refused unless ``resume``; a resume with another
        configuration is refused (the trials would not be the same trials)."""
        p = self.path
        if p.exists() and not p.is_dir():
            raise BadInput(str(p), "--out is a file, not a folder")
        if not p.parent.exists():
            raise BadInput(str(p), "the folder --out is in does not exist")
        old_cfg = p / "run.json"
        trials = p / "trials.jsonl"
        if not resume:
            if trials.exists() or old_cfg.exists():
                raise BadInput(str(p), "holds an earlier evaluation; pass --resume to finish it, or choose another --out")
            return {}
        if not old_cfg.exists():
            raise BadInput(str(p), "--resume: no run.json here (nothing to resume)")
        try:
            before = json.loads(old_cfg.read_text())
        except json.JSONDecodeError as exc:
            raise BadInput(str(old_cfg), f"not valid JSON: {exc.msg} (line {exc.lineno})") from None
        changed = [k for k in sorted(set(before) | set(config)) if k not in ("workers", "address", "video_failures", "timeout_s") and before.get(k) != config.get(k)]
        if changed:
            raise BadInput(str(old_cfg), "--resume with another configuration: " + ", ".join(f"{k} was {before.get(k)!r}, now {config.get(k)!r}" for k in changed))
        done: dict[str, dict[str, Any]] = {}
        if trials.exists():
            for n, line in enumerate(trials.read_text().splitlines(), 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise BadInput(str(trials), f"line {n}: not valid JSON ({exc.msg})") from None
                done[rec["id"]] = rec
        return done

    def start(self, config: dict[str, Any]) -> None:
        self.path.mkdir(exist_ok=True)
        _write(self.path / "run.json", json.dumps(config, indent=2) + "\n")

    def write_trials(self, records: list[dict[str, Any]]) -> None:
        text = "".join(json.dumps(r, separators=(",", ":"), allow_nan=False) + "\n" for r in records)
        _write(self.path / "trials.jsonl", text)

    def write_model(self, name: str, text: str) -> str:
        (self.path / "models").mkdir(exist_ok=True)
        rel = f"models/{name}.json"
        _write(self.path / rel, text)
        return rel

    def write_video(self, trial_id: str, data: bytes) -> str:
        (self.path / "videos").mkdir(exist_ok=True)
        rel = "videos/" + trial_id.replace("/", "-") + ".mp4"
        _write(self.path / rel, data)
        return rel

    def write_summary(self, summary: dict[str, Any], rows: list[dict[str, Any]]) -> None:
        _write(self.path / "summary.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")
        buf = io.StringIO()
        w = csv.DictWriter(buf, CSV_FIELDS, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4f}" if isinstance(v, float) else ("" if v is None else v)) for k, v in r.items()})
        _write(self.path / "summary.csv", buf.getvalue())

    def write_png(self, name: str, data: bytes) -> str:
        _write(self.path / name, data)
        return name
