"""Shared pieces of the `dishwasher` subcommands: exit codes, the common options, skill loading, messages."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import pkgutil
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.text import Text

from executive import registry
from executive.errors import Diagnostic, TreeError
from robots import known_robots

EXIT_OK = 0
EXIT_FAILED = 1  # the tree ran and failed or timed out
EXIT_BAD_INPUT = 2  # a bad tree, scenario, option or file; the message names file, line and column
EXIT_INTERRUPTED = 130

ROBOTS = tuple(known_robots())  # every robot with a profile under robots/

console = Console(highlight=False, soft_wrap=True)
err_console = Console(stderr=True, highlight=False, soft_wrap=True)


def add_world_options(p: argparse.ArgumentParser, out_default: str | None = "runs/latest") -> None:
    """The options every command that builds a world takes: --robot, --scenario, --seed, --out."""
    p.add_argument("--robot", choices=ROBOTS, default="hsr", help="robot model (default: hsr)")
    p.add_argument("--scenario", metavar="FILE", default=None, help="scenario YAML (default: the built-in one)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="random seed of the trial (default: 0)")
    p.add_argument("--out", metavar="DIR", default=out_default, help=f"output folder (default: {out_default})")


def add_perception_option(p: argparse.ArgumentParser) -> None:
    """--perception-model PATH|NAME|auto, for the commands that run trials (`run`, `evaluate`)."""
    p.add_argument(
        "--perception-model",
        dest="perception_model",
        default=None,
        metavar="PATH|NAME|auto",
        help="perception model for every look at the table: a model file, a name in skills/perception/models, or "
        "auto (trained for the trial's scenario from 4 rendered scenes at seeds the trials do not use, cached by "
        "the scenario's content); default: the one the robot profile names",
    )


def add_tree_options(p: argparse.ArgumentParser) -> None:
    """--tree-path (folders includes may come from) and --no-local-imports, for the commands that load trees."""
    p.add_argument(
        "--tree-path",
        dest="tree_path",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder that includes may also come from (repeatable; also $DISHWASHER_TREE_PATH). Includes "
        "resolve inside the tree's own folder and the installed trees (dishwasher:subtrees/pick.yaml) otherwise",
    )
    p.add_argument(
        "--no-local-imports",
        dest="no_local_imports",
        action="store_true",
        help="refuse `imports:` of python modules beside the tree file (a tree's imports run code; also "
        "$DISHWASHER_NO_LOCAL_IMPORTS=1)",
    )


def tree_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of `load_tree` that --tree-path and --no-local-imports ask for."""
    out: dict[str, Any] = {}
    if getattr(args, "tree_path", None):
        out["search_path"] = list(args.tree_path)
    if getattr(args, "no_local_imports", False):
        out["local_imports"] = False
    return out


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Send everything written to stdout (by python or at the file-descriptor level) to stderr meanwhile.

    `--json` output is written after this, so an imported module that prints cannot spoil it (a C library's
    buffered `printf`, such as pybullet's banner, is flushed to stderr before stdout comes back).
    """
    sys.stdout.flush()
    _flush_c_stdio()
    try:
        saved = os.dup(1)
        os.dup2(2, 1)
    except OSError:  # no file descriptors to juggle (an embedded interpreter): python-level only
        saved = None
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        _flush_c_stdio()
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)


def _flush_c_stdio() -> None:
    """fflush(NULL): write out what C code buffered for its stdio streams."""
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.CDLL(None).fflush(None)


def add_rulebook_options(p: argparse.ArgumentParser) -> None:
    """--rulebook (the score sheet) and --time-limit (default: the rulebook's), for the commands that run trials."""
    p.add_argument(
        "--rulebook",
        metavar="YEAR|FILE",
        default=None,
        help="score sheet: a year (2018, 2019, 2023, 2024, 2025, 2026) or a rulebook YAML "
        "(default: the scenario's `rulebook:`, else 2018)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="sim-time limit in seconds (default: the rulebook's, 600 s in 2018, 420 s in 2026)",
    )


_loaded_project_skills = False
_skill_problems: list[str] = []


def load_all_skills() -> list[str]:
    """Register every skill the CLI knows: the project's `skills` package (all its modules) and the plugins.

    Returns the problems met (a module or plugin that failed to import), which callers show as warnings;
    skills that did import stay usable.
    """
    global _loaded_project_skills
    if not _loaded_project_skills:
        _loaded_project_skills = True
        try:
            pkg = importlib.import_module("skills")
        except Exception as exc:
            _skill_problems.append(f"the `skills` package failed to import: {type(exc).__name__}: {exc}")
            pkg = None
        if pkg is not None and hasattr(pkg, "__path__"):
            for info in pkgutil.iter_modules(pkg.__path__, prefix="skills."):
                if info.name == "skills.perception":
                    continue  # a pure library without skills
                try:
                    importlib.import_module(info.name)
                except Exception as exc:
                    _skill_problems.append(f"`{info.name}` failed to import: {type(exc).__name__}: {exc}")
    registry.load_plugins()
    return _skill_problems + registry.plugin_errors()


MAX_SEED = 2**64 - 1


def seed_problem(seed: Any) -> str:
    """Why `seed` is not a seed ('' when it is one: an integer from 0 to 2**64 - 1)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        return f"--seed {seed}: give a whole number from 0 to {MAX_SEED}"
    return ""


_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


@contextlib.contextmanager
def signals_as_interrupts() -> Iterator[None]:
    """SIGTERM and SIGHUP stop a run as Ctrl-C does, naming themselves (`executive.runner.Interrupted`).

    The first signal interrupts; later ones are ignored while the run halts and writes its partial result.
    Only in the main thread (elsewhere the handlers cannot be installed, and nothing changes).
    """
    import signal

    from executive.runner import Interrupted

    fired: list[str] = []

    def handler(signum: int, frame: Any) -> None:
        name = signal.Signals(signum).name
        if fired:
            return
        fired.append(name)
        raise Interrupted(name)

    old: dict[int, Any] = {}
    for name in _SIGNALS:
        num = getattr(signal, name, None)
        if num is None:
            continue
        with contextlib.suppress(ValueError, OSError):
            old[num] = signal.signal(num, handler)
    try:
        yield
    finally:
        for num, previous in old.items():
            with contextlib.suppress(ValueError, OSError, TypeError):
                signal.signal(num, previous)


def warn(message: str) -> None:
    err_console.print(Text("warning: ", style="bold yellow") + Text(message))


def fail(message: str, hint: str = "") -> int:
    """Print an error (and hint) to stderr; returns EXIT_BAD_INPUT."""
    err_console.print(Text("error: ", style="bold red") + Text(message))
    if hint:
        err_console.print(Text("  hint: ", style="cyan") + Text(hint))
    return EXIT_BAD_INPUT


def _source_line(file: str, line: int) -> str | None:
    """Line `line` of `file` for a diagnostic (only a regular file within the size limit: never a FIFO)."""
    from executive.source import read_bytes

    raw, _ = read_bytes(file)
    if raw is None:
        return None
    lines = raw.decode("utf-8", errors="replace").split("\n")
    text = lines[line - 1].rstrip("\r") if 0 < line <= len(lines) else None
    return text if text is None or len(text) <= 300 else text[:300] + "…"


def print_diagnostics(diags: list[Diagnostic], stream: Console | None = None, context: bool = True) -> None:
    """Print each diagnostic: `file:line:col: error[code]: message`, the source line, a caret, the hint."""
    out = stream or err_console
    for d in diags:
        t = Text()
        t.append(str(d.mark), style="bold")
        t.append(": ")
        t.append(f"error[{d.code}]", style="bold red")
        t.append(f": {d.message}")
        out.print(t)
        if context and d.mark.line > 0:
            src = _source_line(d.mark.file, d.mark.line)
            if src is not None and src.strip():
                gutter = f"{d.mark.line:>5} | "
                out.print(Text(gutter, style="dim") + Text(src.replace("\t", " ")))
                out.print(Text(" " * (len(gutter) + max(d.mark.column - 1, 0)) + "^", style="bold red"))
        if d.hint:
            out.print(Text("      hint: ", style="cyan") + Text(d.hint))


def report_tree_error(exc: TreeError, problems: list[str] | None = None) -> int:
    """Print a TreeError (and, for unknown skills, why some skill modules did not load); EXIT_BAD_INPUT."""
    print_diagnostics(exc.diagnostics)
    if problems and any(d.code == "unknown" for d in exc.diagnostics):
        for p in problems:
            warn(p)
    n = len(exc.diagnostics)
    err_console.print(Text(f"{n} error{'s' if n != 1 else ''}", style="bold red"))
    return EXIT_BAD_INPUT


def existing_file(path: str, what: str = "file") -> str | None:
    """An error message when `path` is not an existing file, else None."""
    p = Path(path)
    if not p.exists():
        return f"{path}: {what} not found"
    if not p.is_file():
        return f"{path}: not a {what}"
    return None


def is_tty() -> bool:
    return sys.stderr.isatty()


def json_dump(data: Any) -> None:
    import json

    sys.stdout.write(json.dumps(data, indent=2, default=str) + "\n")
