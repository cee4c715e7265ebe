"""The `dishwasher` command line.

Each subcommand lives in a module of this package that exposes `add_parser(subparsers)`: it adds its
subparser(s) and sets `func` (a function `args -> exit code`) with `set_defaults(func=...)`. `main()` imports
the fixed list `SUBCOMMAND_MODULES` in order. A module that is missing or fails to import is not skipped
silently: its commands still appear, marked unavailable, and running one prints why (exit 2).

Exit codes: 0 success, 1 the tree ran and failed or timed out, 2 bad input (the message names file, line and
column), 130 interrupted by Ctrl-C, 143 by SIGTERM, 129 by SIGHUP (a partial result is still written).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence

from executive.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, err_console, fail, seed_problem, signals_as_interrupts

# (module, the commands it provides): the commands are listed so that a missing module still shows up
SUBCOMMAND_MODULES: list[tuple[str, tuple[str, ...]]] = [
    ("executive.cli.run", ("run",)),
    ("executive.cli.trees", ("validate", "show", "skills", "replay")),
    ("executive.cli.scene", ("scene",)),
    ("executive.cli.perception", ("train-perception", "perception-eval")),
    ("executive.cli.evaluate", ("evaluate",)),
]


def _unavailable(subparsers: argparse._SubParsersAction, command: str, module: str, why: str) -> None:
    p = subparsers.add_parser(command, help=f"(unavailable: {why})", add_help=True)
    p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)

    def run(_args: argparse.Namespace) -> int:
        return fail(f"`dishwasher {command}` is unavailable: {why}", f"it is provided by the module {module}")

    p.set_defaults(func=run)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand module registered (see the module docstring)."""
    parser = argparse.ArgumentParser(
        prog="dishwasher",
        description="Behaviour-tree task executive for the RoboCup@Home dishwasher challenge.",
        epilog="Exit codes: 0 success, 1 the tree failed or timed out, 2 bad input, 130 interrupted (143 SIGTERM, "
        "129 SIGHUP).",
    )
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks of internal errors")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module, commands in SUBCOMMAND_MODULES:
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            why = "not installed in this build" if exc.name == module else f"it needs `{exc.name}` ({exc})"
            for c in commands:
                _unavailable(subparsers, c, module, why)
            continue
        except Exception as exc:  # a broken module must not take the other commands down
            for c in commands:
                _unavailable(subparsers, c, module, f"{module} failed to import: {type(exc).__name__}: {exc}")
            continue
        add = getattr(mod, "add_parser", None)
        if add is None:
            for c in commands:
                _unavailable(subparsers, c, module, f"{module} has no add_parser(subparsers)")
            continue
        before = set(subparsers.choices)
        add(subparsers)
        for c in commands:
            if c not in subparsers.choices and c not in before:
                _unavailable(subparsers, c, module, f"{module} did not register `{c}`")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `dishwasher` console script; returns (and exits with) the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return _exit(EXIT_BAD_INPUT, argv)
    seed = getattr(args, "seed", None)
    if isinstance(seed, int) and seed_problem(seed):  # every command's --seed, before anything is built
        return _exit(fail(seed_problem(seed)), argv)
    debug = args.debug or os.environ.get("DISHWASHER_DEBUG") == "1"
    try:
        with signals_as_interrupts():  # SIGTERM and SIGHUP stop any command as Ctrl-C does
            code = int(args.func(args))
    except KeyboardInterrupt as exc:
        from executive.runner import interrupt_exit_code, interrupt_reason, signal_of

        err_console.print(interrupt_reason(signal_of(exc)))
        code = interrupt_exit_code(signal_of(exc))
    except BrokenPipeError:
        code = EXIT_FAILED
    except Exception as exc:
        if debug:
            traceback.print_exc()
        else:
            err_console.print(f"[bold red]internal error:[/] {type(exc).__name__}: {exc}")
            err_console.print("  (run with --debug for the traceback, and please report it)")
        code = EXIT_FAILED
    return _exit(code, argv)


def _exit(code: int, argv: Sequence[str] | None) -> int:
    if argv is None:  # called as the console script
        sys.exit(code)
    return code
