"""What a trial owes the referee and the team: the declared strategy, the rulebook's sheet and time limit, a
stop after a major collision, and the task's outcome beside the tree's status (result.json, report, exit)."""

from __future__ import annotations

import json

import py_trees
import pytest
from exec_fakes import FakeWorld

from executive.cli import main
from executive.cli.run import STRATEGY_KEY, TrialInputError, exit_code_for, run_trial
from executive.errors import TreeError
from executive.loader import load_tree
from executive.results import task_done

TREE = """
name: referee_contract
imports: [exec_fakes]
{strategy}
root:
  sequence:
    children:
      - t_detect: {{}}
      - t_move: {{name: drive, duration: 5.0}}
"""


def world_that_stops_after(steps: int | None):
    """A fake-world factory whose referee stops the trial after `steps` world steps."""
    made: list[FakeWorld] = []

    def factory(**kw):
        w = FakeWorld(**kw)
        w.referee.stop_after = steps
        made.append(w)
        return w

    factory.made = made
    return factory


def trial(tree, out, factory=None, **kw):
    factory = factory or world_that_stops_after(None)
    return run_trial(tree, "hsr", None, 1, out, world_factory=factory, load_project_skills=False, **kw), factory


def test_a_major_collision_stops_the_trial_halts_what_runs_and_the_score_stands(write, tmp_path):
    tree = write("t.yaml", TREE.format(strategy=""))
    result, factory = trial(tree, tmp_path / "run", world_that_stops_after(20))
    world = factory.made[0]
    assert result["status"] == "stopped" and exit_code_for(result) == 1
    assert result["reason"] == "major collision: test_link hit the table at step 20"
    assert world.steps == 20, "no physics after the referee's stop"
    assert world.body.cancelled == ["drive"] and world.body.finished == []
    on_disk = json.loads((tmp_path / "run" / "result.json").read_text())
    assert on_disk["status"] == "stopped" and on_disk["score"]["total"] == 0
    html = (tmp_path / "run" / "report.html").read_text()
    assert "b-stopped" in html and "tree STOPPED" in html


def test_the_tree_declares_its_strategy_to_the_referee_and_the_blackboard(write, tmp_path):
    tree = write("t.yaml", TREE.format(strategy="strategy: tray"))
    _, factory = trial(tree, tmp_path / "run")
    assert factory.made[0].referee.strategies == ["tray"]
    assert py_trees.blackboard.Blackboard.storage[STRATEGY_KEY] == "tray"


def test_without_a_declaration_the_robot_profile_decides_and_no_profile_means_direct(write, tmp_path):
    tree = write("t.yaml", TREE.format(strategy="strategy: profile"))
    _, factory = trial(tree, tmp_path / "run")
    assert factory.made[0].referee.strategies == ["direct"]  # the fake world has no robot profile


def test_a_bad_strategy_is_a_located_tree_error(write):
    tree = write("t.yaml", TREE.format(strategy="strategy: sideways"))
    with pytest.raises(TreeError) as exc:
        load_tree(tree)
    text = str(exc.value)
    assert "t.yaml:3:11" in text and "`strategy` is one of direct, tray, profile" in text


def test_the_rulebook_sets_the_sheet_and_the_time_limit(write, tmp_path):
    tree = write("t.yaml", TREE.format(strategy=""))
    result, factory = trial(tree, tmp_path / "run", rulebook=2026)
    assert result["time_limit_s"] == 420 and result["rulebook"] == 2026
    assert factory.made[0].referee.rulebook.year == 2026
    result, _ = trial(tree, tmp_path / "run2", rulebook=2026, time_limit=30)
    assert result["time_limit_s"] == 30 and result["status"] == "success"


def test_an_unknown_rulebook_is_bad_input_before_anything_is_built(write, tmp_path, capsys):
    tree = write("t.yaml", TREE.format(strategy=""))
    factory = world_that_stops_after(None)
    with pytest.raises(TrialInputError, match="no rulebook for 2017: choose one of 2018"):
        trial(tree, tmp_path / "run", factory, rulebook=2017)
    assert factory.made == [] and not (tmp_path / "run" / "result.json").exists()
    assert main(["run", str(tree), "--rulebook", "2017", "--out", str(tmp_path / "cli")]) == 2
    assert "no rulebook for 2017" in capsys.readouterr().err


def test_the_outcome_says_what_was_placed_and_the_badge_is_green_only_when_all_was(write, tmp_path):
    tree = write("t.yaml", TREE.format(strategy=""))
    result, _ = trial(tree, tmp_path / "run")
    assert result["status"] == "success"
    assert result["outcome"] == {"placed": 0, "total": 1, "score": result["score"]["total"], "max": 100}
    assert not task_done(result)
    html = (tmp_path / "run" / "report.html").read_text()
    assert (
        "0 of 1 placed" in html and "tree SUCCESS" in html and "badge b-short" in html and "badge b-success" not in html
    )
    placed = {**result, "outcome": {**result["outcome"], "placed": 1}}
    assert task_done(placed) and not task_done({**placed, "stopped": {"time": 1.0}})


def test_the_report_tells_each_object_not_placed_why_and_when_with_the_picture_of_that_moment(tmp_path):
    from executive.artifacts import Artifact
    from executive.report import render_report

    result = {
        "status": "success",
        "outcome": {"placed": 1, "total": 3, "score": 40, "max": 350},
        "objects": [
            {"id": "plate", "class": "dish", "placed_in": "lower_rack"},
            {
                "id": "glass",
                "class": "glass",
                "placed_in": None,
                "why_not_placed": "dropped from 0.14 m into the lower_rack",
                "release": {"by": "place", "time": 69.1, "height_m": 0.14, "region": "lower_rack"},
            },
            {"id": "fork", "class": "cutlery", "placed_in": None, "why_not_placed": "knocked off the table by x"},
        ],
        "events": [{"time": 12.0, "object": "fork", "event": "knocked off", "what": "knocked off the table by x"}],
    }
    frames = [
        Artifact("a.jpg", "perceive_table", "", 68.6, 1),
        Artifact("b.jpg", "moment", "glass let go by place", 69.1, 2),
        Artifact("c.jpg", "perceive_table", "", 12.2, 3),
        Artifact("d.jpg", "moment", "an older moment", 40.0, 4),
    ]
    html = render_report(result, tmp_path, artifacts=frames, artifacts_dir=tmp_path / "artifacts")
    section = html[html.index("<h2>Not placed</h2>") : html.index("<h2>Score sheet</h2>")]
    assert "plate" not in section
    assert "glass (glass): dropped from 0.14 m into the lower_rack · at 69.1 s · frame at 69.1 s (moment)" in section
    assert "artifacts/b.jpg" in section
    assert "fork (cutlery): knocked off the table by x · at 12.0 s · frame at 12.2 s (perceive_table)" in section


def test_the_reports_tree_folds_what_succeeded_and_marks_absorbed_failures_as_handled():
    from executive.display import DisplayNode, render_html

    def node(name, status, *children, category="skill", kind=None):
        return DisplayNode(name, kind or name, category, status=status, children=list(children))

    loop_end = node("select_target", "FAILURE")
    done = node("Step back", "SUCCESS", node("move_base", "SUCCESS"), category="decorator", kind="failure_is_success")
    lost = node("place", "FAILURE")
    root = node(
        "Challenge",
        "FAILURE",
        node(
            "Until clear",
            "SUCCESS",
            node("Clear one", "FAILURE", done, loop_end, category="composite", kind="sequence"),
            category="decorator",
            kind="failure_is_success",
        ),
        lost,
        category="composite",
        kind="sequence",
    )
    html = render_html(root)
    assert html.count("<details>") == 1 and "[1 more, all succeeded]" in html  # the step back, folded
    assert 'class="st-handled">✘ failure, handled' in html.split("select_target")[1].split("</div>")[0]
    assert 'class="st-failure">✘ failure' in html.split(">place<")[1].split("</div>")[0]  # nobody absorbed it
    assert "⇉" not in html and "⧉" not in html
