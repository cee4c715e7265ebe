"""`dishwasher evaluate TREE`: many seeded trials of a tree on several robots, with a live progress bar.

    dishwasher evaluate trees/dishwasher_challenge.yaml --robots justina,hsr,tiago --seeds 0:100 \\
        [--scenario F] [--faults F] --workers N [--backend local|ray [--address A]] --out DIR

Each trial is what `dishwasher run` does (`executive.cli.run.run_trial`); its files land in
`DIR/<robot>/seed_<n>/`. Run the same command again to resume. Exit codes: 0 every trial ran (and met the
`--min-*` bars), 1 a bar was missed or a trial crashed, 2 bad input or a backend that cannot run, 130
interrupted (the finished trials and a partial summary are kept).
"""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

from executive.evaluate import (
    EvaluationError,
    Progress,
    TrialSpec,
    check_manifest,
    manifest_for,
    parse_robots,
    parse_seeds,
    run_evaluation,
    trial_matrix,
)

DEFAULT_ROBOTS = "justina,hsr,tiago"


def run_spec(spec: TrialSpec) -> dict:
    """The real trial function: one `dishwasher run` of the spec's tree, robot, scenario, seed and faults.

    With faults injected, the verdicts of `executive.fault_review` (was each fault detected, recovered) are
    added to the result and its result.json.
    """
    from executive.cli.run import run_trial
    from executive.fault_review import review_trial
    from executive.results import write_json_atomic

    result = run_trial(
        spec.tree,
        spec.robot,
        spec.scenario,
        spec.seed,
        spec.out_dir,
        faults=spec.faults,
        **dict(spec.options),
    )
    reviewed = review_trial(result, spec.out_dir)
    if reviewed is not result and (Path(spec.out_dir) / "result.json").is_file():
        write_json_atomic(Path(spec.out_dir) / "result.json", reviewed)
    return reviewed


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register `evaluate` and its options on the CLI's subparsers."""
    from executive.backends import available_cpus
    from executive.cli.common import add_perception_option, add_rulebook_options

    p = subparsers.add_parser(
        "evaluate",
        help="run many seeded trials of a tree on several robots and summarise them",
        description=textwrap.fill(
            "Run many seeded trials of TREE on several robots (robots × seeds), in parallel, with a live "
            "progress bar; write each trial's result.json under OUT/<robot>/seed_<n>/ and a summary "
            "(summary.md, summary.json, trials.csv, plots).",
            88,
        )
        + "\n\nexample:\n  dishwasher evaluate trees/dishwasher_challenge.yaml \\\n"
        "      --robots justina,hsr,tiago --seeds 0:100 --workers 2 --out runs/eval",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Resumable: run the same command again and finished trials are kept. Exit codes: 0 done, 1 a "
        "--min-* bar missed or a trial crashed, 2 bad input, 130 interrupted. See docs/evaluation.md.",
    )
    p.add_argument("tree", help="the tree file (YAML)")
    p.add_argument(
        "--robots",
        metavar="LIST",
        default=DEFAULT_ROBOTS,
        help=f"comma-separated robots (default {DEFAULT_ROBOTS})",
    )
    p.add_argument(
        "--seeds",
        metavar="RANGE",
        default="0:10",
        help="seeds: A:B (B excluded), A:B:STEP, N, or a comma list (default 0:10)",
    )
    p.add_argument("--scenario", metavar="FILE", default=None, help="scenario file (default: the embedded one)")
    p.add_argument(
        "--family",
        metavar="NAME|FILE",
        default=None,
        help="draw one scenario per seed from a scenario family (e.g. everyday; world/scenarios/families/); each "
        "drawn scenario is written to OUT/scenarios/ so a trial can be run again alone",
    )
    p.add_argument(
        "--faults",
        metavar="FILE",
        default=None,
        help="fault file, e.g. faults/slip20.yaml (default: no faults)",
    )
    p.add_argument(
        "--workers",
        metavar="N",
        type=int,
        default=available_cpus(),
        help="trials at a time (default: the cores here; 0 runs them in this process)",
    )
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="local processes or a Ray cluster")
    p.add_argument(
        "--address",
        metavar="ADDR",
        default=None,
        help="Ray cluster address (default: start a local Ray instance)",
    )
    p.add_argument(
        "--ray-working-dir",
        metavar="DIR",
        default=None,
        help="directory Ray ships to its workers (tree, scenario files)",
    )
    add_rulebook_options(p)
    add_perception_option(p)
    p.add_argument("--out", metavar="DIR", default="runs/evaluation", help="output directory (default runs/evaluation)")
    p.add_argument("--redo-errors", action="store_true", help="run again the trials that crashed last time")
    p.add_argument("--force", action="store_true", help="reuse an --out that holds another evaluation's trials")
    p.add_argument("--no-plots", action="store_true", help="do not draw the PNG plots")
    p.add_argument(
        "--reports",
        choices=("all", "failed", "none"),
        default="all",
        help="which trials get report.html, timeline.png and tree.txt: all (default), those that fell short (not "
        "a success, an object left, a major collision), or none (faster)",
    )
    p.add_argument("--no-report", action="store_true", help="the same as --reports none")
    p.add_argument(
        "--min-placed",
        type=float,
        default=None,
        metavar="FRACTION",
        help="exit 1 when fewer objects than this are placed on some robot (e.g. 0.95)",
    )
    p.add_argument(
        "--min-success",
        type=float,
        default=None,
        metavar="FRACTION",
        help="exit 1 when fewer trials than this succeed on some robot",
    )
    p.set_defaults(func=run)
    return p


def _fail(message: str, hint: str = "") -> int:
    from executive.cli.common import fail

    return fail(message, hint)


def _check_inputs(args: argparse.Namespace) -> str | None:
    """A message naming the bad input, or None when the files exist and the numbers make sense."""
    if args.family is not None and args.scenario is not None:
        return "--family and --scenario: give one of them (a family draws the scenario of each seed)"
    for what, path in (("tree", args.tree), ("scenario", args.scenario), ("fault file", args.faults)):
        if path is not None and not Path(path).is_file():
            return f"{path}: no such {what}"
    if args.workers < 0:
        return f"--workers {args.workers}: give 0 (in this process) or more"
    for name in ("min_placed", "min_success"):
        v = getattr(args, name)
        if v is not None and not 0 <= v <= 1:
            return f"--{name.replace('_', '-')} {v}: give a fraction between 0 and 1"
    if args.time_limit is not None and args.time_limit <= 0:
        return f"--time-limit {args.time_limit}: give a positive number of seconds"
    if getattr(args, "perception_model", None) not in (None, "auto"):
        from executive.cli.perception import InputError, resolve_model

        try:
            resolve_model(args.perception_model, None, "hsr")
        except InputError as exc:
            return str(exc)
    if args.rulebook is not None:
        from world.rulebook import RulebookError, load_rulebook

        try:
            load_rulebook(args.rulebook)
        except RulebookError as exc:
            return str(exc)
    return None


def _validate_real_inputs(args: argparse.Namespace, robots: list[str]) -> tuple[int | None, list[str]]:
    """Check robots, the tree (with every skill loaded) and the fault file once, before any trial runs.

    A bad file is then one clear error (exit 2) instead of a crashed trial per seed. Returns an exit code on
    error (None when all is well) and the tree's files (itself and every file it includes).
    """
    from executive.cli.common import ROBOTS, load_all_skills, report_tree_error
    from executive.errors import TreeError
    from executive.loader import load_tree

    unknown = [r for r in robots if r not in ROBOTS]
    if unknown:
        return _fail(f"unknown robot(s) {', '.join(unknown)}", f"choose among {', '.join(ROBOTS)}"), []
    problems = load_all_skills()
    try:
        spec = load_tree(args.tree)
    except TreeError as exc:
        return report_tree_error(exc, problems), []
    files = list(spec.files)
    if args.faults is not None:
        try:
            from world import faults as world_faults
        except ImportError:
            return None, files  # the trials will say it
        loader = getattr(world_faults, "load_faults", None)
        if loader is not None:
            try:
                loader(args.faults)
            except Exception as exc:  # the fault loader's error names file and line
                return _fail(str(exc)), files
    return None, files


class ProgressDisplay:
    """A live `rich` progress bar (trials done, success so far, ETA); off a terminal, a line per trial."""

    def __init__(self, title: str) -> None:
        from rich.console import Console

        self.console = Console(stderr=True)
        self.title = title
        self.started = time.perf_counter()
        self._bar = None
        self._task = None

    def __enter__(self) -> ProgressDisplay:
        if self.console.is_terminal:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[success]}"),
                TimeElapsedColumn(),
                TextColumn("ETA {task.fields[eta]}"),
                console=self.console,
                refresh_per_second=4,
            )
            self._bar.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)

    def __call__(self, p: Progress) -> None:
        elapsed = time.perf_counter() - self.started
        remaining = p.total - p.finished
        eta = "–" if not p.done else _clock(elapsed / p.done * remaining)
        success = f"success {p.succeeded}/{p.finished}" + (
            f" ({100 * p.succeeded / p.finished:.0f} %)" if p.finished else ""
        )
        if self._bar is not None:
            if self._task is None:
                self._task = self._bar.add_task(
                    self.title, total=p.total, completed=p.finished, success=success, eta=eta
                )
            self._bar.update(self._task, completed=p.finished, success=success, eta=eta)
        elif p.last_spec is None:
            self.console.print(f"{self.title}: {p.total} trials, {p.skipped} already finished")
        else:
            r = p.last or {}
            score = (r.get("score") or {}).get("total") if isinstance(r.get("score"), dict) else None
            self.console.print(
                f"[{p.finished}/{p.total}] {p.last_spec.robot} seed {p.last_spec.seed}: {r.get('status')} "
                f"score {score} ({r.get('wall_time_s', 0):.1f} s) · {success} · ETA {eta}",
                highlight=False,
            )


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def _print_summary(summary: dict, out: Path) -> None:
    """A compact table per robot on stdout (the full figures are in summary.md)."""
    from rich.console import Console
    from rich.table import Table

    console = Console(width=None if sys.stdout.isatty() else 120)
    ev = summary["evaluation"]
    table = Table(title=f"{ev['finished']} of {ev['trials']} trials", title_justify="left")
    for col in ("robot", "trials", "success", "score", "placed", "1st grasp", "att/obj", "sim s", "wall s", "crash"):
        table.add_column(col, justify="left" if col == "robot" else "right", no_wrap=True)

    def pct(x: float | None) -> str:
        return "–" if x is None else f"{100 * x:.0f} %"

    for robot, a in summary["robots"].items():
        att = a["grasp"]["attempts_per_object"]
        table.add_row(
            robot,
            str(a["trials"]),
            pct(a["success_rate"]),
            f"{a['score']['mean']:.0f} ± {a['score']['std']:.0f}",
            f"{a['objects']['placed']}/{a['objects']['total']} {pct(a['objects']['placed_rate'])}",
            pct(a["grasp"]["first_attempt_rate"]),
            "–" if att is None else f"{att:.2f}",
            f"{a['sim_time_s']['mean']:.0f}",
            f"{a['wall_time_s']['mean']:.0f}",
            str(sum(a["crashes"].values())),
        )
    console.print(table)
    console.print(f"summary: {out / 'summary.md'}  (also summary.json, trials.csv, plots)", highlight=False)


def run(args: argparse.Namespace, trial_fn: Any = None) -> int:
    """Run the evaluation the arguments describe; `trial_fn` replaces the real trial (for tests)."""
    from executive.backends import BackendUnavailable, make_backend
    from executive.eval_report import write_reports

    problem = _check_inputs(args)
    if problem:
        return _fail(problem)
    try:
        robots = parse_robots(args.robots)
        seeds = parse_seeds(args.seeds)
    except EvaluationError as exc:
        return _fail(str(exc))
    tree_files: list[str] = []
    if trial_fn is None:
        code, tree_files = _validate_real_inputs(args, robots)
        if code is not None:
            return code
    options: dict[str, Any] = {} if args.time_limit is None else {"time_limit": args.time_limit}
    if args.rulebook is not None:
        options["rulebook"] = args.rulebook
    if args.perception_model is not None:  # `auto`: each trial trains (or finds) the model for its scenario
        options["perception_model"] = args.perception_model
    reports = "none" if args.no_report else args.reports
    if reports != "all":
        options["report"] = False if reports == "none" else "failed"
    out = Path(args.out)
    specs = trial_matrix(args.tree, robots, seeds, out, args.scenario, args.faults, options)
    source = args.scenario
    if args.family is not None:
        try:
            family, source = _family(args.family)
        except ValueError as exc:  # ScenarioError: a bad family file
            return _fail(str(exc))
    try:
        backend = make_backend(args.backend, args.workers, args.address, working_dir=args.ray_working_dir)
        manifest = manifest_for(args.tree, robots, seeds, source, args.faults, options, tree_files)
        check_manifest(out, manifest, args.force)
        if args.family is not None:
            specs = _family_specs(family, specs, out)
    except (BackendUnavailable, EvaluationError, ValueError) as exc:  # ValueError: a seed the family cannot fill
        return _fail(str(exc))
    config = {
        "tree": args.tree,
        "scenario": args.scenario,
        "family": args.family,
        "faults": args.faults,
        "robots": robots,
        "seeds_text": args.seeds,
        "seeds": seeds,
        "backend": args.backend,
        "address": args.address,
        "workers": args.workers,
        "options": options,
    }
    title = f"{Path(args.tree).name} × {len(robots)} robot(s) × {len(seeds)} seed(s)"
    try:
        with ProgressDisplay(title) as display:
            run_ = run_evaluation(
                specs, trial_fn or run_spec, backend, redo_errors=args.redo_errors, on_progress=display
            )
    except BackendUnavailable as exc:
        return _fail(str(exc))
    summary = write_reports(run_, out, robots, config, plots=not args.no_plots)
    _print_summary(summary, out)
    if run_.failure:
        _fail(run_.failure)
        return 1
    if run_.interrupted:
        print(
            f"interrupted: {len(run_.results)} of {len(specs)} trials finished; the same command resumes",
            file=sys.stderr,
        )
        return 130
    return _verdict(summary, args)


def _family(name: str) -> tuple[Any, str]:
    """The family (by name or file) and its file's path, for the manifest."""
    from world.families import FAMILY_DIR, load_family

    family = load_family(name)
    return family, str(Path(name) if Path(name).is_file() else FAMILY_DIR / f"{name}.yaml")


def _family_specs(family: Any, specs: list[TrialSpec], out: Path) -> list[TrialSpec]:
    """Each trial with the scenario its seed draws from the family, written to OUT/scenarios/<family>_seed<n>.yaml
    (the same for every robot)."""
    import dataclasses

    from executive.results import write_text_atomic
    from world.families import draw, scenario_yaml

    drawn: dict[int, str] = {}
    for seed in sorted({s.seed for s in specs}):
        file = out / "scenarios" / f"{family.name}_seed{seed}.yaml"
        write_text_atomic(file, scenario_yaml(draw(family, seed)))
        drawn[seed] = str(file)
    return [dataclasses.replace(s, scenario=drawn[s.seed]) for s in specs]


def _verdict(summary: dict, args: argparse.Namespace) -> int:
    """1 when a trial crashed or a robot misses a --min-* bar, else 0."""
    code = 0
    for robot, a in summary["robots"].items():
        crashed = sum(a["crashes"].values())
        if crashed:
            print(f"{robot}: {crashed} trial(s) crashed (status error; see their result.json)", file=sys.stderr)
            code = 1
        placed = a["objects"]["placed_rate"] or 0.0
        if args.min_placed is not None and placed < args.min_placed:
            print(
                f"{robot}: {100 * placed:.1f} % of objects placed < --min-placed {args.min_placed}",
                file=sys.stderr,
            )
            code = 1
        success = a["success_rate"] or 0.0
        if args.min_success is not None and success < args.min_success:
            print(
                f"{robot}: {100 * success:.1f} % of trials succeeded < --min-success {args.min_success}",
                file=sys.stderr,
            )
            code = 1
    return code


def main_for_tests(argv: list[str], trial_fn: Any) -> int:
    """`dishwasher evaluate ARGV` with another trial function (a fake), for tests that drive the command."""
    parser = argparse.ArgumentParser(prog="dishwasher")
    add_parser(parser.add_subparsers())
    return run(parser.parse_args(["evaluate", *argv]), trial_fn=trial_fn)
