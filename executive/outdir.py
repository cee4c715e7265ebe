"""The output folder of a run: checked before anything is built, and never a mix of two runs.

`out_dir_problem(path)` says why a run could not write into `path` (a file is there, it is not writable, it
holds other things than a run's files) without creating anything. `prepare_out_dir(path)` makes the folder;
when it holds an earlier run, every file of that run is moved into `previous_run/` first (the run before that
one is deleted), so a report never shows another run's camera frames and no old video lies beside a result
that does not list it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

PREVIOUS = "previous_run"
# Written by a run: their presence says the folder holds an earlier run.
RUN_MARKERS = ("result.json", "trace.jsonl", "report.html", "tree.txt", "timeline.png", "artifacts")
# Left where they are: the evaluator's capture of the current trial's console (open while the trial runs).
KEEP = ("trial.log",)


def _entries(folder: Path) -> list[str]:
    try:
        return sorted(os.listdir(folder))
    except OSError:
        return []


def holds_run(path: str | os.PathLike) -> bool:
    """Whether the folder holds the files of an earlier run."""
    names = set(_entries(Path(path)))
    return any(m in names for m in RUN_MARKERS)


def out_dir_problem(path: str | os.PathLike) -> str:
    """Why a run could not write into the folder `path` ('' when it can); asks, creates nothing."""
    text = os.fspath(path)
    if not text.strip() or "\x00" in text:
        return f"--out {text!r}: give a folder name"
    p = Path(os.path.abspath(text))
    try:
        if p.exists():
            if not p.is_dir():
                return f"--out {text}: a file is there, not a folder"
            if not os.access(p, os.W_OK | os.X_OK):
                return f"--out {text}: the folder is not writable"
            others = [n for n in _entries(p) if n not in KEEP and n != PREVIOUS]
            if others and not holds_run(p):
                shown = ", ".join(others[:3]) + (", ..." if len(others) > 3 else "")
                return f"--out {text}: the folder holds other files than a run's ({shown}); give a new or empty one"
            return ""
        parent = p.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            return f"--out {text}: {parent} is a file, so the folder cannot be made"
        if not os.access(parent, os.W_OK | os.X_OK):
            return f"--out {text}: the folder cannot be made, {parent} is not writable"
    except OSError as exc:
        return f"--out {text}: {exc.strerror or exc}"
    return ""


def prepare_out_dir(path: str | os.PathLike) -> Path | None:
    """Make the folder; move an earlier run's files into `previous_run/` (returned; None when there was none)."""
    out = Path(path)
    out.mkdir(parents=True, exist_ok=True)
    if not holds_run(out):
        return None
    previous = out / PREVIOUS
    staging = out / f".{PREVIOUS}.new"
    if staging.exists():
        shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    for name in _entries(out):
        if name in KEEP or name in (PREVIOUS, staging.name):
            continue
        os.replace(out / name, staging / name)
    if previous.exists():
        with contextlib.suppress(OSError):
            shutil.rmtree(previous)
    os.replace(staging, previous)
    return previous
