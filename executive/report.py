"""report.html: one page per trial with what a person wants to look at.

The page has the outcome and score sheet, the per-object table, collisions, the tree with its final statuses,
the status timeline (PNG), the annotated camera frames from the artifacts folder, and the versions. It needs
no network: the style is inline and images are linked relative to the page, so the folder can be zipped or
served as it is.
"""

from __future__ import annotations

import html
import os
from collections import OrderedDict
from pathlib import Path
from typing import Any

from executive.artifacts import Artifact, read_index
from executive.results import task_done, write_text_atomic

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:1.5rem auto;
max-width:1150px;color:#222;padding:0 1rem}
h1{font-size:1.5rem;margin-bottom:.2rem}h2{font-size:1.15rem;margin-top:2rem;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.5rem 0;font-size:.9rem}
td,th{border:1px solid #ddd;padding:.25rem .6rem;text-align:left;vertical-align:top}th{background:#f4f4f4}
.badge{display:inline-block;padding:.15rem .6rem;border-radius:.8rem;color:#fff;font-weight:600}
.b-success{background:#2e9e4f}.b-failure,.b-error{background:#d64541}.b-timeout{background:#c77c0e}
.b-interrupted{background:#777}.b-stopped{background:#8e44ad}.b-short{background:#c77c0e}
div.tree{white-space:pre-wrap;font-family:ui-monospace,Menlo,Consolas,monospace;background:#fafafa;
border:1px solid #e4e4e4;padding:.6rem;overflow-x:auto;font-size:.82rem;line-height:1.35}
.st-success{color:#1f7a3b}.st-failure{color:#c0392b;font-weight:600}.st-running{color:#2463b5;font-weight:600}
.st-invalid,.st-none{color:#555}.st-handled{color:#8a6d3b}div.tree summary{cursor:pointer;list-style:none}
.detail{color:#888}.fb{color:#a05a00;font-style:italic}
.frames{display:flex;flex-wrap:wrap;gap:.8rem}.frames figure{margin:0;width:360px}
.frames img{width:100%;border:1px solid #ddd}.frames figcaption{font-size:.8rem;color:#444}
img.timeline{max-width:100%;border:1px solid #ddd}.muted{color:#777}pre.err{background:#fff4f4;padding:.6rem;
overflow-x:auto;font-size:.8rem}
"""


def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value))


def _table(rows: list[dict], columns: list[str]) -> str:
    if not rows:
        return '<p class="muted">none</p>'
    head = "".join(f"<th>{_e(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{_e(r.get(c))}</td>" for c in columns) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _not_placed(result: dict, entries: list[Artifact], artifacts_dir: Any, out: Path) -> list[str]:
    """The section a team reads first after a trial that lost objects: each one not placed, why and when, with
    the camera frame nearest that moment."""
    missing = [o for o in result.get("objects", []) if not o.get("placed_in")]
    if not missing:
        return []
    knocked = {e.get("object"): e.get("time") for e in result.get("events", []) if e.get("event") == "knocked off"}
    parts = ["<h2>Not placed</h2><div class='frames'>"]
    for o in missing:
        rel = o.get("release") or {}
        when = rel.get("time", knocked.get(o.get("id")))
        frame = _nearest(entries, when) if artifacts_dir is not None else None
        caption = f"{o.get('id')} ({o.get('class')}): {o.get('why_not_placed') or o.get('outcome')}"
        if when is not None:
            caption += f" · at {float(when):.1f} s"
        if frame is not None:
            src = _rel(Path(artifacts_dir) / frame.file, out)
            seen = f" · frame at {frame.sim_time:.1f} s ({frame.tag})" if frame.sim_time is not None else ""
            parts.append(
                f"<figure><a href='{_e(src)}'><img src='{_e(src)}' loading='lazy' alt='{_e(o.get('id'))}'></a>"
                f"<figcaption>{_e(caption + seen)}</figcaption></figure>"
            )
        else:
            parts.append(f"<figure><figcaption>{_e(caption)}</figcaption></figure>")
    parts.append("</div>")
    return parts


def _nearest(entries: list[Artifact], when: Any) -> Artifact | None:
    """The saved frame closest in sim time to `when` (None without a time or frames); a picture taken at that
    moment ("moment") before any other within a second of it."""
    timed = [a for a in entries if a.sim_time is not None and a.file]
    if when is None or not timed:
        return None
    return min(
        timed,
        key=lambda a: (
            abs(float(a.sim_time) - float(when)) > 1.0,
            a.tag != "moment",
            abs(float(a.sim_time) - float(when)),
        ),
    )


def _headline(result: dict) -> tuple[str, str]:
    """The page's headline ("5 of 7 placed · 210 of 350 · tree SUCCESS") and its badge's colour class: green
    only when every object is placed and the referee did not stop the robot."""
    out = result.get("outcome") or {}
    status = str(result.get("status", ""))
    text = (
        f"{out.get('placed', 0)} of {out.get('total', 0)} placed · {out.get('score', 0)} of {out.get('max', 0)}"
        f" · tree {status.upper()}"
    )
    if status == "stopped" or result.get("stopped"):
        return text + " · stopped by the referee", "stopped"
    if status in ("error", "interrupted"):
        return text, status
    return text, "success" if task_done(result) else "short"


def _rel(target: str | os.PathLike, base: Path) -> str:
    try:
        return Path(os.path.relpath(Path(target).resolve(), base.resolve())).as_posix()
    except ValueError:
        return Path(target).as_posix()


def render_report(
    result: dict,
    out_dir: str | os.PathLike,
    *,
    tree_html: str = "",
    timeline: str | os.PathLike | None = None,
    artifacts_dir: str | os.PathLike | None = None,
    artifacts: list[Artifact] | None = None,
    video: str | os.PathLike | None = None,
) -> str:
    """The report page as a string; image paths are made relative to `out_dir`."""
    out = Path(out_dir)
    score = result.get("score") or {}
    title = result.get("tree_name") or Path(str(result.get("tree", "tree"))).stem
    headline, badge = _headline(result)
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{_e(title)} — {_e(headline)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{_e(title)} <span class='badge b-{badge}'>{_e(headline)}</span></h1>",
        f"<p class='muted'>{_e(result.get('reason', ''))}</p>",
        "<table>",
    ]
    summary = [
        ("tree", result.get("tree")),
        ("robot", result.get("robot")),
        ("scenario", result.get("scenario") or "the built-in default"),
        ("seed", result.get("seed")),
        ("score", f"{score.get('total', 0)} / {score.get('max', 0)}"),
        ("rulebook", f"{score.get('rulebook')}, {score.get('strategy') or 'no'} strategy"),
        ("sim time", f"{float(result.get('sim_time_s', 0.0)):.1f} s"),
        ("wall time", f"{float(result.get('wall_time_s', 0.0)):.1f} s"),
        ("ticks", result.get("ticks")),
        ("control rate", f"{result.get('control_rate_hz')} Hz"),
    ]
    parts += [f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in summary]
    parts.append("</table>")
    err = result.get("error")
    if err:
        text = err.get("traceback") or f"{err.get('type')}: {err.get('message')}" if isinstance(err, dict) else err
        node = f" in `{err.get('node')}`" if isinstance(err, dict) and err.get("node") else ""
        parts.append(f"<h2>Error{_e(node)}</h2><pre class='err'>{_e(text)}</pre>")
    if result.get("warnings"):
        parts.append("<h2>Warnings</h2><ul>" + "".join(f"<li>{_e(w)}</li>" for w in result["warnings"]) + "</ul>")
    entries = artifacts if artifacts is not None else (read_index(artifacts_dir) if artifacts_dir else [])
    parts.extend(_not_placed(result, entries, artifacts_dir, out))
    parts.append("<h2>Score sheet</h2>")
    if result.get("stopped"):
        stop = result["stopped"]
        parts.append(
            f"<p class='err'>The referee stopped the robot at {_e(stop.get('time'))} s: {_e(stop.get('link'))} hit "
            f"the {_e(stop.get('with'))} with {_e(stop.get('force'))} N. The score stands as it was then.</p>"
        )
    parts.append(_table(list(score.get("items", [])), ["item", "points", "object", "counted", "why"]))
    parts.append(f"<p><b>Total: {_e(score.get('total', 0))}</b> of {_e(score.get('max', 0))}</p>")
    parts.append("<h2>Objects</h2>")
    parts.append(
        _table(
            result.get("objects", []),
            ["id", "class", "colour", "detected_as", "attempts", "grasped", "placed_in", "outcome", "why_not_placed"],
        )
    )
    parts.append("<h2>Collisions</h2>")
    parts.append(_table(result.get("collisions", []), ["time", "link", "with", "severity"]))
    parts.append("<h2>Tree (final statuses)</h2>")
    parts.append(tree_html or '<p class="muted">not available</p>')
    parts.append("<h2>Timeline</h2>")
    if timeline is not None and Path(timeline).is_file():
        parts.append(f"<img class='timeline' src='{_e(_rel(timeline, out))}' alt='node statuses over sim time'>")
    else:
        parts.append('<p class="muted">not available</p>')
    if video is not None and Path(video).is_file():
        rel = _rel(video, out)
        if rel.endswith(".gif"):
            parts.append(f"<h2>Video</h2><img src='{_e(rel)}' alt='observer video' style='max-width:100%'>")
        else:
            parts.append(
                f"<h2>Video</h2><p><a href='{_e(rel)}'>{_e(rel)}</a></p>"
                f"<video controls src='{_e(rel)}' style='max-width:100%'></video>"
            )
    parts.append("<h2>Camera frames</h2>")
    if entries and artifacts_dir is not None:
        groups: OrderedDict[str, list[Artifact]] = OrderedDict()
        for a in entries:
            groups.setdefault(a.tag, []).append(a)
        for tag, items in groups.items():
            parts.append(f"<h3>{_e(tag)} ({len(items)})</h3><div class='frames'>")
            for a in items:
                src = _rel(Path(artifacts_dir) / a.file, out)
                when = f"t={a.sim_time:.1f} s — " if a.sim_time is not None else ""
                parts.append(
                    f"<figure><a href='{_e(src)}'><img src='{_e(src)}' loading='lazy' alt='{_e(tag)}'>"
                    f"</a><figcaption>{_e(when)}{_e(a.caption)}</figcaption></figure>"
                )
            parts.append("</div>")
    else:
        parts.append('<p class="muted">no frames were saved</p>')
    parts.append("<h2>Versions</h2>")
    parts.append(
        _table(
            [{"package": k, "version": v} for k, v in (result.get("versions") or {}).items()],
            ["package", "version"],
        )
    )
    files = result.get("files") or {}
    if files:
        parts.append("<h2>Files</h2><ul>")
        parts += [f"<li><a href='{_e(v)}'>{_e(k)}: {_e(v)}</a></li>" for k, v in files.items() if v]
        parts.append("</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(result: dict, out_dir: str | os.PathLike, **kwargs: Any) -> Path:
    """Write `out_dir/report.html` atomically (see `render_report` for the arguments)."""
    out = Path(out_dir)
    return write_text_atomic(out / "report.html", render_report(result, out, **kwargs))
