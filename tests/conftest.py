"""Settings of the whole test session.

With DISHWASHER_NO_SKIPS=1 (`.ci/run` sets it) a skipped test, or a test module skipped at import, is a
failure: CI installs every optional dependency (`make cluster`), so no test may be left out for want of one.
"""

from __future__ import annotations

import os

import pytest


def _no_skips() -> bool:
    return os.environ.get("DISHWASHER_NO_SKIPS", "") == "1"


def _fail(report, what: str) -> None:
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    report.outcome = "failed"
    report.longrepr = f"{what} was skipped ({reason}), and DISHWASHER_NO_SKIPS=1 forbids skips"


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    report = yield
    if _no_skips() and report.skipped and not hasattr(report, "wasxfail"):
        _fail(report, item.nodeid)
    return report


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector: pytest.Collector):
    report = yield
    if _no_skips() and report.skipped:
        _fail(report, collector.nodeid)
    return report
