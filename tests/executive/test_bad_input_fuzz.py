"""A quick seeded run of the input fuzzer (bench/fuzz_inputs.py): every case ends located or accepted.

The full run (10,000 tree cases and 2,000 of each world kind, in worker processes with a 10 s watchdog and a
memory cap) is `python -m bench fuzz_inputs`; this one runs a few hundred cases in this process, with an alarm
standing in for the watchdog.
"""

from __future__ import annotations

import tempfile
from collections import Counter
from pathlib import Path

import pytest

from bench.fuzz_inputs import GOOD, Case, classify, make_case, run_case
from executive.cli.common import load_all_skills

COUNTS = {"tree": 150, "scenario": 50, "faults": 25, "rulebook": 25}
SEED = 2024


@pytest.fixture(scope="module", autouse=True)
def skills():
    load_all_skills()


@pytest.mark.parametrize("kind", list(COUNTS))
def test_seeded_bad_input_is_always_located_or_accepted(kind):
    outcomes: Counter = Counter()
    bad: list[str] = []
    for i in range(COUNTS[kind]):
        case = make_case(kind, i, SEED)
        with tempfile.TemporaryDirectory(prefix="fuzz_") as folder:
            res = run_case(case, Path(folder), timeout=10.0)
        outcomes[res["class"]] += 1
        if res["class"] not in GOOD:
            bad.append(f"{res['label']}: {res['class']}: {res['detail']}")
    assert not bad, "\n".join(bad[:10])
    assert outcomes["located"] > COUNTS[kind] // 2  # the mutations do break files; most must be caught


def test_the_generator_is_seeded_and_varied():
    a = [make_case("tree", i, 7) for i in range(50)]
    b = [make_case("tree", i, 7) for i in range(50)]
    assert [(c.main, c.files, c.mutations) for c in a] == [(c.main, c.files, c.mutations) for c in b]
    kinds = Counter(m.split(":")[0] for c in a for m in c.mutations)
    assert len(kinds) >= 15
    assert a[0].files != make_case("tree", 0, 8).files or a[0].mutations != make_case("tree", 0, 8).mutations


def test_the_classifier_tells_bad_outcomes_apart(tmp_path):
    case = Case(kind="tree", index=0, base="x", mutations=[], secret="FUZZSECRET0001")
    (tmp_path / "t.yaml").write_text("\n\nroot: {x: 1}\n")
    located = '{"valid": false, "files": {"t.yaml": [{"file": "t.yaml", "line": 3, "column": 7, "code": "unknown"}]}}'
    at_1_1 = located.replace('"line": 3, "column": 7', '"line": 1, "column": 1')
    no_line = located.replace('"line": 3, "column": 7', '"line": 0, "column": 0')
    assert classify(case, 2, located, "", tmp_path)[0] == "located"
    assert classify(case, 0, '{"valid": true, "files": {}}', "", tmp_path)[0] == "accepted"
    assert classify(case, 2, at_1_1, "", tmp_path)[0] == "unlocated"  # the file's content starts at line 3
    assert classify(case, 2, at_1_1.replace('"unknown"', '"file"'), "", tmp_path)[0] == "located"
    assert classify(case, 2, no_line, "", tmp_path)[0] == "unlocated"
    assert classify(case, 2, "Zen of Python\n" + located, "", tmp_path)[0] == "bad_json"
    assert classify(case, 1, "", "internal error: KeyError: 'maybe'", tmp_path)[0] == "traceback"
    assert classify(case, 2, located, "TOKEN=FUZZSECRET0001", tmp_path)[0] == "leak"
    assert classify(case, 1, '{"valid": false, "files": {}}', "", tmp_path)[0] == "wrong_exit"
    assert classify(case, 2, located, "", tmp_path, library="OSError: File name too long")[0] == "traceback"
    plain = Case(kind="tree", index=3, base="x", mutations=[])  # one case in four reads the human output
    assert classify(plain, 2, "", "t.yaml:3:7: error[unknown]: no such skill\n    3 | root: {x: 1}", tmp_path)[0] == (
        "located"
    )
    assert classify(plain, 2, "", "t.yaml:1:1: error[unknown]: no such skill", tmp_path)[0] == "unlocated"
    assert classify(plain, 2, "", "error: something without a place", tmp_path)[0] == "unlocated"
