"""The 2018 challenge tree end to end, one full simulated trial per robot (issue 6, item 4).

Each trial ticks `trees/dishwasher_challenge.yaml` against the pybullet world with the shipped perception model:
camera perception, whole-body approach, IK reach, assisted grasp, visual verification and placing, scored by the
referee. The seeds are fixed regression cases (HSR and TIAGo place 4 of 5 objects or more there, Justina 3: the
rate over many seeds is in the evaluation, docs/evaluation.md); the test fails on a crash, on fewer objects
placed than the bar, or on a major arm-table collision.
"""

from __future__ import annotations

from pathlib import Path

import pytest

TREE = Path(__file__).resolve().parents[2] / "trees" / "dishwasher_challenge.yaml"

# robot -> (seed, objects that must end in the dishwasher). Justina reaches only the tray from its places, which
# holds three of the five objects.
BARS = {"hsr": (3, 4), "tiago": (3, 4), "justina": (3, 3)}


@pytest.mark.integration
@pytest.mark.parametrize("robot", sorted(BARS))
def test_the_challenge_tree_clears_objects_into_the_dishwasher(run_tree, robot):
    seed, bar = BARS[robot]
    trial = run_tree(TREE, robot=robot, seed=seed)
    assert trial.status in {"success", "failure", "timeout"}, trial.result.get("error")
    assert trial.placed >= bar, [(o["class"], o["outcome"]) for o in trial.objects]
    assert trial.score > 0
    table_hits = [c for c in trial.result["collisions"] if c["with"] == "table" and c["severity"] == "major"]
    assert not table_hits, table_hits
