"""Verdicts on injected faults: a slip is detected when the tree's next verdict about the grasp is a FAILURE."""

from __future__ import annotations

import json

from executive.fault_review import review_faults, review_trial, slip_verdict
from executive.trace import FORMAT, VERSION, read_trace

NODES = [
    {"id": 0, "name": "Pick", "kind": "sequence", "category": "composite", "parent": None},
    {"id": 1, "name": "grasp", "kind": "grasp", "category": "skill", "parent": 0},
    {"id": 2, "name": "verify_grasp", "kind": "verify_grasp", "category": "skill", "parent": 0},
    {"id": 3, "name": "place", "kind": "place", "category": "skill", "parent": 0},
]
RECORDS = [
    {"tick": 100, "t": 10.1, "s": {"1": "F", "0": "F"}},  # slip at 10.0 as the fingers closed: grasp fails
    {"tick": 190, "t": 19.0, "s": {"1": "S"}},  # a grasp that held ...
    {"tick": 220, "t": 22.0, "s": {"2": "F"}},  # ... slipped at 20.5 in the carry: verification saw it
    {"tick": 330, "t": 33.0, "s": {"2": "S"}},  # slip at 31.0 that verification missed
    {"tick": 410, "t": 41.0, "s": {"3": "R"}},  # slip at 40.0 after verification: the robot goes to place
]


def _write_trace(path):
    header = {"type": "header", "format": FORMAT, "version": VERSION, "tree": "t", "nodes": NODES,
              "control_rate": 10, "meta": {}}  # fmt: skip
    lines = [header, *RECORDS, {"type": "end", "tick": 500, "t": 50.0, "status": "failure", "reason": ""}]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


RESULT = {
    "status": "failure",
    "objects": [{"id": "dish_0", "placed_in": "lower_rack"}, {"id": "bowl_0", "placed_in": None}],
    "faults": {
        "counts": {"grasp_slip": 5, "frame_dropout": 1},
        "events": [
            {"time": 10.0, "fault": "grasp_slip", "object": "dish_0"},
            {"time": 20.5, "fault": "grasp_slip", "object": "dish_0"},
            {"time": 31.0, "fault": "grasp_slip", "object": "bowl_0"},
            {"time": 40.0, "fault": "grasp_slip", "object": "bowl_0"},
            {"time": 45.0, "fault": "grasp_slip", "object": "bowl_0"},  # nothing decided before the end
            {"time": 12.0, "fault": "frame_dropout"},
        ],
    },
    "files": {"trace": "trace.jsonl"},
}


def test_slip_verdicts_on_a_trace(tmp_path):
    faults = review_faults(RESULT, read_trace(_write_trace(tmp_path / "trace.jsonl")))
    slips = [e for e in faults["events"] if e["fault"] == "grasp_slip"]
    assert [(e["detected"], e["detected_by"]) for e in slips] == [
        (True, "grasp"), (True, "verify_grasp"), (False, None), (False, None), (False, None)]  # fmt: skip
    assert [e["recovered"] for e in slips] == [True, True, False, False, False]  # dish placed, bowl not
    dropout = next(e for e in faults["events"] if e["fault"] == "frame_dropout")
    assert dropout["recovered"] is False and "detected" not in dropout  # the tree's root failed
    assert faults["detected"] == {"grasp_slip": 2} and faults["recovered"] == {"grasp_slip": 2}
    assert faults["injected"] == {"grasp_slip": 5, "frame_dropout": 1}
    assert "detected" not in RESULT["faults"]["events"][0]  # the input is left as it was


def test_a_trial_wide_fault_is_recovered_only_when_the_tree_still_succeeds():
    for status, recovered in (("success", True), ("failure", False), ("timeout", False), ("error", False)):
        faults = review_faults({**RESULT, "status": status}, None)
        assert next(e for e in faults["events"] if e["fault"] == "frame_dropout")["recovered"] is recovered
    assert all(e["detected"] is None for e in faults["events"] if e["fault"] == "grasp_slip")  # no trace


def test_the_first_verdict_after_the_slip_counts():
    timeline = [(5.0, "verify_grasp", "F"), (11.0, "lift", "S"), (12.0, "verify_grasp", "S"), (13.0, "place", "F")]
    assert slip_verdict(timeline, 10.0) == (False, None)
    assert slip_verdict(timeline, 12.5) == (True, "place")


def test_a_failure_the_tree_ignores_is_no_verdict(tmp_path):
    nodes = [
        *NODES,
        {"id": 4, "name": "Back off if there is room", "kind": "failure_is_success", "category": "decorator",
         "parent": 0},
        {"id": 5, "name": "Back off", "kind": "move_base", "category": "skill", "parent": 4},
        {"id": 6, "name": "Still holding it", "kind": "holding", "category": "skill", "parent": 0},
    ]  # fmt: skip
    header = {"type": "header", "format": FORMAT, "version": VERSION, "tree": "t", "nodes": nodes,
              "control_rate": 10, "meta": {}}  # fmt: skip
    records = [
        {"tick": 100, "t": 10.0, "s": {"5": "F", "4": "S"}},  # slipped at 9.9; the back-off found no room
        {"tick": 120, "t": 12.0, "s": {"2": "S"}},  # verification missed it
        {"tick": 200, "t": 20.0, "s": {"6": "F"}},  # slipped at 19.5 in the carry: the guard saw it
    ]
    path = tmp_path / "trace.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in [header, *records]))
    result = {"faults": {"counts": {"grasp_slip": 2}, "events": [
        {"time": 9.9, "fault": "grasp_slip", "object": "dish_0"},
        {"time": 19.5, "fault": "grasp_slip", "object": "dish_0"}]}}  # fmt: skip
    events = review_faults(result, read_trace(path))["events"]
    assert [(e["detected"], e["detected_by"]) for e in events] == [(False, None), (True, "holding")]


def test_review_trial_reads_the_trace_beside_the_result(tmp_path):
    _write_trace(tmp_path / "trace.jsonl")
    reviewed = review_trial(RESULT, tmp_path)
    assert reviewed["faults"]["detected"] == {"grasp_slip": 2}
    assert review_trial(RESULT, tmp_path / "missing")["faults"]["detected"] == {}
    assert review_trial({"status": "success"}, tmp_path) == {"status": "success"}
