"""`dishwasher validate`, `show`, `skills` and `replay`: tree files and traces, no world needed."""

from __future__ import annotations

import argparse
import contextlib
import re
from pathlib import Path
from typing import Any

import py_trees
from rich.table import Table
from rich.text import Text

from executive import display, registry
from executive.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    add_tree_options,
    console,
    err_console,
    fail,
    json_dump,
    load_all_skills,
    print_diagnostics,
    report_tree_error,
    seed_problem,
    stdout_to_stderr,
    tree_options,
    warn,
)
from executive.errors import Diagnostic, Mark, TreeError
from executive.loader import build_tree, load_tree
from executive.spec import KINDS


def add_parser(subparsers: Any) -> None:
    """Register validate, show, skills and replay."""
    p = subparsers.add_parser(
        "validate",
        help="check tree, scenario, fault and rulebook files (all errors at once, with file:line:column)",
        description="Load and check files without running them: trees (with their includes and imports), "
        "scenarios (with a seeded layout, as `run` makes it), fault files and rulebooks. The kind is told from "
        "the content (`root:` a tree, `objects:` a scenario, `items:` a rulebook, fault names a fault file) or "
        "given with --kind. Exit 0 when all are valid, 2 when any has errors. A tree's `imports:` run python "
        "code: validate says when a module comes from beside the tree.",
    )
    p.add_argument("trees", nargs="+", metavar="FILE", help="YAML files")
    p.add_argument("--kind", choices=FILE_KINDS, default="auto", help="what the files are (default: auto)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="scenarios: the seed of the layout checked")
    p.add_argument("--json", action="store_true", help="print the result as JSON (and nothing else on stdout)")
    add_tree_options(p)
    p.set_defaults(func=cmd_validate)

    p = subparsers.add_parser(
        "show",
        help="print a tree (unicode); write SVG/PNG through Graphviz",
        description="Print a tree as unicode text; with --svg/--png also write a picture "
        "(needs Graphviz `dot`; the .dot file is always written).",
    )
    p.add_argument("tree", metavar="TREE")
    add_tree_options(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--svg", metavar="FILE", help="write an SVG picture")
    g.add_argument("--png", metavar="FILE", help="write a PNG picture")
    p.add_argument("--brief", action="store_true", help="names only, without parameters and keys")
    p.set_defaults(func=cmd_show)

    p = subparsers.add_parser(
        "skills",
        help="list the registered skills: parameters, ports, summary",
        description="List every registered skill (project, plugins, built-ins) with its "
        "parameters (type, default) and blackboard ports.",
    )
    p.add_argument("names", nargs="*", metavar="NAME", help="only these skills (full documentation)")
    p.add_argument(
        "--import",
        dest="imports",
        action="append",
        default=[],
        metavar="MODULE",
        help="also import MODULE (as a tree's `imports:` would)",
    )
    p.add_argument("--kinds", action="store_true", help="also list the built-in node kinds")
    p.add_argument("--json", action="store_true", help="print as JSON")
    p.set_defaults(func=cmd_skills)

    p = subparsers.add_parser(
        "replay",
        help="print the tree with its statuses at a moment of a traced run",
        description="Reconstruct a run from its trace (trace.jsonl): the tree with each "
        "node's status, and the blackboard, at a sim time or tick.",
    )
    p.add_argument("log", metavar="LOG", help="trace file (trace.jsonl in a run's folder)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--at", type=float, metavar="T", help="sim time in seconds (default: the end)")
    g.add_argument("--tick", type=int, metavar="N", help="tick number")
    p.add_argument("--timeline", metavar="PNG", help="also draw the status timeline into PNG")
    p.add_argument("--no-blackboard", action="store_true", help="do not print blackboard values")
    p.set_defaults(func=cmd_replay)


# --- validate ----------------------------------------------------------------------------------------------


FILE_KINDS = ("auto", "tree", "scenario", "faults", "rulebook")
_FAULT_KEYS = {"grasp_slip", "frame_dropout", "depth_burst", "lighting_change", "nudge", "unreachable", "blocked_rack"}
_LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<column>\d+): (?P<message>.*)$", re.S)


def detect_kind(path: str) -> str:
    """What a file is, from its top-level keys (else from its folder's name); 'tree' when nothing tells."""
    from executive.source import decode_text, read_bytes

    raw, _ = read_bytes(path)
    keys = _top_level_keys(decode_text(raw, path, []) or "") if raw is not None else set()
    if "root" in keys:
        return "tree"
    if keys & {"objects", "table", "dishwasher", "lighting", "layout"}:
        return "scenario"
    if keys & {"items", "year"}:
        return "rulebook"
    if keys and keys <= _FAULT_KEYS:
        return "faults"
    folders = {part.lower() for part in Path(path).parts[:-1]}
    for folder, kind in (("scenarios", "scenario"), ("rulebooks", "rulebook"), ("faults", "faults")):
        if folder in folders:
            return kind
    return "tree"


def _top_level_keys(text: str) -> set[str]:
    """The keys of a YAML document's top-level mapping, from the event stream (nothing is built)."""
    import yaml

    keys: set[str] = set()
    depth, is_key = 0, True
    try:
        for ev in yaml.parse(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
            if isinstance(ev, yaml.MappingStartEvent | yaml.SequenceStartEvent):
                if depth == 0 and not isinstance(ev, yaml.MappingStartEvent):
                    return keys  # a list, not a mapping of fields
                depth += 1
            elif isinstance(ev, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                depth -= 1
                if depth == 1:  # a key or value that is a collection has ended
                    is_key = not is_key
                elif depth == 0:
                    break
            elif depth == 1 and isinstance(ev, yaml.ScalarEvent | yaml.AliasEvent):
                if is_key and isinstance(ev, yaml.ScalarEvent):
                    keys.add(ev.value)
                is_key = not is_key
    except yaml.YAMLError:
        pass
    return keys


def validate_tree(path: str, **options: Any) -> tuple[list[Diagnostic], Any]:
    """All diagnostics of one tree file (empty when valid) and its spec; builds the tree too (constructors)."""
    try:
        spec = load_tree(path, **options)
    except TreeError as exc:
        return exc.diagnostics, None
    try:
        py_trees.blackboard.Blackboard.clear()
        build_tree(spec)
    except TreeError as exc:
        return exc.diagnostics, spec
    finally:
        py_trees.blackboard.Blackboard.clear()
    return [], spec


def validate_file(path: str) -> list:
    """All diagnostics of one tree file (empty when valid); builds the tree too, for skill constructors."""
    return validate_tree(path)[0]


def _world_diagnostics(message: str, path: str, kind: str) -> list[Diagnostic]:
    out = []
    for line in message.splitlines():
        m = _LOCATED.match(line)
        if m:
            mark = Mark(m["file"], int(m["line"]), int(m["column"]))
            text, hint = m["message"], ""
        else:
            mark, text, hint = Mark(path, 1, 1), line, ""
        out.append(Diagnostic(mark, text, hint, code=kind))
    return out


def validate_world_file(path: str, kind: str, seed: int = 0) -> list[Diagnostic]:
    """Diagnostics of a scenario (loaded and laid out for `seed`), fault file or rulebook; empty when valid."""
    from executive.source import file_problem

    problem = file_problem(path)
    if problem:
        return [Diagnostic(Mark(path, 1, 1), problem, code="file")]
    try:
        if kind == "scenario":
            from world.scenario import check_scenario

            check_scenario(path, seeds=(seed,))
        elif kind == "faults":
            from world.faults import load_faults

            load_faults(Path(path))
        else:
            from world.rulebook import load_rulebook

            load_rulebook(path if not str(path).isdigit() else Path(path))
    except ValueError as exc:  # ScenarioError and RulebookError are ValueErrors with file:line:column lines
        return _world_diagnostics(str(exc), path, kind)
    return []


def cmd_validate(args: argparse.Namespace) -> int:
    problem = seed_problem(args.seed)
    if problem:
        return fail(problem)
    results: dict[str, list[Diagnostic]] = {}
    kinds: dict[str, str] = {}
    local: dict[str, list[str]] = {}
    options = tree_options(args)
    with stdout_to_stderr() if args.json else contextlib.nullcontext():
        problems = load_all_skills()
        for path in args.trees:
            kind = args.kind if args.kind != "auto" else detect_kind(path)
            kinds[path] = kind
            if kind == "tree":
                diags, spec = validate_tree(path, **options)
                if spec is not None and spec.local_imports:
                    local[path] = list(spec.local_imports)
            else:
                diags = validate_world_file(path, kind, args.seed)
            results[path] = diags
    bad = {p: d for p, d in results.items() if d}
    if args.json:
        json_dump(
            {
                "valid": not bad,
                "files": {p: [d.to_dict() for d in ds] for p, ds in results.items()},
                "kinds": kinds,
                "local_imports": local,
            }
        )
        return EXIT_BAD_INPUT if bad else EXIT_OK
    for path, diags in results.items():
        if diags:
            print_diagnostics(diags)
        else:
            what = "" if kinds[path] == "tree" else f" ({kinds[path]})"
            console.print(Text("✔ ", style="bold green") + Text(f"{path}: valid{what}"))
        for mod in local.get(path, []):
            warn(
                f"{path} imports `{mod}` from beside the tree file: a tree's imports run python code with your "
                "rights, so treat tree files as code (--no-local-imports refuses such modules)"
            )
    if bad:
        if problems and any(d.code == "unknown" for ds in bad.values() for d in ds):
            for p in problems:
                warn(p)
        n = sum(len(d) for d in bad.values())
        err_console.print(
            Text(
                f"{n} error{'s' if n != 1 else ''} in {len(bad)} of {len(results)} file"
                f"{'s' if len(results) != 1 else ''}",
                style="bold red",
            )
        )
        return EXIT_BAD_INPUT
    return EXIT_OK


# --- show --------------------------------------------------------------------------------------------------


def cmd_show(args: argparse.Namespace) -> int:
    problems = load_all_skills()
    try:
        spec = load_tree(args.tree, **tree_options(args))
    except TreeError as exc:
        return report_tree_error(exc, problems)
    root = display.from_spec(spec.root)
    head = Text(f"{spec.name}", style="bold") + Text(
        f"  ({spec.path}, {len(spec.nodes())} nodes"
        + (f", {len(spec.files)} files" if len(spec.files) > 1 else "")
        + (f", {spec.control_rate:g} Hz" if spec.control_rate else "")
        + ")",
        style="dim",
    )
    console.print(head)
    console.print(display.render_rich(root, details=not args.brief))
    target = args.svg or args.png
    if not target:
        return EXIT_OK
    if args.png and not target.lower().endswith(".png"):
        target += ".png"
    if args.svg and not target.lower().endswith(".svg"):
        target += ".svg"
    dot_path, image, message = display.write_image(root, target, title=spec.name)
    if image is None:
        err_console.print(Text(f"wrote {dot_path}", style="green"))
        fail(f"could not write {target}", message)
        return EXIT_FAILED
    console.print(Text(f"wrote {image} and {dot_path}", style="green"))
    return EXIT_OK


# --- skills ------------------------------------------------------------------------------------------------


def _param_text(p: dict) -> str:
    if p["required"]:
        return f"{p['name']}: {p['type']} (required)"
    return f"{p['name']}: {p['type']} = {p['default']!r}"


def _port_text(p: dict) -> str:
    arrow = "←" if p["direction"] == "in" else "→"
    opt = "" if p.get("required", True) or p["direction"] == "out" else " (optional)"
    key = p["default"] or "(must be set)"
    return f"{arrow} {p['name']}: {p['type']} @ {key}{opt}"


def cmd_skills(args: argparse.Namespace) -> int:
    from executive.loader import import_skill_module

    with stdout_to_stderr() if args.json else contextlib.nullcontext():  # --json: nothing else on stdout
        problems = load_all_skills()
        for mod in args.imports:
            why = import_skill_module(mod, Path.cwd())
            if why:
                return fail(f"cannot import `{mod}`: {why}")
    for p in problems:
        warn(p)
    names = args.names or registry.names()
    unknown = [n for n in names if registry.get(n) is None]
    if unknown:
        from executive.errors import did_you_mean

        return fail(
            f"unknown skill {', '.join(f'`{u}`' for u in unknown)}",
            did_you_mean(unknown[0], registry.names()) or "run `dishwasher skills` for the list",
        )
    infos = []
    for n in names:
        cls = registry.get(n)
        d = cls.describe()
        d["module"] = cls.__module__
        infos.append(d)
    if args.json:
        out: dict[str, Any] = {"skills": infos}
        if args.kinds:
            out["kinds"] = [{"kind": k, "category": c, "summary": s} for k, c, s in display.kinds_table()]
        json_dump(out)
        return EXIT_OK
    if args.names or not console.is_terminal:  # through a pipe or into a file: plain blocks, no table to wrap
        for d in infos:
            console.print(Text(d["name"], style="bold cyan") + Text(f"  ({d['module']})", style="dim"))
            console.print(Text((d["doc"] if args.names else d["summary"]) or "(no docstring)"))
            for p in d["params"]:
                console.print("  param " + _param_text(p) + (f" — {p['description']}" if p["description"] else ""))
            for p in d["ports"]:
                console.print("  port  " + _port_text(p) + (f" — {p['description']}" if p["description"] else ""))
            console.print()
        if args.kinds and not args.names:
            console.print(Text("built-in node kinds", style="bold"))
            for k, c, summary in display.kinds_table():
                fields = ", ".join(KINDS[k].options.model_fields) or "no options"
                console.print(Text(f"  {k} ({c}; {fields}): {summary}"))
        return EXIT_OK
    table = Table(title=f"{len(infos)} registered skills", show_lines=True)
    table.add_column("skill", style="bold cyan", no_wrap=True)
    table.add_column("parameters")
    table.add_column("ports")
    table.add_column("summary")
    for d in infos:
        table.add_row(
            d["name"],
            "\n".join(_param_text(p) for p in d["params"]) or "—",
            "\n".join(_port_text(p) for p in d["ports"]) or "—",
            d["summary"],
        )
    console.print(table)
    if args.kinds:
        kt = Table(title="built-in node kinds")
        kt.add_column("kind", style="bold")
        kt.add_column("category")
        kt.add_column("options")
        kt.add_column("summary")
        for k, c, s in display.kinds_table():
            fields = KINDS[k].options.model_fields
            kt.add_row(k, c, ", ".join(fields) or "—", s)
        console.print(kt)
    return EXIT_OK


# --- replay ------------------------------------------------------------------------------------------------


def cmd_replay(args: argparse.Namespace) -> int:
    from executive.trace import TraceError, read_trace, state_at, timeline_png

    try:
        trace = read_trace(args.log)
    except TraceError as exc:
        return fail(str(exc), "give the trace.jsonl of a run (dishwasher run ... --out DIR writes DIR/trace.jsonl)")
    if args.at is not None and args.at < 0:
        return fail(f"--at {args.at}: give a sim time >= 0")
    state = state_at(trace, t=args.at, tick=args.tick)
    try:
        root = display.from_trace(trace.nodes, state.statuses, state.feedback)
    except (KeyError, ValueError, IndexError, TypeError) as exc:
        return fail(f"{args.log}: the trace header's node list is broken ({exc})")
    end = trace.end
    rate = float(trace.header.get("control_rate") or 0) or None
    start = float(trace.header.get("start_time", 0.0))
    last_tick = int(end["tick"]) if end else (trace.records[-1]["tick"] if trace.records else 0)
    if args.tick is not None and rate:
        tick = min(max(args.tick, 0), last_tick)
        where = f"tick {tick}, t = {start + max(tick - 1, 0) / rate:.2f} s"
    elif args.at is not None and rate:
        t = min(args.at, trace.duration)
        where = f"t = {t:.2f} s, tick {min(int((t - start) * rate + 1e-9) + 1, last_tick)}"
    else:
        where = f"tick {state.tick}, t = {state.t:.2f} s"
    if state.tick:
        where += f"; last change at tick {state.tick}"
    total = f"of {trace.duration:.2f} s" + (f", ended {end['status']}" if end else ", cut short")
    console.print(Text(f"{trace.header.get('tree', '')}", style="bold") + Text(f"  {where} ({total})", style="dim"))
    if args.at is not None and args.at > trace.duration + 1e-9:
        warn(f"--at {args.at:g} s is after the end of the run ({trace.duration:.2f} s): showing the end")
    console.print(display.render_rich(root))
    if not args.no_blackboard and state.blackboard:
        table = Table(title="blackboard", show_header=True)
        table.add_column("key", style="bold")
        table.add_column("value")
        import json

        for k in sorted(state.blackboard):
            text = json.dumps(state.blackboard[k], default=str)
            table.add_row(k, text if len(text) <= 160 else text[:157] + "...")
        console.print(table)
    for n in state.notes:
        console.print(Text(n, style="yellow"))
    if args.timeline:
        out = timeline_png(trace, args.timeline)
        console.print(Text(f"wrote {out}", style="green"))
    return EXIT_OK
