"""Bad scenario, fault and rulebook files: every fault located, nothing that hangs, `dishwasher validate` for them."""

from __future__ import annotations

import json
import os
import time

import pytest

from executive.cli import main
from world.faults import load_faults
from world.scenario import MAX_LAYOUT_ATTEMPTS, ScenarioError, check_scenario, load_scenario

GOOD = "name: t\nobjects:\n  - {kind: plate, colour: red}\n  - {kind: fork, colour: blue}\n"


def error_of(tmp_path, text: str | bytes, name: str = "s.yaml") -> str:
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ScenarioError) as info:
        check_scenario(path)
    return str(info.value)


@pytest.mark.parametrize(
    "text, where, says",
    [
        ("name: t\ntime_limit: 600\ntime_limit: 30\nobjects: [{kind: plate, colour: red}]\n", ":3:1:", "duplicate"),
        ("name: t\ntime_limit: .inf\nobjects: [{kind: plate, colour: red}]\n", ":2:13:", "not a finite number"),
        ("name: t\ntable: {height: .nan}\nobjects: [{kind: plate, colour: red}]\n", ":2:17:", "not a finite"),
        ("name: t\ntime_limit: " + "9" * 5000 + "\nobjects: []\n", ":2:13:", "4300 digits"),
        ("name: t\nrulebook: " + "1" * 100 + "\nobjects: [{kind: plate, colour: red}]\n", ":2:", "rulebook"),
        ("name: t\nlayout: {max_attempts: 1000000000000000000}\nobjects: [{kind: plate}]\n", ":2:", "less"),
        ("name: t\nlayout: {max_attempts: 1.0e+18}\nobjects: [{kind: plate, colour: red}]\n", ":2:", "max_attempts"),
        ("name: t\nobjects:\n  - {kind: plate, colour: red, pose: [0.9, 0]}\n", ":3:", "off the table"),
        ('name: t\nobjects:\n  - {kind: plate, colour: "re\\u0007d"}\n', ":3:", "colour"),
        ("name: t\nobjects:\n  - {kind: plate, colour: re\x07d}\n", ":3:29:", "control character"),
        ("name: t\nobjects: " + "[" * 300 + "]" * 300 + "\n", ":2:", "deeper"),
        ("name: t\n---\nobjects: []\n", ":2:1:", "second YAML document"),
        ("name: !!python/name:os.system t\nobjects: []\n", ":1:7:", "tag"),
        ("\n\n# a comment\n", ":1:1:", "empty"),
        ("- just\n- a list\n", ":1:1:", "mapping of fields"),
    ],
)
def test_scenario_faults_are_located(tmp_path, text, where, says):
    msg = error_of(tmp_path, text)
    assert where in msg and says in msg, msg
    assert msg.startswith(str(tmp_path / "s.yaml")), msg


def test_non_utf8_bytes_and_odd_files_are_scenario_errors(tmp_path):
    msg = error_of(tmp_path, b"name: t\nobjects:\n  - {kind: plate, colour: r\xe9d}\n")
    assert ":3:28:" in msg and "UTF-8" in msg
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path, says in ((fifo, "FIFO"), (tmp_path, "directory"), (tmp_path / ("x" * 300), "too long")):
        started = time.perf_counter()
        with pytest.raises(ScenarioError, match=says):
            load_scenario(path)
        assert time.perf_counter() - started < 2


def test_an_alias_bomb_and_a_table_that_cannot_hold_the_objects_end_quickly(tmp_path):
    bomb = "name: t\nb0: &b0 [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"b{k}: &b{k} [" + ", ".join([f"*b{k - 1}"] * 9) + "]\n" for k in range(1, 10)
    )
    started = time.perf_counter()
    msg = error_of(tmp_path, bomb + "objects: [{kind: plate, colour: red}]\n")
    assert "YAML values" in msg and time.perf_counter() - started < 2
    crowded = f"name: t\ntable: {{size: [0.3, 0.3]}}\nlayout: {{max_attempts: {MAX_LAYOUT_ATTEMPTS}}}\nobjects:\n"
    crowded += "".join("  - {kind: plate, colour: red}\n" for _ in range(24))
    started = time.perf_counter()
    msg = error_of(tmp_path, crowded)
    assert "no free place" in msg and ":5:5:" in msg and time.perf_counter() - started < 10


def test_fault_files_are_read_as_safely(tmp_path):
    path = tmp_path / "f.yaml"
    path.write_text("frame_dropout: 0.1\nframe_dropout: 0.2\n")
    with pytest.raises(ScenarioError, match=r"f.yaml:2:1: duplicate key `frame_dropout` \(first at line 1\)"):
        load_faults(path)
    path.write_text("nudge: {after: first_perception, distance: .inf}\n")
    with pytest.raises(ScenarioError, match=r":1:44: inf is not a finite number"):
        load_faults(path)


def test_validate_takes_scenarios_faults_and_rulebooks(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    faults = tmp_path / "f.yaml"
    faults.write_text("frame_dropout: 2\n")
    book = tmp_path / "book.yaml"
    book.write_text("year: 2018\ntitle: t\nsource: s\ntime_limit: 600\nitems: []\n")
    scenario = tmp_path / "bad.yaml"
    scenario.write_text("name: t\nobjects:\n  - {kind: saucer, colour: red}\n")
    assert main(["validate", "--json", str(good), str(faults), str(book), str(scenario)]) == 2
    doc = json.loads(capsys.readouterr().out)
    assert doc["kinds"] == {
        str(good): "scenario",
        str(faults): "faults",
        str(book): "rulebook",
        str(scenario): "scenario",
    }
    assert doc["files"][str(good)] == []
    ((f,),) = [doc["files"][str(faults)]]
    assert (f["line"], f["column"], f["code"]) == (1, 1, "faults")  # at its key, as every field error
    assert "less than or equal to 1" in f["message"]
    ((b,),) = [doc["files"][str(book)]]
    assert b["line"] == 5 and "items" in b["message"]
    ((s,),) = [doc["files"][str(scenario)]]
    assert (s["line"], s["code"]) == (3, "scenario") and "objects.0.kind" in s["message"]
    # --kind overrides what the content says
    assert main(["validate", "--kind", "faults", str(good)]) == 2
    assert "unknown field 'name'" in capsys.readouterr().err
    assert main(["validate", str(good)]) == 0
    assert "good.yaml: valid (scenario)" in capsys.readouterr().out


def test_run_refuses_an_unreadable_rulebook_or_scenario_path_as_bad_input(tmp_path, capsys):
    tree = tmp_path / "t.yaml"
    tree.write_text("root: {always_success: {}}\n")
    long_name = str(tmp_path / ("r" * 300 + ".yaml"))
    for option in ("--rulebook", "--scenario", "--faults"):
        assert main(["run", str(tree), option, long_name, "--out", str(tmp_path / "run")]) == 2
        assert "too long" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_an_empty_reach_depth_is_an_error_not_a_crash(tmp_path):
    msg = error_of(tmp_path, "name: t\ntable: {reach_depth: {}}\nobjects: [{kind: plate, colour: red}]\n")
    assert ":2:" in msg and "at least one class" in msg
