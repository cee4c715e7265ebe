"""result.json: assemble the record of one trial and write it atomically.

Fields (DESIGN.md): `tree`, `robot`, `scenario`, `seed`, `status` (the tree's), `outcome` {`placed`, `total`,
`score`, `max`} (the task's), `sim_time_s`, `wall_time_s`, `score` {`rulebook`, `strategy`, `total`, `max`,
`items`: [{`item`, `points`, `object`, `counted`, `why`}]}, `objects` [{`id`, `class`, `colour`, `detected_as`,
`attempts`, `grasped`, `picked`, `placed_in`, `rests_in`, `outcome`, `release` {`by`, `time`, `height_m`,
`region`}, `why_not_placed`}], `collisions`, `events` (what the robot did to objects it did not hold),
`stopped` (the referee's stop, or None), `versions`; plus `tree_name`, `ticks`, `reason`, `control_rate_hz`,
`time_limit_s`, `rulebook`, `files` and, for an error, `error`.

`status` is one of success, failure, timeout, stopped (the referee stopped the robot), interrupted, error.
Writing goes to a temporary file in the same folder, flushed to disk, then `os.replace`d over the old file: a
reader never sees half a file, and an earlier result survives any failure before the replace.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Any

EMPTY_SCORE = {"rulebook": None, "strategy": None, "total": 0, "max": 0, "items": []}
_DISTS = (
    "dishwasher-bt",
    "py-trees",
    "pybullet",
    "pin",
    "numpy",
    "opencv-python-headless",
    "pydantic",
    "pyyaml",
)


def versions() -> dict[str, str]:
    """Versions of python, the project, its main libraries and (when available) the git commit."""
    out = {"python": platform.python_version()}
    for d in _DISTS:
        try:
            out[d] = metadata.version(d)
        except metadata.PackageNotFoundError:
            continue
    try:
        here = Path(__file__).resolve().parent
        proc = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
        if proc.returncode == 0 and proc.stdout.strip():
            out["git"] = proc.stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        pass
    return out


def object_rows(referee_objects: list[dict], detected: dict[str, str] | None = None) -> list[dict]:
    """Per-object rows in the result's shape from the referee's objects (and what perception called each)."""
    rows = []
    for o in referee_objects or []:
        oid = str(o.get("id", ""))
        row = {
            "id": oid,
            "class": o.get("class"),
            "colour": o.get("colour"),
            "detected_as": (detected or {}).get(oid, o.get("detected_as")),
            "attempts": int(o.get("attempts", 0) or 0),
            "grasped": bool(o.get("grasped", False)),
            "placed_in": o.get("placed_in"),
            "outcome": o.get("outcome"),
        }
        for extra in ("kind", "state", "picked", "rests_in", "release", "why_not_placed"):
            if extra in o:
                row[extra] = o[extra]
        rows.append(row)
    return rows


def build_result(
    *,
    tree: str,
    robot: str,
    scenario: str | None,
    seed: int,
    status: str,
    sim_time: float = 0.0,
    wall_time: float = 0.0,
    referee_report: dict | None = None,
    detected: dict[str, str] | None = None,
    **extra: Any,
) -> dict:
    """The result dict of one trial (see the module docstring); `extra` fields are added as given."""
    report = referee_report or {}
    score = {**EMPTY_SCORE, **(report.get("score") or {})}
    objects = object_rows(report.get("objects", []), detected)
    result = {
        "tree": tree,
        "robot": robot,
        "scenario": scenario,
        "seed": seed,
        "status": status,
        "outcome": {
            "placed": sum(1 for o in objects if o.get("placed_in")),
            "total": len(objects),
            "score": score["total"],
            "max": score["max"],
        },
        "sim_time_s": round(float(sim_time), 4),
        "wall_time_s": round(float(wall_time), 3),
        "score": score,
        "objects": objects,
        "collisions": list(report.get("collisions", [])),
        "events": list(report.get("events", [])),
        "stopped": report.get("stopped"),
        "versions": versions(),
    }
    result.update(extra)
    return result


def task_done(result: dict) -> bool:
    """Whether the task is done, as the report's green badge says: every object placed and no referee stop."""
    out = result.get("outcome") or {}
    return bool(out.get("total")) and out.get("placed") == out.get("total") and not result.get("stopped")


def fell_short(result: dict) -> bool:
    """Whether a trial is one to look into: it did not succeed, left an object unplaced, or hit something hard."""
    return (
        result.get("status") != "success"
        or bool(result.get("stopped"))
        or any(not row.get("placed_in") for row in result.get("objects", []))
        or any(c.get("severity") == "major" for c in result.get("collisions", []))
    )


def _json_default(value: Any) -> Any:
    for attr in ("tolist", "to_dict", "model_dump"):
        f = getattr(value, attr, None)
        if callable(f):
            return f()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, set | frozenset | tuple):
        return list(value)
    return str(value)


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write `text` to `path` through a temporary file and `os.replace` (never a partial file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a result is for everyone who may read the folder
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def _finite(value: Any) -> Any:
    """The value with NaN and infinities replaced by None (JSON has no such numbers)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def write_json_atomic(path: str | os.PathLike, data: Any) -> Path:
    """Serialise first (a value that cannot be written leaves the old file intact), then replace."""
    data = _finite(json.loads(json.dumps(data, default=_json_default)))
    text = json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
    return write_text_atomic(path, text)


def read_result(path: str | os.PathLike) -> dict:
    """Read a result.json (raises OSError / ValueError on a missing or bad file)."""
    return json.loads(Path(path).read_text(encoding="utf-8"))
