"""A whole trial with a fake world: result.json (atomic), trace written while running, replay, report, CLI."""

from __future__ import annotations

import json
import textwrap

import pytest
from exec_fakes import FakeReferee, FakeWorld

from executive.cli import main
from executive.cli.run import VIDEO_FPS, exit_code_for, run_trial
from executive.results import write_json_atomic
from executive.trace import read_trace, state_at

TREE = """
name: fake_trial
imports: [exec_fakes]
control_rate: 10
root:
  sequence:
    name: Clear
    children:
      - t_detect: {}
      - t_snap: {}
      - t_write: {value: 3}
      - retry:
          attempts: 3
          child: {t_count: {name: flaky, failures: 2}}
      - timeout:
          seconds: 2
          child: {t_move: {name: drive, duration: 1.5}}
      - t_read: {}
"""


@pytest.fixture
def tree(write):
    return write("trial.yaml", TREE)


def trial(tree, out, **kw):
    return run_trial(tree, "hsr", None, 7, out, world_factory=FakeWorld, load_project_skills=False, **kw)


def test_a_successful_trial_writes_every_file(tree, tmp_path):
    out = tmp_path / "run"
    result = trial(tree, out)
    assert result["status"] == "success" and exit_code_for(result) == 0
    on_disk = json.loads((out / "result.json").read_text())
    for field in (
        "tree",
        "robot",
        "scenario",
        "seed",
        "status",
        "sim_time_s",
        "wall_time_s",
        "score",
        "objects",
        "collisions",
        "versions",
    ):
        assert field in on_disk, field
    assert on_disk["seed"] == 7 and on_disk["robot"] == "hsr" and on_disk["sim_time_s"] == pytest.approx(1.7)
    # the drive ran its whole 1.5 s inside its 2 s timeout, so the fake referee saw the dish grasped
    assert on_disk["score"]["total"] == FakeReferee.GRASP_POINTS
    assert [i["item"] for i in on_disk["score"]["items"]] == ["grasp"]
    assert on_disk["objects"][0]["grasped"] is True and on_disk["objects"][0]["outcome"] == "grasped"
    assert on_disk["objects"][0]["detected_as"] == "bowl"
    assert on_disk["perception"] == [{"t": 0.0, "object": "dish_1", "actual": "dish", "predicted": "bowl"}]
    assert "py-trees" in on_disk["versions"] and "python" in on_disk["versions"]
    assert FakeWorld.instances[-1].referee.left_arena is False and FakeWorld.instances[-1].closed
    for name in ("trace.jsonl", "timeline.png", "tree.txt", "report.html", "artifacts/index.jsonl"):
        assert (out / name).is_file(), name
    assert (out / "timeline.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "✔ success" in (out / "tree.txt").read_text()
    html = (out / "report.html").read_text()
    assert "src='timeline.png'" in html and "src='artifacts/0000_camera.jpg'" in html and "a red square" in html
    assert "dish_1" in html and "http" not in html.replace("https://errors", "")


def test_the_score_is_what_the_world_saw(write, tmp_path):
    # a motion cut short by its timeout grasps nothing: no points, the dish still on the table
    cut = write("cut.yaml", "imports: [exec_fakes]\nroot: {timeout: {seconds: 1, child: {t_move: {duration: 3}}}}\n")
    r = trial(cut, tmp_path / "cut")
    assert r["status"] == "failure" and r["score"]["total"] == 0 and r["score"]["items"] == []
    assert r["objects"][0]["grasped"] is False and r["objects"][0]["outcome"] == "on_table"
    assert FakeWorld.instances[-1].body.cancelled and not FakeWorld.instances[-1].body.finished
    # a motion that finishes and a tree that says it left the arena: both items, and nothing else
    done = write(
        "done.yaml",
        "imports: [exec_fakes]\nroot: {sequence: {children: [{t_move: {duration: 0.5}}, "
        "{t_write: {out: /task/left_arena, value: 1}}]}}\n",
    )
    r = trial(done, tmp_path / "done")
    assert r["status"] == "success" and FakeWorld.instances[-1].referee.left_arena is True
    assert r["score"]["total"] == FakeReferee.GRASP_POINTS + FakeReferee.LEAVE_POINTS
    assert sorted(i["item"] for i in r["score"]["items"]) == ["grasp", "leave the arena"]


def test_the_trace_is_written_while_the_tree_runs_and_replays(tree, tmp_path, monkeypatch):
    import executive.trace as trace_mod

    monkeypatch.setattr(trace_mod, "FLUSH_SECONDS", 0.0)  # real runs flush every 0.5 s; this one is quicker
    out = tmp_path / "run"
    seen = []

    def world(**kw):
        w = FakeWorld(**kw)
        step = w.step

        def spy(dt):
            if w.steps == 5:  # mid-run: the header and the first ticks are already on disk
                seen.append(read_trace(out / "trace.jsonl"))
            step(dt)

        w.step = spy
        return w

    run_trial(tree, "hsr", None, 1, out, world_factory=world, load_project_skills=False)
    assert seen and seen[0].end is None and seen[0].records
    trace = read_trace(out / "trace.jsonl")
    assert trace.end["status"] == "success"
    names = [n["name"] for n in trace.nodes]
    flaky, drive = names.index("flaky"), names.index("drive")
    # two failures and the success of the retried skill are three separate events
    flaky_events = [r["s"][str(flaky)] for r in trace.records if str(flaky) in r.get("s", {})]
    assert flaky_events == ["F", "F", "S"]
    s = state_at(trace, t=1.0)
    assert s.statuses[drive] == "RUNNING" and s.blackboard["/t/value"] == 3
    assert state_at(trace, tick=1).statuses[flaky] == "FAILURE"


def test_replay_cli(tree, tmp_path, capsys):
    out = tmp_path / "run"
    trial(tree, out)
    assert main(["replay", str(out / "trace.jsonl"), "--at", "1.0", "--timeline", str(tmp_path / "t.png")]) == 0
    text = capsys.readouterr().out
    assert "drive" in text and "● running" in text and "/t/value" in text
    assert (tmp_path / "t.png").is_file()
    (tmp_path / "junk.jsonl").write_text("not json\n")
    assert main(["replay", str(tmp_path / "junk.jsonl")]) == 2
    assert "junk.jsonl:1" in capsys.readouterr().err


def video_frames(path) -> list:
    """Every frame of the trial's video (RGB arrays), MP4 through OpenCV or the GIF fallback."""
    import cv2
    import numpy as np

    if path.suffix == ".gif":
        import imageio.v3 as iio

        return [np.asarray(f)[..., :3] for f in iio.imread(path, index=None)]
    cap = cv2.VideoCapture(str(path))
    frames = []
    ok, f = cap.read()
    while ok:
        frames.append(f[..., ::-1])
        ok, f = cap.read()
    cap.release()
    return frames


def test_timeout_and_interrupt_still_write_a_result(write, tmp_path):
    slow = write("slow.yaml", "imports: [exec_fakes]\nroot: {t_move: {name: forever, duration: 99}}\n")
    r = trial(slow, tmp_path / "a", time_limit=3.0, video=True)
    frames = video_frames(tmp_path / "a" / r["files"]["video"])
    # 3 s of sim time at VIDEO_FPS, from the first tick at t = 0 to the last at the limit, each the fake world's
    # 480 x 360 observer view (a uniform grey 90)
    assert len(frames) == round(3.0 * VIDEO_FPS) + 1
    assert all(f.shape == (360, 480, 3) for f in frames)
    assert all(abs(float(f.mean()) - 90.0) < 3.0 for f in frames)
    assert r["status"] == "timeout" and exit_code_for(r) == 1 and r["sim_time_s"] == pytest.approx(3.0)
    assert json.loads((tmp_path / "a" / "result.json").read_text())["status"] == "timeout"
    assert "halted: time limit" in (tmp_path / "a" / "trace.jsonl").read_text()
    stop = write(
        "stop.yaml",
        "imports: [exec_fakes]\nroot: {parallel: {children: [{t_move: {duration: 99}}, "
        "{t_interrupt: {after: 0.5}}]}}\n",
    )
    r = trial(stop, tmp_path / "b")
    assert r["status"] == "interrupted" and exit_code_for(r) == 130
    assert json.loads((tmp_path / "b" / "result.json").read_text())["status"] == "interrupted"


def test_a_crashing_skill_is_an_error_result(write, tmp_path):
    boom = write("boom.yaml", "imports: [exec_fakes]\nroot: {t_boom: {name: Kaboom}}\n")
    r = trial(boom, tmp_path / "c")
    assert r["status"] == "error" and r["error"]["type"] == "ZeroDivisionError" and r["error"]["node"] == "Kaboom"
    assert "Kaboom" in (tmp_path / "c" / "report.html").read_text()


def test_a_world_that_fails_to_build_is_an_error_result(tree, tmp_path):
    def broken(**kw):
        raise RuntimeError("pybullet could not connect")

    r = run_trial(tree, "hsr", None, 0, tmp_path / "d", world_factory=broken, load_project_skills=False)
    assert r["status"] == "error" and "pybullet could not connect" in r["reason"]
    assert json.loads((tmp_path / "d" / "result.json").read_text())["status"] == "error"


def test_a_bad_tree_is_bad_input_not_a_result(write, tmp_path):
    from executive.errors import TreeError

    bad = write("bad.yaml", "root: {nope: {}}\n")
    with pytest.raises(TreeError):
        trial(bad, tmp_path / "e")
    assert not (tmp_path / "e" / "result.json").exists()
    assert main(["run", str(bad), "--out", str(tmp_path / "e")]) == 2


def test_atomic_write_keeps_the_earlier_result_when_serialising_fails(tmp_path):
    path = tmp_path / "result.json"
    write_json_atomic(path, {"status": "success", "nan": float("nan")})
    assert json.loads(path.read_text()) == {"status": "success", "nan": None}

    class Unprintable:
        def __str__(self):
            raise RuntimeError("cannot")

    with pytest.raises(RuntimeError):
        write_json_atomic(path, {"status": "failure", "x": Unprintable()})
    assert json.loads(path.read_text())["status"] == "success"
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary file left behind


def test_validate_and_show_cli(write, tmp_path, capsys):
    good = write("good.yaml", TREE)
    bad = write(
        "bad.yaml",
        textwrap.dedent("""
        root:
          sequence:
            children:
              - t_reed: {}
              - retry: {attempts: 0, child: {always_success: {}}}
        """),
    )
    assert main(["validate", str(good)]) == 0
    assert main(["validate", str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml:4:9: error[unknown]" in err and "bad.yaml:5:" in err and "Traceback" not in err
    assert main(["validate", "--json", str(bad)]) == 2
    data = json.loads(capsys.readouterr().out)
    assert data["valid"] is False and {d["line"] for d in data["files"][str(bad)]} == {4, 5}
    assert main(["validate", str(tmp_path / "missing.yaml")]) == 2
    assert main(["show", str(good)]) == 0
    assert "drive" in capsys.readouterr().out
    code = main(["show", str(good), "--svg", str(tmp_path / "pic.svg")])
    assert (tmp_path / "pic.dot").read_text().startswith('digraph "fake_trial"')
    import shutil

    if shutil.which("dot") is None:
        assert code == 1 and "apt-get install graphviz" in capsys.readouterr().err
    else:
        assert code == 0 and (tmp_path / "pic.svg").is_file()


def test_missing_subcommand_modules_are_visible_not_skipped(capsys, monkeypatch):
    import executive.cli as cli

    monkeypatch.setattr(
        cli,
        "SUBCOMMAND_MODULES",
        [*cli.SUBCOMMAND_MODULES, ("executive.cli.no_such_module", ("frobnicate",))],
    )
    assert main(["frobnicate"]) == 2
    assert "unavailable" in capsys.readouterr().err


@pytest.mark.parametrize("short", [True, False])
def test_reports_only_for_the_trials_that_fell_short(tree, tmp_path, monkeypatch, short):
    import executive.cli.run as run_mod

    monkeypatch.setattr(run_mod, "fell_short", lambda result: short)
    out = tmp_path / "run"
    result = trial(tree, out, report="failed")
    for key, name in (("report", "report.html"), ("timeline", "timeline.png"), ("tree", "tree.txt")):
        assert (out / name).is_file() is short and (key in result["files"]) is short, name
    assert json.loads((out / "result.json").read_text())["files"] == result["files"]
    assert (out / "trace.jsonl").is_file() and (out / "artifacts" / "index.jsonl").is_file()  # always kept


def test_a_trial_falls_short_when_it_fails_leaves_an_object_or_hits_hard():
    from executive.results import fell_short

    good = {"status": "success", "objects": [{"placed_in": "basket"}], "collisions": [{"severity": "minor"}]}
    assert not fell_short(good)
    assert fell_short({**good, "status": "timeout"})
    assert fell_short({**good, "objects": [{"placed_in": "basket"}, {"placed_in": None}]})
    assert fell_short({**good, "collisions": [{"severity": "major"}]})


def test_an_unknown_report_choice_is_refused_before_the_trial(tree, tmp_path):
    from executive.cli.run import TrialInputError

    with pytest.raises(TrialInputError, match="report='some'"):
        trial(tree, tmp_path / "run", report="some")
    assert not (tmp_path / "run").exists()
