"""Every test function in tests/ can fail: it reaches an assertion.

A test reaches one when its body (nested functions included) has an `assert`, calls `pytest.raises`,
`pytest.warns`, `pytest.fail` or `pytest.deprecated_call`, calls an `assert...` function of a library (numpy's
`np.testing.assert_array_equal`, a mock's `assert_called_once`), or calls a helper that reaches one. Helpers are
resolved by name, transitively: the functions of the same module, then those of the tests package's helper
modules (conftest, fakes and every other module under tests/ that is not a test module). A helper whose name
starts with `assert` but that is defined in tests/ must really assert.
"""

from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parent
PYTEST_CHECKS = {"raises", "warns", "fail", "deprecated_call"}

# test functions that reach no assertion on purpose, each with the reason
ALLOWED: dict[str, str] = {}


def _called_name(call: ast.Call) -> tuple[str, str | None]:
    """(the called name, the object it is looked up on when it is an attribute: `pytest` in `pytest.raises`)."""
    f = call.func
    if isinstance(f, ast.Name):
        return f.id, None
    if isinstance(f, ast.Attribute):
        owner = f.value.id if isinstance(f.value, ast.Name) else None
        return f.attr, owner
    return "", None


def _checks_directly(fn: ast.AST) -> bool:
    for node in ast.walk(fn):
        if isinstance(node, ast.Assert):
            return True
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id == "AssertionError":
                return True
        if isinstance(node, ast.Call):
            name, owner = _called_name(node)
            if owner == "pytest" and name in PYTEST_CHECKS:
                return True
    return False


def _calls(fn: ast.AST) -> set[str]:
    return {_called_name(n)[0] for n in ast.walk(fn) if isinstance(n, ast.Call)} - {""}


def _functions(tree: ast.Module) -> list[ast.AST]:
    """Every function defined in a module (top level, in classes, nested)."""
    return [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]


def asserting(functions: list[ast.AST], outer: set[str] = frozenset(), defined: set[str] = frozenset()) -> set[str]:
    """The names of `functions` that reach an assertion, given the names in `outer` that do; `defined` names
    (besides these functions') are ours, so an `assert...` name among them is not taken for a library's."""
    ours = {fn.name for fn in functions} | set(defined) | set(outer)
    known = {fn.name for fn in functions if _checks_directly(fn)}
    calls = [(fn.name, _calls(fn)) for fn in functions]
    changed = True
    while changed:
        changed = False
        for name, callees in calls:
            if name in known:
                continue
            if any(c in known or c in outer or (c.startswith("assert") and c not in ours) for c in callees):
                known.add(name)
                changed = True
    return known


def helper_modules(root: Path = TESTS) -> list[Path]:
    """The tests' helper modules: conftest, fakes and every module under tests/ that is not a test module."""
    return [p for p in sorted(root.rglob("*.py")) if not p.name.startswith("test_")]


def helper_functions(root: Path = TESTS) -> list[ast.AST]:
    out: list[ast.AST] = []
    for path in helper_modules(root):
        out.extend(_functions(ast.parse(path.read_text(encoding="utf-8"), str(path))))
    return out


def helper_assertions(root: Path = TESTS) -> set[str]:
    """Names of the functions of the tests' helper modules that reach an assertion."""
    return asserting(helper_functions(root))


def unchecked_tests(
    source: str, helpers: set[str], where: str = "<source>", defined: set[str] = frozenset()
) -> list[str]:
    """The test functions of one test module that reach no assertion."""
    tree = ast.parse(source, where)
    own = asserting(_functions(tree), helpers, defined)
    tests = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            tests.append(node)
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            tests.extend(n for n in node.body if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef))
    return [t.name for t in tests if t.name.startswith("test") and t.name not in own]


def test_every_test_function_reaches_an_assertion():
    functions = helper_functions()
    helpers, defined = asserting(functions), {fn.name for fn in functions}
    offenders = []
    for path in sorted(TESTS.rglob("test_*.py")):
        rel = path.relative_to(TESTS.parent).as_posix()
        for name in unchecked_tests(path.read_text(encoding="utf-8"), helpers, rel, defined):
            if f"{rel}::{name}" not in ALLOWED:
                offenders.append(f"{rel}::{name}")
    assert not offenders, "tests that cannot fail (no assertion reachable):\n" + "\n".join(offenders)


def test_the_walker_tells_a_test_that_can_fail_from_one_that_cannot():
    source = """
import pytest

def check(x):
    assert x > 0

def relay(x):
    check(x)

def quiet(x):
    return x + 1

def test_asserts():
    assert quiet(1) == 2

def test_through_a_helper():
    relay(1)

def test_raises():
    with pytest.raises(ValueError):
        int("x")

def test_numpy():
    np.testing.assert_array_equal([1], [1])

def test_with_a_fixture_helper():
    shared_check(3)

def test_nothing():
    quiet(1)

def test_calls_a_quiet_local_assert_named_helper():
    assert_nothing(1)

def assert_nothing(x):
    return x

class TestGroup:
    def test_in_a_class(self):
        quiet(2)

def helper_not_a_test():
    quiet(3)
"""
    found = unchecked_tests(source, helpers={"shared_check"})
    assert found == ["test_nothing", "test_calls_a_quiet_local_assert_named_helper", "test_in_a_class"]


def test_helpers_of_the_tests_package_count_only_when_they_assert():
    helpers = helper_assertions()
    assert "tick_until_done" not in helpers  # tests/skills/fakes.py: ticks a behaviour, asserts nothing
    assert "make_context" not in helpers
    assert "run" in helpers  # tests/world/simbody_grasping.py: raises AssertionError when a motion hangs
    assert "scripted_pick" in helpers  # through run(), transitively
