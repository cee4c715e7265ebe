"""Did the tree notice the faults the world injected, and did it recover? Judged after a trial, from its trace.

The world counts and logs what it injected (`result["faults"] = {"counts": {kind: n}, "events": [{time, fault,
object, ...}]}`, see `world/faults.py`) but cannot know what the tree concluded. This module adds, to every
event, the verdicts the evaluation reports:

- `detected` (grasp slips only): after the slip (the event's time is when the object left the hand), the
  first verdict of the tree about the grasp was a FAILURE of a skill (the grasp saw empty fingers,
  `verify_grasp` saw the fingers closed or the object still on the table, the carry's `holding` guard saw the
  hand empty, ...), before any `verify_grasp` SUCCESS or any `place` started. `detected_by` names that skill.
  The FAILURE of a skill whose parent ignores it (`failure_is_success`, `failure_is_running`: "back off if
  there is room") is no verdict. A slip after which the trial ended without a verdict is not detected
  (`detected_by` null).
- `recovered`: a fault on an object (a slip, a nudge) is recovered when that object still ended in the rack or
  basket; a fault on the whole trial (frame dropout, depth burst, lighting change, an unreachable object, a
  blocked rack) when the tree still ended with `success` (it went on to the end and left; not a failure,
  a time-out or a crash).

and `faults["detected"]`, `faults["recovered"]`: counts by kind. Pure: reads a trace, writes nothing.
"""

from __future__ import annotations

import copy
from collections import Counter
from pathlib import Path
from typing import Any

# A SUCCESS of one of these after a slip means the tree believed it held the object.
HOLDING_VERDICTS = {"verify_grasp"}
PLACING = {"place"}
DETECTABLE = {"grasp_slip"}
COPED = {"success"}
# A FAILURE under one of these changes nothing in the tree: it is no verdict.
IGNORES_FAILURE = {"failure_is_success", "failure_is_running"}


def _skill_timeline(trace: Any) -> list[tuple[float, str, str]]:
    """(time, skill kind, status letter) of every status change of a skill node, in order (see IGNORES_FAILURE)."""
    kind_of = {str(n["id"]): str(n.get("kind", "")) for n in trace.nodes}
    kinds = {str(n["id"]): str(n.get("kind", "")) for n in trace.nodes if n.get("category", "skill") == "skill"}
    ignored = {str(n["id"]) for n in trace.nodes if kind_of.get(str(n.get("parent"))) in IGNORES_FAILURE}
    out = []
    for rec in trace.records:
        for node, letter in (rec.get("s") or {}).items():
            kind = kinds.get(str(node))
            if kind is not None and not (letter == "F" and str(node) in ignored):
                out.append((float(rec["t"]), kind, letter))
    return out


def slip_verdict(timeline: list[tuple[float, str, str]], t_slip: float) -> tuple[bool, str | None]:
    """Whether the first verdict after a slip at `t_slip` was a skill's FAILURE, and which skill gave it."""
    for t, kind, letter in timeline:
        if t < t_slip - 1e-9:
            continue
        if letter == "F":
            return True, kind
        if (letter == "S" and kind in HOLDING_VERDICTS) or (kind in PLACING and letter in "RS"):
            return False, None
    return False, None


def review_faults(result: dict, trace: Any | None) -> dict:
    """The result's `faults` with `detected`/`recovered` verdicts on each event and counts by kind."""
    faults = result.get("faults")
    if not isinstance(faults, dict) or not isinstance(faults.get("events"), list):
        return faults
    faults = copy.deepcopy(faults)
    placed = {str(o.get("id")): bool(o.get("placed_in")) for o in result.get("objects") or [] if isinstance(o, dict)}
    ended_well = str(result.get("status", "")) in COPED
    timeline = _skill_timeline(trace) if trace is not None else None
    detected: Counter = Counter()
    recovered: Counter = Counter()
    for ev in faults["events"]:
        if not isinstance(ev, dict) or ev.get("skipped"):
            continue
        kind = str(ev.get("fault"))
        if kind in DETECTABLE:
            if timeline is None:
                ev["detected"], ev["detected_by"] = None, None  # no trace: cannot tell
            else:
                ev["detected"], ev["detected_by"] = slip_verdict(timeline, float(ev.get("time", 0.0)))
            if ev["detected"]:
                detected[kind] += 1
        obj = ev.get("object")
        ev["recovered"] = placed[str(obj)] if obj is not None and str(obj) in placed else ended_well
        if ev["recovered"]:
            recovered[kind] += 1
    faults["detected"] = dict(detected)
    faults["recovered"] = dict(recovered)
    faults["injected"] = dict(faults.get("counts") or {})
    return faults


def review_trial(result: dict, out_dir: str | Path) -> dict:
    """`review_faults` with the trial's own trace (`out_dir/trace.jsonl`); the result with `faults` updated."""
    from executive.trace import TraceError, read_trace

    if not isinstance(result.get("faults"), dict):
        return result
    name = (result.get("files") or {}).get("trace", "trace.jsonl")
    try:
        trace = read_trace(Path(out_dir) / name)
    except TraceError:
        trace = None
    return {**result, "faults": review_faults(result, trace)}
