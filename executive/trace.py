"""Tracing: a compact JSONL log of a run, written while the tree runs, and what can be read back from it.

Format (one JSON object per line, times in sim seconds):

- first line, the header: `{"type": "header", "format": "dishwasher-trace", "version": 1, "tree": ...,
  "nodes": [{"id", "name", "kind", "parent", "mark", "detail", "include"}], "control_rate": ..., "meta":
  {...}}` with the nodes parents first (ids are indices into that list);
- one line per tick in which something changed: `{"tick": n, "t": 1.2, "s": {"3": "R", "4": "S"}, "fb": {"4":
  "why"}, "bb": {"/task/target": value}, "unset": ["/k"], "note": "..."}`; `s` holds the new statuses (S
  success, F failure, R running, I invalid) of the nodes whose status changed, `bb` the blackboard keys
  written (values summarised to JSON), `fb` the feedback message of nodes that changed;
- last line: `{"type": "end", "tick", "t", "status", "reason"}`.

`read_trace` reads it back (also a trace cut short by a crash), `state_at` reconstructs the statuses and the
blackboard at any time or tick, and `timeline_png` draws node statuses over sim time.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import py_trees

FORMAT = "dishwasher-trace"
VERSION = 1
FLUSH_SECONDS = 0.5  # the file is flushed at least this often (wall time), and at every halt and at the end
_LETTER = {"SUCCESS": "S", "FAILURE": "F", "RUNNING": "R", "INVALID": "I"}
STATUS_OF_LETTER = {v: k for k, v in _LETTER.items()}
_MISSING = object()
_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE


class TraceError(Exception):
    """A trace file that cannot be read (names the file and line)."""


# --- summarising blackboard values -----------------------------------------------------------------------


def summarise(value: Any, depth: int = 0) -> Any:
    """A JSON-friendly, bounded summary of a blackboard value (lists cut at 20 items, strings at 200)."""
    if value is None or isinstance(value, bool | int | str):
        return value if not isinstance(value, str) or len(value) <= 200 else value[:200] + "…"
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if depth > 4:
        return f"<{type(value).__name__}>"
    if isinstance(value, py_trees.common.Status):
        return value.name
    if hasattr(value, "to_dict") and callable(value.to_dict):
        try:
            return summarise(value.to_dict(), depth + 1)
        except Exception:  # noqa: S110 - a summary falls back to the type name
            return f"<{type(value).__name__}>"
    if hasattr(value, "model_dump") and callable(value.model_dump):
        try:
            return summarise(value.model_dump(), depth + 1)
        except Exception:
            return f"<{type(value).__name__}>"
    shape = getattr(value, "shape", None)
    if shape is not None and hasattr(value, "dtype") and hasattr(value, "tolist"):
        if getattr(value, "size", 0) <= 16:
            return summarise(value.tolist(), depth + 1)
        return {"array": list(shape), "dtype": str(value.dtype)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: summarise(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value) if f.repr}
    if isinstance(value, dict):
        items = list(value.items())
        out = {str(k): summarise(v, depth + 1) for k, v in items[:20]}
        if len(items) > 20:
            out["…"] = f"{len(items) - 20} more"
        return out
    if isinstance(value, list | tuple | set | frozenset):
        seq = list(value)
        out_list = [summarise(v, depth + 1) for v in seq[:20]]
        if len(seq) > 20:
            out_list.append(f"… {len(seq) - 20} more")
        return out_list
    text = repr(value)
    return text if len(text) <= 200 else text[:200] + "…"


# --- writing ----------------------------------------------------------------------------------------------


class Tracer:
    """Writes the trace of one run (see the module docstring). Give it to `Runner(tracer=...)`.

    `path=None` keeps the lines in memory only (`lines`). Lines go to the file as the ticks happen and are
    flushed at least every FLUSH_SECONDS of wall time, on every halt and at the end, so a killed process
    loses at most the last half second.
    """

    def __init__(
        self,
        path: str | os.PathLike | None,
        meta: dict | None = None,
        blackboard: bool = True,
        keep_in_memory: bool | None = None,
    ):
        self.path = Path(path) if path is not None else None
        self.meta = meta or {}
        self.blackboard = blackboard
        self.keep = keep_in_memory if keep_in_memory is not None else path is None
        self.lines: list[dict] = []
        self._fh: IO[str] | None = None
        self._nodes: list = []
        self._prev: list = []
        self._fb: list = []
        self._index: dict[int, str] = {}
        self._flushed = 0.0
        self._encode = json.dumps
        self._bb_prev: dict[str, Any] = {}
        self.header: dict = {}

    def _emit(self, obj: dict, flush: bool = False) -> None:
        if self.keep:
            self.lines.append(obj)
        if self._fh is not None:
            self._fh.write(self._encode(obj) + "\n")
            now = time.monotonic()
            if flush or now - self._flushed >= FLUSH_SECONDS:
                self._fh.flush()
                self._flushed = now

    def start(self, runner: Any) -> None:
        """Write the header with the tree's nodes (called by `Runner.setup`)."""
        self._nodes = list(runner.nodes)
        index = {id(b): i for i, b in enumerate(self._nodes)}
        nodes = []
        for i, b in enumerate(self._nodes):
            spec = runner.built.spec_of(b) if runner.built is not None else None
            entry = {
                "id": i,
                "name": b.name,
                "kind": (spec.skill or spec.kind) if spec is not None else type(b).__name__.lower(),
                "category": spec.category if spec is not None else _category(b),
                "parent": index.get(id(b.parent)) if b.parent is not None else None,
            }
            if spec is not None:
                entry["mark"] = str(spec.mark)
                entry["detail"] = spec.detail()
                if spec.include:
                    entry["include"] = spec.include
            nodes.append(entry)
        built = runner.built
        self.header = {
            "type": "header",
            "format": FORMAT,
            "version": VERSION,
            "tree": built.spec.name if built is not None else self._nodes[0].name,
            "file": built.spec.path if built is not None else "",
            "control_rate": runner.control_rate,
            "time_limit": runner.time_limit,
            "start_time": runner.clock.now(),
            "nodes": nodes,
            "meta": summarise(self.meta),
        }
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = open(self.path, "w", encoding="utf-8")  # noqa: SIM115 - open for the whole run
        self._encode = json.JSONEncoder(separators=(",", ":"), default=str, allow_nan=False).encode
        self._emit(self.header, flush=True)
        self._prev = [py_trees.common.Status.INVALID] * len(self._nodes)
        self._index = {k: str(v) for k, v in index.items()}
        self._fb = [""] * len(self._nodes)
        self._bb_prev = {}

    def record(self, tick: int, t: float, note: str | None = None, visited: list | None = None) -> None:
        """Log what changed since the last call (called by the runner after every tick).

        `visited` (the behaviours ticked this tick) lets a node that finished again with the same status (a
        retried skill failing twice) be logged each time, not only when its status changes.
        """
        nodes = self._nodes
        prev = self._prev
        changed = None
        statuses = [b.status for b in nodes]
        if statuses != prev:
            changed = {}
            for i, st in enumerate(statuses):
                if st is not prev[i]:
                    changed[str(i)] = _LETTER[st.name]
            self._prev = statuses
        if visited:
            index = self._index
            done = [index.get(id(b)) for b in visited if b.status is _SUCCESS or b.status is _FAILURE]
            if done:
                if changed is None:
                    changed = {}
                for key in done:
                    if key is not None and key not in changed:
                        changed[key] = _LETTER[statuses[int(key)].name]
        line: dict[str, Any] | None = None
        if changed:
            line = {"tick": tick, "t": round(t, 6), "s": changed}
            fb = {}
            for key in changed:
                msg = nodes[int(key)].feedback_message or ""
                if msg != self._fb[int(key)]:
                    self._fb[int(key)] = msg
                    if msg:
                        fb[key] = msg[:300]
            if fb:
                line["fb"] = fb
        if self.blackboard:
            storage = py_trees.blackboard.Blackboard.storage
            bb_prev = self._bb_prev
            if len(storage) != len(bb_prev) or any(v is not bb_prev.get(k, _MISSING) for k, v in storage.items()):
                written = {k: summarise(v) for k, v in storage.items() if v is not bb_prev.get(k, _MISSING)}
                gone = [k for k in bb_prev if k not in storage]
                if line is None:
                    line = {"tick": tick, "t": round(t, 6)}
                if written:
                    line["bb"] = written
                if gone:
                    line["unset"] = gone
                self._bb_prev = dict(storage)
        if note:
            if line is None:
                line = {"tick": tick, "t": round(t, 6)}
            line["note"] = note
        if line is not None:
            self._emit(line, flush=note is not None)

    def finish(self, outcome: Any) -> None:
        """Write the end line and close the file."""
        self._emit(
            {
                "type": "end",
                "tick": outcome.ticks,
                "t": round(self.header.get("start_time", 0.0) + outcome.sim_time, 6),
                "status": outcome.status,
                "reason": outcome.reason,
            }
        )
        self.close()

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def _category(b: Any) -> str:
    if isinstance(b, py_trees.composites.Composite):
        return "composite"
    if isinstance(b, py_trees.decorators.Decorator):
        return "decorator"
    return "skill"


# --- reading ----------------------------------------------------------------------------------------------


@dataclass
class Trace:
    """A trace read back: header, per-tick records, end line (None if the run was cut short)."""

    path: str
    header: dict
    records: list[dict] = field(default_factory=list)
    end: dict | None = None

    @property
    def nodes(self) -> list[dict]:
        return self.header["nodes"]

    @property
    def duration(self) -> float:
        if self.end is not None:
            return float(self.end["t"])
        return float(self.records[-1]["t"]) if self.records else float(self.header.get("start_time", 0.0))


def read_trace(path: str | os.PathLike) -> Trace:
    """Read a JSONL trace; a truncated last line (a crash) is ignored, other faults raise TraceError."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TraceError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TraceError(f"{path}: cannot read the trace ({exc})") from None
    lines = text.splitlines()
    trace: Trace | None = None
    for n, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
        except json.JSONDecodeError as exc:
            if n == len(lines) and trace is not None:
                break  # the run was cut short while writing its last line
            raise TraceError(f"{path}:{n}:{exc.colno}: not a JSON line ({exc.msg})") from None
        if not isinstance(obj, dict):
            raise TraceError(f"{path}:{n}:1: expected a JSON object")
        if trace is None:
            if obj.get("type") != "header" or obj.get("format") != FORMAT:
                raise TraceError(f"{path}:{n}:1: not a dishwasher trace (the first line must be its header)")
            if obj.get("version") != VERSION:
                raise TraceError(f"{path}:{n}:1: trace version {obj.get('version')} is not supported")
            trace = Trace(str(path), obj)
        elif obj.get("type") == "end":
            trace.end = obj
        elif "tick" in obj and "t" in obj:
            trace.records.append(obj)
        else:
            raise TraceError(f"{path}:{n}:1: unexpected line (no tick/t)")
    if trace is None:
        raise TraceError(f"{path}: the trace is empty")
    return trace


@dataclass
class State:
    """Statuses, feedback and blackboard of a traced run at one moment."""

    tick: int
    t: float
    statuses: list[str]
    feedback: list[str]
    blackboard: dict[str, Any]
    notes: list[str]


def state_at(trace: Trace, t: float | None = None, tick: int | None = None) -> State:
    """The state after the last tick at or before sim time `t` (or tick number `tick`); the end if neither."""
    n = len(trace.nodes)
    statuses = ["INVALID"] * n
    feedback = [""] * n
    bb: dict[str, Any] = {}
    notes: list[str] = []
    cur_tick, cur_t = 0, float(trace.header.get("start_time", 0.0))
    for rec in trace.records:
        if tick is not None and rec["tick"] > tick:
            break
        if t is not None and rec["t"] > t + 1e-9:
            break
        cur_tick, cur_t = rec["tick"], rec["t"]
        for k, letter in rec.get("s", {}).items():
            i = int(k)
            if 0 <= i < n:
                statuses[i] = STATUS_OF_LETTER.get(letter, "INVALID")
                feedback[i] = ""
        for k, msg in rec.get("fb", {}).items():
            if 0 <= int(k) < n:
                feedback[int(k)] = msg
        bb.update(rec.get("bb", {}))
        for k in rec.get("unset", []):
            bb.pop(k, None)
        if "note" in rec:
            notes.append(f"t={rec['t']:.2f} s: {rec['note']}")
    return State(cur_tick, cur_t, statuses, feedback, bb, notes)


def final_statuses_before_halt(trace: Trace) -> list[str]:
    """The statuses at the last tick before a halt note (what was running when the run was stopped)."""
    halt_tick = None
    for rec in trace.records:
        if str(rec.get("note", "")).startswith("halted"):
            halt_tick = rec["tick"]
            break
    if halt_tick is None:
        return state_at(trace).statuses
    n = len(trace.nodes)
    statuses = ["INVALID"] * n
    for rec in trace.records:
        if rec["tick"] >= halt_tick and str(rec.get("note", "")).startswith("halted"):
            break
        for k, letter in rec.get("s", {}).items():
            if 0 <= int(k) < n:
                statuses[int(k)] = STATUS_OF_LETTER.get(letter, "INVALID")
    return statuses


def intervals(trace: Trace) -> list[list[tuple[float, float, str]]]:
    """Per node, the (start, end, status) intervals of non-INVALID statuses over sim time.

    A status logged at a tick holds until the node's next logged status; the last ones hold one control
    period past the end of the run. A node that finished again with the same status starts a new interval.
    """
    n = len(trace.nodes)
    open_at: list[tuple[float, str] | None] = [None] * n
    out: list[list[tuple[float, float, str]]] = [[] for _ in range(n)]
    end_t = trace.duration + _period(trace)
    for rec in trace.records:
        t = float(rec["t"])
        for k, letter in rec.get("s", {}).items():
            i = int(k)
            if not 0 <= i < n:
                continue
            status = STATUS_OF_LETTER.get(letter, "INVALID")
            if open_at[i] is not None:
                start, st = open_at[i]
                out[i].append((start, t, st))
            open_at[i] = (t, status) if status != "INVALID" else None
    for i, o in enumerate(open_at):
        if o is not None:
            out[i].append((o[0], max(end_t, o[0]), o[1]))
    return out


def _period(trace: Trace) -> float:
    try:
        rate = float(trace.header.get("control_rate") or 0)
    except (TypeError, ValueError):
        rate = 0.0
    return 1.0 / rate if rate > 0 else 0.0


_COLOURS = {"RUNNING": (59, 125, 216), "SUCCESS": (46, 158, 79), "FAILURE": (214, 69, 65)}
_FADED = 0.22  # how much of its colour the status a node keeps after it finished shows
_ROW = 22  # pixels per node row
_WIDTH = 1100


def _faded(rgb: tuple[int, int, int], alpha: float) -> tuple[int, int, int]:
    return tuple(round(255 + alpha * (c - 255)) for c in rgb)


def _tick_step(span: float, most: int = 10) -> float:
    """A round step (1, 2 or 5 times a power of ten) that gives at most `most` ticks over `span`."""
    raw = max(span, 1e-9) / most
    base = 10.0 ** math.floor(math.log10(raw))
    return next(m * base for m in (1.0, 2.0, 5.0, 10.0) if m * base >= raw)


@functools.cache
def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)  # FreeType's scalable default font (a bitmap one without FreeType)


def _fit(text: str, font: Any, room: float) -> str:
    """`text`, cut with an ellipsis where it is wider than `room` pixels in `font`."""
    if font.getlength(text) <= room:
        return text
    while text and font.getlength(text + "…") > room:
        text = text[:-1]
    return text + "…"


def timeline_png(trace: Trace, path: str | os.PathLike, max_rows: int | None = None, title: str | None = None) -> Path:
    """Draw each node's status over sim time (rows parents first, indented by depth) into a PNG.

    RUNNING is drawn in full colour; a finish (SUCCESS / FAILURE) as a full-colour block one control period wide
    (at least a pixel), and the status it keeps afterwards (until its parent resets it) faded. Dashed lines mark
    the halts. Every ticked node has its row (`max_rows` bounds them); a label longer than half the picture's
    width is cut with an ellipsis. Drawn with Pillow: it is written for every trial of an evaluation.
    """
    from PIL import Image, ImageDraw

    spans = intervals(trace)
    nodes = trace.nodes
    depth = [0] * len(nodes)
    for node in nodes:
        if node["parent"] is not None:
            depth[node["id"]] = depth[node["parent"]] + 1
    ticked = [i for i in range(len(nodes)) if spans[i]]
    rows = ticked if max_rows is None else ticked[:max_rows]
    label_font, small, title_font = _font(11), _font(10), _font(13)
    room = _WIDTH / 2 - 24
    labels = [(12 * depth[i], _fit(str(nodes[i]["name"]), label_font, room - 12 * depth[i])) for i in rows]
    left = 16 + max((x + label_font.getlength(text) for x, text in labels), default=80.0)
    left = int(min(left, _WIDTH / 2))
    top, right = 34, _WIDTH - 12
    plot_bottom = top + _ROW * max(len(rows), 1)
    height = plot_bottom + 44  # the axis and its label below the plot
    image = Image.new("RGB", (_WIDTH, height), "white")
    draw = ImageDraw.Draw(image)

    start_t = float(trace.header.get("start_time", 0.0))
    end_t = max(trace.duration + _period(trace), start_t + 1e-3)
    scale = (right - left) / (end_t - start_t)
    period = max(_period(trace), 1.0 / scale)  # a finish stays at least a pixel wide

    def x_of(t: float) -> float:
        return left + (t - start_t) * scale

    step = _tick_step(end_t - start_t)
    tick = math.ceil(start_t / step) * step
    while tick <= end_t + 1e-9:
        x = x_of(tick)
        draw.line([(x, top), (x, plot_bottom)], fill=(232, 232, 232))
        draw.line([(x, plot_bottom), (x, plot_bottom + 4)], fill="black")
        draw.text((x, plot_bottom + 6), f"{tick:g}", fill="black", font=small, anchor="mt")
        tick += step
    draw.text(((left + right) / 2, height - 6), "sim time (s)", fill="black", font=label_font, anchor="md")

    for row, (i, (indent, text)) in enumerate(zip(rows, labels, strict=True)):
        y0, y1 = top + row * _ROW + 3, top + (row + 1) * _ROW - 3
        draw.text((8 + indent, (y0 + y1) / 2), text, fill="black", font=label_font, anchor="lm")
        for s, e, status in spans[i]:
            if status not in _COLOURS:
                continue
            colour = _COLOURS[status]
            if status != "RUNNING" and e - s > period:
                draw.rectangle([x_of(s), y0, x_of(e), y1], fill=_faded(colour, _FADED))
            finish = max(e - s, period) if status == "RUNNING" else period
            draw.rectangle([x_of(s), y0, max(x_of(s + finish) - 1, x_of(s)), y1], fill=colour)
    if not rows:
        draw.text(
            ((left + right) / 2, top + _ROW / 2), "no node finished a tick", fill="black", font=label_font, anchor="mm"
        )
    for rec in trace.records:
        if str(rec.get("note", "")).startswith("halted"):
            x = x_of(float(rec["t"]))
            for y in range(top, plot_bottom, 8):
                draw.line([(x, y), (x, min(y + 4, plot_bottom))], fill=(68, 68, 68), width=1)
    draw.rectangle([left, top, right, plot_bottom], outline="black")

    status = trace.end["status"] if trace.end else "cut short"
    heading = title or f"{trace.header.get('tree', '')}: {status} at {trace.duration:.1f} s"
    draw.text((left, top - 8), heading, fill="black", font=title_font, anchor="ld")
    x = right
    for name, colour in reversed(_COLOURS.items()):  # the legend, right-aligned above the plot
        width = small.getlength(name.lower())
        x -= width
        draw.text((x, top - 9), name.lower(), fill="black", font=small, anchor="ld")
        x -= 18
        draw.rectangle([x, top - 18, x + 12, top - 11], fill=colour)
        x -= 14
    if len(rows) < len(ticked):
        draw.text(
            (left, plot_bottom + 22),
            f"(first {len(rows)} of {len(ticked)} ticked nodes)",
            fill="black",
            font=small,
            anchor="lt",
        )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    image.save(out, format="PNG")
    return out
