"""Pictures of a tree: unicode text with statuses (terminal, rich, HTML) and Graphviz DOT -> SVG/PNG.

Every view works on `DisplayNode`s, which come from a loaded tree (`from_spec`), a running tree
(`from_built`, with live statuses) or a trace (`from_trace`, with the statuses at any moment), so `show`,
`replay` and the report draw the same picture.
"""

from __future__ import annotations

import html
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.spec import KINDS, NodeSpec

GLYPH = {"sequence": "→", "selector": "?", "parallel": "⇉", "include": "⧉"}
STATUS_MARK = {"SUCCESS": "✔", "FAILURE": "✘", "RUNNING": "●", "INVALID": "·"}
STATUS_STYLE = {"SUCCESS": "green", "FAILURE": "bold red", "RUNNING": "bold blue", "INVALID": "dim"}
STATUS_FILL = {"SUCCESS": "#c8ebd2", "FAILURE": "#f6c6c3", "RUNNING": "#c9dcf6", "INVALID": "#eeeeee"}
GRAPHVIZ_HINT = (
    "Graphviz `dot` is not installed, so only the .dot file was written. Install it "
    "(Debian/Ubuntu: `sudo apt-get install graphviz`, macOS: `brew install graphviz`, conda: "
    "`conda install graphviz`) and run this again, or render the .dot file with any DOT viewer."
)


@dataclass
class DisplayNode:
    name: str
    kind: str  # composite/decorator kind or the skill's registered name
    category: str  # composite | decorator | skill
    detail: str = ""
    status: str | None = None
    feedback: str = ""
    include: str = ""
    mark: str = ""
    children: list[DisplayNode] = field(default_factory=list)


def from_spec(
    node: NodeSpec, statuses: dict[int, str] | None = None, feedback: dict[int, str] | None = None
) -> DisplayNode:
    """A display tree of a loaded `NodeSpec` tree (statuses and feedback keyed by `id(spec)`, optional)."""
    return DisplayNode(
        name=node.name,
        kind=node.skill or node.kind,
        category=node.category,
        detail=node.detail(),
        status=(statuses or {}).get(id(node)),
        feedback=(feedback or {}).get(id(node), ""),
        include=node.include,
        mark=str(node.mark),
        children=[from_spec(c, statuses, feedback) for c in node.children],
    )


def from_built(built: Any, statuses: list[str] | None = None) -> DisplayNode:
    """A display tree of a `BuiltTree`, with the behaviours' statuses (or `statuses`, parents first)."""
    st = statuses or [b.status.name for b, _ in built.nodes]
    by_spec = {id(s): st[i] for i, (_, s) in enumerate(built.nodes) if i < len(st)}
    fb = {id(s): b.feedback_message or "" for b, s in built.nodes}
    return from_spec(built.spec.root, by_spec, fb)


def from_trace(nodes: list[dict], statuses: list[str] | None = None, feedback: list[str] | None = None) -> DisplayNode:
    """A display tree from a trace header's node list, with the statuses of one moment."""
    made: list[DisplayNode] = []
    root: DisplayNode | None = None
    for n in nodes:
        dn = DisplayNode(
            name=n["name"],
            kind=n.get("kind", ""),
            category=n.get("category", "skill"),
            detail=n.get("detail", ""),
            include=n.get("include", ""),
            mark=n.get("mark", ""),
            status=statuses[n["id"]] if statuses else None,
            feedback=(feedback[n["id"]] if feedback else ""),
        )
        made.append(dn)
        if n["parent"] is None:
            root = dn
        else:
            made[n["parent"]].children.append(dn)
    if root is None:
        raise ValueError("the node list has no root")
    return root


def _walk(node: DisplayNode):
    yield node
    for c in node.children:
        yield from _walk(c)


def _glyph(node: DisplayNode) -> str:
    if node.category == "decorator":
        return "◇"
    if node.category == "skill":
        return "•"
    return GLYPH.get(node.kind, "□")


def _label(node: DisplayNode) -> str:
    if node.name == node.kind:
        return node.name
    return f"{node.name} [{node.kind}]"


def layout(root: DisplayNode, details: bool = True) -> list[tuple[str, DisplayNode, str]]:
    """Lines of the unicode drawing: (prefix with box characters, node, text after the label)."""
    rows: list[tuple[str, DisplayNode, str]] = []

    def walk(node: DisplayNode, prefix: str, last: bool, top: bool) -> None:
        branch = "" if top else ("└── " if last else "├── ")
        extra = []
        if details and node.detail:
            extra.append(node.detail)
        if node.include:
            extra.append(f"⧉ {node.include}")
        rows.append((prefix + branch, node, "  ".join(extra)))
        child_prefix = prefix + ("" if top else ("    " if last else "│   "))
        for i, c in enumerate(node.children):
            walk(c, child_prefix, i == len(node.children) - 1, False)

    walk(root, "", True, True)
    return rows


def render_text(root: DisplayNode, details: bool = True) -> str:
    """The tree as plain unicode text, one node a line, statuses at the end of each line."""
    lines = []
    for prefix, node, extra in layout(root, details):
        status = f"  {STATUS_MARK[node.status]} {node.status.lower()}" if node.status else ""
        fb = f"  — {node.feedback}" if node.feedback and node.status in ("FAILURE", "RUNNING") else ""
        tail = f"  ({extra})" if extra else ""
        lines.append(f"{prefix}{_glyph(node)} {_label(node)}{tail}{status}{fb}")
    return "\n".join(lines)


def render_rich(root: DisplayNode, details: bool = True) -> Any:
    """The tree as a `rich.text.Text` with statuses in colour."""
    from rich.text import Text

    out = Text()
    for i, (prefix, node, extra) in enumerate(layout(root, details)):
        if i:
            out.append("\n")
        out.append(prefix, style="dim")
        style = STATUS_STYLE.get(node.status or "", "")
        out.append(f"{_glyph(node)} ", style="cyan" if node.category != "skill" else "")
        out.append(node.name, style=("bold " if node.category != "skill" else "") + style)
        if node.name != node.kind:
            out.append(f" [{node.kind}]", style="magenta")
        if extra:
            out.append(f"  ({extra})", style="dim")
        if node.status:
            out.append(f"  {STATUS_MARK[node.status]} {node.status.lower()}", style=STATUS_STYLE[node.status])
        if node.feedback and node.status in ("FAILURE", "RUNNING"):
            out.append(f"  — {node.feedback}", style="italic")
    return out


HTML_GLYPH = {"sequence": "→", "selector": "?", "parallel": "‖", "include": "↳"}  # in every common font


def _handled(root: DisplayNode) -> set[int]:
    """ids of the FAILURE nodes below an ancestor that succeeded: a selector's next child, a retry, a
    `failure_is_success` (a loop's normal end) turned them into success, so they are not the trial's fault."""
    out: set[int] = set()

    def walk(node: DisplayNode, under_success: bool) -> None:
        if node.status == "FAILURE" and under_success:
            out.add(id(node))
        for c in node.children:
            walk(c, under_success or node.status == "SUCCESS")

    walk(root, False)
    return out


def render_html(root: DisplayNode, details: bool = True) -> str:
    """The tree as HTML: one line a node, statuses as coloured spans (classes st-success, ...); a subtree that
    wholly succeeded is folded (click to open), a failure that an ancestor absorbed is marked `handled`."""
    handled = _handled(root)
    parts = ['<div class="tree">']

    def line(node: DisplayNode, prefix: str, extra: str) -> str:
        status = "handled" if id(node) in handled else (node.status or "none").lower()
        cls = f"st-{status}"
        glyph = (
            "◇" if node.category == "decorator" else "•" if node.category == "skill" else HTML_GLYPH.get(node.kind, "□")
        )
        out = html.escape(prefix) + html.escape(glyph) + " "
        out += f'<span class="{cls}" title="{html.escape(node.mark)}">{html.escape(_label(node))}</span>'
        if extra:
            out += f' <span class="detail">({html.escape(extra)})</span>'
        if node.status:
            word = "failure, handled" if status == "handled" else node.status.lower()
            out += f' <span class="{cls}">{STATUS_MARK[node.status]} {word}</span>'
        if node.feedback and node.status in ("FAILURE", "RUNNING"):
            out += f' <span class="fb">— {html.escape(node.feedback)}</span>'
        return out

    def all_succeeded(node: DisplayNode) -> bool:
        return all(n.status == "SUCCESS" for n in _walk(node))

    def walk(node: DisplayNode, prefix: str, last: bool, top: bool) -> None:
        branch = "" if top else ("└── " if last else "├── ")
        extra = "  ".join(x for x in (node.detail if details else "", f"↳ {node.include}" if node.include else "") if x)
        text = line(node, prefix + branch, extra)
        child_prefix = prefix + ("" if top else ("    " if last else "│   "))
        folded = node.children and not top and all_succeeded(node)
        if folded:
            n = sum(1 for _ in _walk(node)) - 1
            parts.append(f"<details><summary>{text} <span class='detail'>[{n} more, all succeeded]</span></summary>")
        else:
            parts.append(f"<div>{text}</div>")
        for i, c in enumerate(node.children):
            walk(c, child_prefix, i == len(node.children) - 1, False)
        if folded:
            parts.append("</details>")

    walk(root, "", True, True)
    parts.append("</div>")
    return "".join(parts)  # no text between the lines: the block keeps white space


# --- Graphviz ----------------------------------------------------------------------------------------------


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def to_dot(root: DisplayNode, title: str = "tree") -> str:
    """The tree in Graphviz DOT (top to bottom; fill colours by status when statuses are known)."""
    lines = [
        f'digraph "{_dot_escape(title)}" {{',
        "  rankdir=TB;",
        '  node [fontname="Helvetica", fontsize=10];',
        '  edge [arrowhead=none, color="#777777"];',
    ]
    counter = [0]

    def shape(n: DisplayNode) -> str:
        if n.category == "skill":
            return 'shape=box, style="rounded,filled"'
        if n.category == "decorator":
            return "shape=ellipse, style=filled"
        return {"sequence": "shape=box", "selector": "shape=octagon", "parallel": "shape=parallelogram"}.get(
            n.kind, "shape=box"
        ) + ", style=filled"

    def walk(n: DisplayNode) -> int:
        i = counter[0]
        counter[0] += 1
        label = f"{GLYPH.get(n.kind, '')} {n.name}".strip() if n.category != "skill" else n.name
        if n.name != n.kind:
            label += f"\n[{n.kind}]"
        if n.detail:
            label += "\n" + (n.detail if len(n.detail) <= 60 else n.detail[:57] + "...")
        fill = STATUS_FILL.get(n.status or "", "#ffffff" if n.category == "skill" else "#f4f4f4")
        lines.append(f'  n{i} [label="{_dot_escape(label)}", {shape(n)}, fillcolor="{fill}"];')
        for c in n.children:
            j = walk(c)
            lines.append(f"  n{i} -> n{j};")
        return i

    walk(root)
    lines.append("}")
    return "\n".join(lines) + "\n"


def graphviz_available() -> bool:
    return shutil.which("dot") is not None


def write_image(root: DisplayNode, out: str | Path, title: str = "tree") -> tuple[Path, Path | None, str]:
    """Write `<out>.dot` and, when Graphviz is installed, `out` (format from its suffix: .svg or .png).

    Returns (dot path, image path or None, message). Never raises for a missing Graphviz: the message says
    what to install.
    """
    out = Path(out)
    fmt = out.suffix.lower().lstrip(".") or "svg"
    if fmt not in ("svg", "png"):
        raise ValueError(f"{out}: choose a .svg or .png file name")
    out.parent.mkdir(parents=True, exist_ok=True)
    dot_path = out.with_suffix(".dot")
    dot_path.write_text(to_dot(root, title), encoding="utf-8")
    exe = shutil.which("dot")
    if exe is None:
        return dot_path, None, GRAPHVIZ_HINT
    try:
        proc = subprocess.run(
            [exe, f"-T{fmt}", str(dot_path), "-o", str(out)],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return dot_path, None, f"Graphviz `dot` failed ({exc}); the .dot file is at {dot_path}"
    if proc.returncode != 0:
        return dot_path, None, f"Graphviz `dot` failed: {proc.stderr.strip()[:500]}"
    return dot_path, out, f"wrote {out}"


def kinds_table() -> list[tuple[str, str, str]]:
    """(kind, category, summary) of every built-in node kind, for help texts."""
    return [(k.name, k.category, k.summary) for k in KINDS.values()]
