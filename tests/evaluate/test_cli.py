"""`dishwasher evaluate`: bad input exits 2 with a message, missed bars exit 1, files land in --out."""

from __future__ import annotations

import json
import sys

import pytest

from executive.cli.evaluate import main_for_tests

from .fakes import fake_trial


@pytest.fixture
def tree(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("name: fake\n")
    return path


def _run(tree, tmp_path, *extra):
    return main_for_tests([str(tree), "--robots", "hsr,tiago", "--seeds", "0:3", "--workers", "0",
                           "--out", str(tmp_path / "ev"), "--no-plots", *extra], fake_trial)  # fmt: skip


def test_an_evaluation_writes_its_files_and_prints_a_table(tree, tmp_path, capsys):
    out = tmp_path / "ev"
    args = [str(tree), "--robots", "hsr,tiago", "--seeds", "0:3", "--workers", "0", "--out", str(out)]
    assert main_for_tests(args, fake_trial) == 0
    for name in ("summary.json", "summary.md", "trials.csv", "confusion.csv", "evaluation.json",
                 "score_distribution.png", "per_class_success.png", "perception_confusion.png"):  # fmt: skip
        assert (out / name).is_file(), name
    assert len(list(out.glob("*/seed_*/result.json"))) == 6
    printed = capsys.readouterr().out
    assert "hsr" in printed and "tiago" in printed and "summary.md" in printed


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--seeds", "9:3"], "empty seed range"),
        (["--robots", "hsr,hsr"], "twice"),
        (["--workers", "-1"], "--workers"),
        (["--faults", "nope.yaml"], "nope.yaml: no such fault file"),
        (["--min-placed", "95"], "fraction"),
    ],
)
def test_bad_input_exits_2_and_names_it(tree, tmp_path, capsys, args, says):
    assert _run(tree, tmp_path, *args) == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err


def test_a_missing_tree_exits_2(tmp_path, capsys):
    assert _run(tmp_path / "missing.yaml", tmp_path) == 2
    assert "missing.yaml: no such tree" in capsys.readouterr().err


def test_ray_backend_without_ray_exits_2_with_an_install_hint(tree, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now fails as if it were not installed
    assert _run(tree, tmp_path, "--backend", "ray") == 2
    err = capsys.readouterr().err
    assert "pip install 'dishwasher-bt[cluster]'" in err and "--backend local" in err


def test_a_missed_bar_exits_1(tree, tmp_path, capsys):
    assert _run(tree, tmp_path, "--min-placed", "1.0") == 1
    assert "--min-placed" in capsys.readouterr().err
    assert _run(tree, tmp_path, "--min-placed", "0.1") == 0  # resumes: nothing re-run, same figures


def test_a_crashed_trial_exits_1(tree, tmp_path, capsys, monkeypatch):
    def crashing(spec):
        if spec.seed == 1:
            raise ValueError("skill blew up")
        return fake_trial(spec)

    assert main_for_tests([str(tree), "--robots", "hsr", "--seeds", "0:3", "--workers", "0",
                           "--out", str(tmp_path / "ev")], crashing) == 1  # fmt: skip
    assert "crashed" in capsys.readouterr().err
    summary = json.loads((tmp_path / "ev" / "summary.json").read_text())
    assert summary["robots"]["hsr"]["crashes"] == {"ValueError": 1}


def test_resuming_into_another_evaluation_is_refused(tree, tmp_path, capsys):
    assert _run(tree, tmp_path) == 0
    tree.write_text("name: edited\n")
    assert _run(tree, tmp_path) == 2
    assert "different tree_sha256" in capsys.readouterr().err
    assert _run(tree, tmp_path, "--force") == 0
    assert _run(tree, tmp_path, "--time-limit", "30") == 2  # another time limit is another evaluation
    assert "different options" in capsys.readouterr().err
    assert _run(tree, tmp_path, "--no-report") == 0  # but skipping the HTML reports is not
    assert _run(tree, tmp_path, "--reports", "failed") == 0  # nor reporting on the failed trials only


@pytest.mark.parametrize("flags, option", [([], None), (["--reports", "failed"], "failed"),
                                           (["--reports", "none"], False), (["--no-report"], False)])  # fmt: skip
def test_the_reports_choice_reaches_each_trial(tree, tmp_path, flags, option):
    seen = []

    def recording(spec):
        seen.append(dict(spec.options).get("report"))
        return fake_trial(spec)

    args = [str(tree), "--robots", "hsr", "--seeds", "0:2", "--workers", "0", "--out", str(tmp_path / "ev")]
    assert main_for_tests([*args, "--no-plots", *flags], recording) == 0
    assert seen == [option, option]


def test_the_same_files_under_another_path_resume(tree, tmp_path):
    assert _run(tree, tmp_path) == 0
    copy = tmp_path / "sub" / "t.yaml"
    copy.parent.mkdir()
    copy.write_bytes(tree.read_bytes())
    assert _run(copy, tmp_path) == 0


def test_more_seeds_reuse_the_finished_ones(tree, tmp_path):
    assert _run(tree, tmp_path) == 0
    assert _run(tree, tmp_path, "--seeds", "0:5") == 0
    ev = json.loads((tmp_path / "ev" / "summary.json").read_text())["evaluation"]
    assert ev["reused"] == 6 and ev["ran_now"] == 4 and ev["trials"] == 10
