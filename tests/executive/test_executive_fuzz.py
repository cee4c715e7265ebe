"""Property-based fuzzing: whatever the input, the loader returns a tree or raises its own TreeError."""

from __future__ import annotations

import contextlib

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive import registry
from executive.errors import TreeError
from executive.loader import TOP_LEVEL_KEYS, build_tree, load_tree_text
from executive.spec import KINDS

NAMES = [
    *KINDS,
    "t_write",
    "t_read",
    "t_move",
    "wait",
    "always_success",
    "name",
    "children",
    "child",
    "memory",
    "attempts",
    "seconds",
    "count",
    "policy",
    "key",
    "file",
    "remap",
    "duration",
    "value",
    "inp",
    "out",
    "root",
    "imports",
    "control_rate",
    "selected",
    "status",
    "equals",
    "source",
    "target",
]

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True),
    st.text(max_size=8),
    st.sampled_from(NAMES),
    st.sampled_from(["/t/value", "a/b", "sub.yaml", "success_on_one"]),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(NAMES), inner, max_size=4)),
    max_leaves=30,
)
documents = st.dictionaries(st.sampled_from(["name", "root", "imports", "control_rate", "extra"]), values, max_size=4)


def why_invalid(text: str) -> str | None:
    """A reason the document cannot be a tree, judged independently of the loader (None: no reason found).

    Only necessary conditions, on what PyYAML reads: a tree file is a mapping of the top-level keys with a
    `root` that is a node, a mapping with exactly one key naming a composite, decorator, `include` or a
    registered skill. Text PyYAML itself rejects is left to the loader's own judgement.
    """
    try:
        doc = yaml.safe_load(text)
    except Exception:  # noqa: BLE001 - any PyYAML failure: no independent verdict
        return None
    if not isinstance(doc, dict):
        return f"the document is a {type(doc).__name__}, not a mapping"
    unknown = [k for k in doc if k not in TOP_LEVEL_KEYS]
    if unknown:
        return f"unknown top-level keys {unknown}"
    if "root" not in doc:
        return "no root"
    root = doc["root"]
    if not isinstance(root, dict) or len(root) != 1:
        return f"root is not a one-key mapping: {root!r}"
    (kind,) = root
    if not isinstance(kind, str) or not (kind in KINDS or registry.get(kind)):
        return f"root names no node kind or skill: {kind!r}"
    return None


def check(text: str) -> None:
    """The loader returns a spec or raises a TreeError with marks; it never accepts what cannot be a tree."""
    reason = why_invalid(text)
    try:
        spec = load_tree_text(text, file="fuzz.yaml", base_dir="/nonexistent")
    except TreeError as exc:
        assert exc.diagnostics and all(d.mark.line >= 1 and d.mark.column >= 1 for d in exc.diagnostics)
        return
    assert reason is None, f"loaded a document that cannot be a tree ({reason}):\n{text}"
    assert spec.root is not None and spec.files == ["fuzz.yaml"]
    with contextlib.suppress(TreeError):
        built = build_tree(spec)
        assert built.root is not None


def check_rejected(text: str) -> None:
    """The loader must refuse this text with a TreeError whose every diagnostic has a position."""
    with pytest.raises(TreeError) as info:
        load_tree_text(text, file="fuzz.yaml", base_dir="/nonexistent")
    assert info.value.diagnostics and all(d.mark.line >= 1 for d in info.value.diagnostics)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_structured_documents(doc):
    check(yaml.safe_dump(doc))


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.sampled_from(list("root:seqn {}[]-,'\"&*!|>#\t\n ")),
            st.sampled_from(NAMES),
            st.text(max_size=3),
        ),
        max_size=60,
    )
)
def test_arbitrary_text(pieces):
    check("".join(pieces))


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.sampled_from(
            [
                "root:",
                "  sequence:",
                "    children:",
                "      - t_write: {}",
                "      - t_read:",
                "  retry: {attempts: 2, child: {wait: {seconds: 1}}}",
                "\t- x",
                "  &a [*a]",
                "      - include: {file: x.yaml}",
                "  !!binary foo",
                "  2020-13-45",
                "  [[[[",
                "<<: 1",
            ]
        ),
        max_size=8,
    )
)
def test_line_soup(lines):
    check("\n".join(lines) + "\n")


def test_recursive_alias_and_deep_nesting():
    check_rejected("root: &a {sequence: {children: [*a]}}\n")
    check_rejected("root: " + "[" * 3000 + "]" * 3000 + "\n")
    check_rejected("root:\n" + "".join("  " * i + "- sequence:\n" for i in range(1, 400)))


def test_the_oracle_knows_a_tree_from_a_non_tree():
    # the fuzz tests lean on why_invalid: it must accept trees and name what is wrong with the rest
    assert why_invalid("root: {always_success: {}}\n") is None
    assert why_invalid("name: x\nroot: {sequence: {children: []}}\n") is None
    assert "unknown top-level" in why_invalid("extra: 1\nroot: {always_success: {}}\n")
    assert why_invalid("name: x\n") == "no root"
    assert "not a mapping" in why_invalid("- root\n")
    assert "one-key" in why_invalid("root: {always_success: {}, wait: {}}\n")
    assert "no node kind" in why_invalid("root: {no_such_skill: {}}\n")


def test_check_fails_when_the_loader_accepts_a_non_tree(monkeypatch):
    # a loader that accepts anything (it returns a good tree whatever the text) must not get past check()
    good = load_tree_text("root: {always_success: {}}\n", file="fuzz.yaml")
    check("root: {always_success: {}}\n")
    monkeypatch.setitem(globals(), "load_tree_text", lambda text, **kw: good)
    with pytest.raises(AssertionError, match="cannot be a tree"):
        check("extra: 1\nroot: {always_success: {}}\n")
    with pytest.raises(pytest.fail.Exception):
        check_rejected("root: [\n")
