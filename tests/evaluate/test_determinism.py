"""Determinism: one short trial of the challenge tree gives the same result.json in this process and in a
worker process, apart from wall times. Every timeout runs on the simulated clock and every random draw comes
from the seed, so a seed's trial is the same wherever it runs, and a worker that ran another trial first leaks
nothing into the next."""

from __future__ import annotations

from pathlib import Path

import pytest

from executive.backends import LocalBackend
from executive.cli.evaluate import run_spec
from executive.evaluate import TrialSpec

ROOT = Path(__file__).resolve().parents[2]
TREE = ROOT / "trees" / "dishwasher_challenge.yaml"
SHORT = {"time_limit": 20.0, "report": False}  # sim s: drive to the table, perceive, start the approach


def without_wall_times(value):
    """The result with every wall-clock figure removed (the only fields allowed to differ between runs)."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


@pytest.mark.integration
def test_a_trial_gives_the_same_result_in_process_and_in_a_worker(run_tree, tmp_path):
    here = run_tree(TREE, robot="hsr", seed=5, **SHORT)
    options = tuple(sorted(SHORT.items()))
    other = TrialSpec(tree=str(TREE), robot="hsr", seed=6, out_dir=str(tmp_path / "other"), options=options)
    spec = TrialSpec(tree=str(TREE), robot="hsr", seed=5, out_dir=str(tmp_path / "worker"), options=options)
    backend = LocalBackend(workers=1)  # one worker process runs seed 6, then seed 5: nothing may leak between
    try:
        there = dict(backend.run(run_spec, [other, spec]))[spec]
    finally:
        backend.close()
    assert here.status not in {"error", "interrupted"}, here.result.get("error")
    assert here.sim_time_s > 0 and here.result.get("perception")
    assert without_wall_times(there) == without_wall_times(here.result)
