"""A pytest plugin for teams that guard their tree in CI: the `run_tree` fixture ticks a tree in simulation.

Installed with the package (entry point `pytest11: dishwasher`), so a test file needs no import:

    def test_my_tree_clears_the_table(run_tree):
        trial = run_tree("trees/mine.yaml", robot="hsr", seed=1)
        assert trial.placed >= 4, trial.failures

`run_tree(tree, robot="hsr", seed=0, scenario=None, faults=None, time_limit=None)` runs one trial, as
`dishwasher run` does, into a temporary directory and returns a `TrialResult`. A relative tree path is
taken from the current directory, else from pytest's root directory. When a test fails, its report lists each
trial's output directory (result.json, report.html).

A tree's `imports:` run python code. `pytest --dishwasher-no-local-imports` (or `dishwasher_no_local_imports =
true` in the ini file) refuses modules beside the tree file, as `dishwasher run --no-local-imports` does: only
installed packages may then bring skills.

To run something else than the simulated trial (a fake in the plugin's own tests, a real robot), override the
`dishwasher_trial` fixture with a function `fn(spec: executive.evaluate.TrialSpec) -> dict`.

This module imports nothing heavy at import time: pytest loads it in every session of this environment.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

_TRIALS_KEY = pytest.StashKey[list]()


def pytest_addoption(parser: pytest.Parser) -> None:
    """--dishwasher-no-local-imports and its ini twin."""
    group = parser.getgroup("dishwasher")
    group.addoption(
        "--dishwasher-no-local-imports",
        action="store_true",
        default=False,
        help="run_tree: refuse a tree's `imports:` of python modules beside the tree file",
    )
    parser.addini(
        "dishwasher_no_local_imports",
        "run_tree: refuse a tree's `imports:` of python modules beside the tree file",
        type="bool",
        default=False,
    )


def no_local_imports(config: pytest.Config) -> bool:
    """Whether the session refuses modules beside a tree (the option or the ini value)."""
    return bool(config.getoption("dishwasher_no_local_imports", False) or config.getini("dishwasher_no_local_imports"))


class TrialResult:
    """One trial's result.json with the figures a test asserts on, and where its files are."""

    def __init__(self, result: dict, out_dir: Path) -> None:
        self.result = result
        self.out_dir = Path(out_dir)

    @property
    def status(self) -> str:
        """The tree's final status: `success`, `failure`, `timeout`, `interrupted` or `error`."""
        return str(self.result.get("status", ""))

    @property
    def succeeded(self) -> bool:
        """Whether the tree ended with `success`."""
        from executive.aggregate import is_success

        return is_success(self.result)

    @property
    def score(self) -> float:
        """The scoresheet total."""
        return float((self.result.get("score") or {}).get("total", 0))

    @property
    def score_max(self) -> float:
        """The most the scoresheet could give in this scenario."""
        return float((self.result.get("score") or {}).get("max", 0))

    @property
    def objects(self) -> list[dict]:
        """The per-object table: id, class, colour, detected_as, attempts, grasped, placed_in, outcome."""
        from executive.aggregate import objects_of

        return objects_of(self.result)

    @property
    def placed(self) -> int:
        """How many objects came to rest in the rack or the basket."""
        from executive.aggregate import is_placed

        return sum(is_placed(o) for o in self.objects)

    @property
    def first_attempt_rate(self) -> float | None:
        """Fraction of the objects tried that were grasped at the first attempt (None when none was tried)."""
        from executive.aggregate import trial_row

        row = trial_row(self.result)
        return row["first_attempt_grasps"] / row["attempted"] if row["attempted"] else None

    @property
    def attempts(self) -> int:
        """Grasp attempts over all objects."""
        return sum(int(o.get("attempts") or 0) for o in self.objects)

    @property
    def failures(self) -> dict[str, int]:
        """Objects not placed, counted by cause (their `outcome`)."""
        from executive.aggregate import failure_cause

        return dict(Counter(c for c in map(failure_cause, self.objects) if c))

    @property
    def collisions(self) -> list[dict]:
        """Arm collisions the referee recorded."""
        return list(self.result.get("collisions") or [])

    @property
    def faults(self) -> dict[str, dict[str, int]]:
        """Faults injected, detected and recovered, by kind."""
        from executive.aggregate import fault_tallies

        return {what: dict(c) for what, c in fault_tallies(self.result).items()}

    @property
    def sim_time_s(self) -> float:
        return float(self.result.get("sim_time_s") or 0)

    @property
    def wall_time_s(self) -> float:
        return float(self.result.get("wall_time_s") or 0)

    def __getitem__(self, key: str) -> Any:
        return self.result[key]

    def __repr__(self) -> str:
        return (
            f"<TrialResult {self.result.get('robot')} seed {self.result.get('seed')}: {self.status}, "
            f"{self.placed}/{len(self.objects)} placed, score {self.score:g}/{self.score_max:g}, "
            f"failures {self.failures or 'none'}, files {self.out_dir}>"
        )


def _default_trial(spec: Any) -> dict:
    from executive.cli.evaluate import run_spec

    return run_spec(spec)


@pytest.fixture
def dishwasher_trial() -> Callable[[Any], dict]:
    """The trial function of `run_tree`: a simulated `dishwasher run`. Override it to run something else."""
    return _default_trial


@pytest.fixture
def run_tree(request: pytest.FixtureRequest, tmp_path: Path, dishwasher_trial: Callable) -> Callable[..., Any]:
    """A function that ticks a tree on a robot and a seed and returns a `TrialResult` (files in tmp_path)."""
    from executive.evaluate import TrialSpec

    counter = itertools.count()
    trials = request.node.stash.setdefault(_TRIALS_KEY, [])

    def run(
        tree: str | Path,
        robot: str = "hsr",
        seed: int = 0,
        scenario: str | Path | None = None,
        faults: str | Path | None = None,
        time_limit: float | None = None,
        **options: Any,
    ) -> TrialResult:
        tree_path = _resolve(tree, request.config.rootpath)
        out_dir = tmp_path / f"{robot}_seed{seed}_{next(counter)}"
        if time_limit is not None:
            options["time_limit"] = time_limit
        if no_local_imports(request.config):
            options.setdefault("local_imports", False)
        spec = TrialSpec(
            tree=str(tree_path),
            robot=robot,
            seed=int(seed),
            out_dir=str(out_dir),
            scenario=None if scenario is None else str(_resolve(scenario, request.config.rootpath)),
            faults=None if faults is None else str(_resolve(faults, request.config.rootpath)),
            options=tuple(sorted(options.items())),
        )
        trials.append(out_dir)
        result = dishwasher_trial(spec)
        if not isinstance(result, dict):
            raise TypeError(f"the trial function returned {type(result).__name__}, not a result dict")
        return TrialResult(result, out_dir)

    return run


def _resolve(path: str | Path, root: Path) -> Path:
    """A path as given if it exists from here, else from pytest's root directory; a clear error otherwise."""
    p = Path(path)
    if p.exists():
        return p
    if not p.is_absolute() and (root / p).exists():
        return root / p
    raise FileNotFoundError(f"{path}: no such file (looked in {Path.cwd()} and in {root})")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> Any:
    """On a failed test that ran trials, add a report section naming each trial's output directory."""
    report = yield
    trials = item.stash.get(_TRIALS_KEY, None)
    if trials and report.failed:
        lines = []
        for d in trials:
            html = Path(d) / "report.html"
            lines.append(f"{d}" + (f"  (report: {html})" if html.exists() else ""))
        report.sections.append(("dishwasher trials", "\n".join(lines)))
    return report
