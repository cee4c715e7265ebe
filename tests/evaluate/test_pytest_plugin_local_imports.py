"""The pytest plugin's `--dishwasher-no-local-imports` (and its ini twin): `run_tree` refuses modules beside a tree.

An inner pytest run (pytester) runs a real `run_trial` on a fake world, with a tree whose skill lives in a
module beside it: allowed by default, refused with the option or the ini value.
"""

from __future__ import annotations

from pathlib import Path

pytest_plugins = ["pytester"]

HERE = Path(__file__).resolve().parents[1] / "executive"  # exec_fakes: the fake world

CONFTEST = f"""
import sys
sys.path.insert(0, {str(HERE)!r})

import pytest
from exec_fakes import FakeWorld
from executive.cli.run import run_trial


def trial(spec):
    return run_trial(spec.tree, spec.robot, None, spec.seed, spec.out_dir, world_factory=FakeWorld,
                     load_project_skills=False, **dict(spec.options))


@pytest.fixture
def dishwasher_trial():
    return trial
"""

SKILL = """
from py_trees.common import Status
from executive.registry import skill
from executive.skill import Skill


@skill("t_team_local_skill")
class TeamLocal(Skill):
    '''A team's skill that lives beside its tree.'''

    def update(self):
        return Status.SUCCESS
"""

TESTS = """
import pytest
from executive.errors import TreeError


def test_the_tree_runs(run_tree):
    assert run_tree("trees/mine.yaml").status == "success"


def test_the_tree_is_refused(run_tree):
    with pytest.raises(TreeError, match="local imports are off"):
        run_tree("trees/mine.yaml")
"""


def make(pytester):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(test_mine=TESTS)
    trees = pytester.path / "trees"
    trees.mkdir()
    (trees / "team_local_mod.py").write_text(SKILL)
    (trees / "mine.yaml").write_text("imports: [team_local_mod]\nroot: {t_team_local_skill: {}}\n")


def test_local_imports_are_allowed_by_default(pytester):
    make(pytester)
    pytester.runpytest_subprocess("-p", "no:cacheprovider", "-k", "runs").assert_outcomes(passed=1)


def test_the_option_and_the_ini_value_refuse_them(pytester):
    make(pytester)
    refused = ["-p", "no:cacheprovider", "-k", "refused"]
    pytester.runpytest_subprocess("--dishwasher-no-local-imports", *refused).assert_outcomes(passed=1)
    pytester.makeini("[pytest]\ndishwasher_no_local_imports = true\n")
    pytester.runpytest_subprocess(*refused).assert_outcomes(passed=1)
    pytester.runpytest_subprocess("-p", "no:cacheprovider", "-k", "runs").assert_outcomes(failed=1)
