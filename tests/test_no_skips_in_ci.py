"""CI's guard (tests/conftest.py): with DISHWASHER_NO_SKIPS=1 a skipped test, or a module skipped for a missing
optional dependency, fails the run; without it, skips stay skips."""

from __future__ import annotations

from pathlib import Path

pytest_plugins = ["pytester"]

SKIPPING = """
import pytest

def test_skips():
    pytest.skip("graphviz is not installed")

def test_passes():
    assert True
"""

MISSING = """
import pytest

pytest.importorskip("no_such_optional_dependency_anywhere")

def test_never_runs():
    assert False
"""


def test_skips_fail_only_when_ci_forbids_them(pytester, monkeypatch):
    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text())
    pytester.makepyfile(test_skipping=SKIPPING)
    monkeypatch.delenv("DISHWASHER_NO_SKIPS", raising=False)
    pytester.runpytest("-p", "no:cacheprovider").assert_outcomes(passed=1, skipped=1)
    monkeypatch.setenv("DISHWASHER_NO_SKIPS", "1")
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*graphviz is not installed*DISHWASHER_NO_SKIPS=1 forbids skips*"])


def test_a_module_skipped_for_a_missing_dependency_fails_the_run(pytester, monkeypatch):
    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text())
    pytester.makepyfile(test_missing=MISSING)
    monkeypatch.delenv("DISHWASHER_NO_SKIPS", raising=False)
    pytester.runpytest("-p", "no:cacheprovider").assert_outcomes(skipped=1)
    monkeypatch.setenv("DISHWASHER_NO_SKIPS", "1")
    result = pytester.runpytest("-p", "no:cacheprovider")
    assert result.ret != 0
    result.stdout.fnmatch_lines(["*no_such_optional_dependency_anywhere*DISHWASHER_NO_SKIPS=1 forbids skips*"])
