"""Loader round-trips: every node kind from YAML to py_trees behaviours, and back to YAML."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import ParallelPolicy, Status

from executive import decorators
from executive.loader import build_tree, dump_tree, load_tree, load_tree_text, spec_to_dict

LEAF = "t_write: {value: 2}"


def one(kind_yaml: str):
    """Load a tree whose root is `kind_yaml` and build it."""
    spec = load_tree_text(f"name: k\nroot:\n{kind_yaml}")
    return spec, build_tree(spec)


def _strip_include(d):
    d = dict(d)
    d.pop("include", None)
    if "children" in d:
        d["children"] = [_strip_include(c) for c in d["children"]]
    return d


def assert_round_trip(spec):
    again = load_tree_text(dump_tree(spec))
    assert _strip_include(spec_to_dict(again.root)) == _strip_include(spec_to_dict(spec.root))


@pytest.mark.parametrize(
    "kind, cls, memory",
    [("sequence", py_trees.composites.Sequence, True), ("selector", py_trees.composites.Selector, False)],
)
def test_composites_with_memory(kind, cls, memory):
    spec, built = one(
        f"  {kind}:\n    name: C\n    memory: {str(memory).lower()}\n    children:\n      - {LEAF}\n"
        f"      - always_success: {{}}\n"
    )
    assert isinstance(built.root, cls) and built.root.memory is memory and built.root.name == "C"
    assert [c.name for c in built.root.children] == ["t_write", "always_success"]
    assert_round_trip(spec)


def test_memory_defaults_to_true():
    _, built = one(f"  selector:\n    children: [{{{LEAF}}}]\n")
    assert built.root.memory is True


@pytest.mark.parametrize(
    "policy, extra, policy_cls",
    [
        ("success_on_all", "", ParallelPolicy.SuccessOnAll),
        ("success_on_one", "", ParallelPolicy.SuccessOnOne),
        ("success_on_selected", "    selected: [b]\n", ParallelPolicy.SuccessOnSelected),
    ],
)
def test_parallel_policies(policy, extra, policy_cls):
    spec, built = one(
        f"  parallel:\n    policy: {policy}\n{extra}    children:\n      - always_success: {{name: a}}\n"
        f"      - always_running: {{name: b}}\n"
    )
    assert isinstance(built.root.policy, policy_cls)
    if policy == "success_on_selected":
        assert [c.name for c in built.root.policy.children] == ["b"]
    assert_round_trip(spec)


@pytest.mark.parametrize(
    "yaml_body, cls, attrs",
    [
        ("retry: {attempts: 4, child: {CHILD}}", py_trees.decorators.Retry, {"num_failures": 4}),
        ("repeat: {count: 3, child: {CHILD}}", py_trees.decorators.Repeat, {"num_success": 3}),
        ("repeat: {count: -1, child: {CHILD}}", py_trees.decorators.Repeat, {"num_success": -1}),
        ("timeout: {seconds: 2.5, child: {CHILD}}", decorators.Timeout, {"seconds": 2.5}),
        ("delay: {seconds: 1, child: {CHILD}}", decorators.Delay, {"seconds": 1.0}),
        ("inverter: {child: {CHILD}}", py_trees.decorators.Inverter, {}),
        ("failure_is_success: {child: {CHILD}}", py_trees.decorators.FailureIsSuccess, {}),
        ("failure_is_running: {child: {CHILD}}", py_trees.decorators.FailureIsRunning, {}),
        ("running_is_failure: {child: {CHILD}}", py_trees.decorators.RunningIsFailure, {}),
        ("running_is_success: {child: {CHILD}}", py_trees.decorators.RunningIsSuccess, {}),
        ("success_is_failure: {child: {CHILD}}", py_trees.decorators.SuccessIsFailure, {}),
        ("success_is_running: {child: {CHILD}}", py_trees.decorators.SuccessIsRunning, {}),
        ("pass_through: {child: {CHILD}}", py_trees.decorators.PassThrough, {}),
        (
            "one_shot: {policy: on_completion, child: {CHILD}}",
            py_trees.decorators.OneShot,
            {"policy": py_trees.common.OneShotPolicy.ON_COMPLETION},
        ),
        (
            "condition: {status: failure, child: {CHILD}}",
            py_trees.decorators.Condition,
            {"succeed_status": Status.FAILURE},
        ),
        (
            "eternal_guard: {key: /t/value, equals: 2, child: {CHILD}}",
            decorators.BlackboardGuard,
            {"key": "/t/value", "equals": 2},
        ),
        (
            "status_to_blackboard: {key: /t/status, child: {CHILD}}",
            py_trees.decorators.StatusToBlackboard,
            {"variable_name": "/t/status"},
        ),
        (
            "for_each: {source: /t/items, target: /t/item, child: {CHILD}}",
            py_trees.decorators.ForEach,
            {"source_key": "/t/items", "target_key": "/t/item"},
        ),
    ],
)
def test_decorators(yaml_body, cls, attrs):
    child = "t_read_optional: {}"
    body = yaml_body.replace("{CHILD}", "{" + child + "}")
    # keys the guard and for_each read must be written first
    text = (
        f"  sequence:\n    children:\n      - {LEAF}\n"
        "      - set_blackboard: {key: /t/items, value: [1, 2]}\n"
        f"      - {body}\n"
    )
    spec, built = one(text)
    deco = built.root.children[2]
    assert type(deco) is cls
    for k, v in attrs.items():
        assert getattr(deco, k) == v
    assert deco.children[0].name == "t_read_optional"
    assert_round_trip(spec)


def test_skill_params_ports_and_names():
    spec, built = one("  t_move: {name: Drive, duration: 2.5}\n")
    b = built.root
    assert b.name == "Drive" and b.params.duration == 2.5 and b.params.fail is False
    spec, built = one("  t_read_optional: {inp: relative/key}\n")
    assert built.root.keys == {"inp": "/relative/key"}  # relative keys of the main tree are rooted


def test_include_with_remap_and_local_keys(write):
    write(
        "sub/inner.yaml",
        """
        name: inner
        root:
          sequence:
            children:
              - t_write: {out: local}
              - t_read: {inp: local}
              - t_read: {name: outer, inp: value_in}
        """,
    )
    main = write(
        "main.yaml",
        """
        root:
          sequence:
            children:
              - t_write: {out: /task/v}
              - include: {file: sub/inner.yaml, remap: {value_in: /task/v}}
              - include: {file: sub/inner.yaml, name: Again, remap: {value_in: /task/v}}
        """,
    )
    spec = load_tree(main)
    built = build_tree(spec)
    first, second = built.root.children[1], built.root.children[2]
    assert first.name == "inner" and second.name == "Again"
    # unremapped relative keys are local to each include; remapped ones point at the including tree's key
    assert first.children[0].keys["out"] == "/inner/local"
    assert second.children[0].keys["out"] == "/Again/local"
    assert first.children[2].keys["inp"] == "/task/v"
    assert spec.files == [str(main), str(main.parent / "sub" / "inner.yaml")]  # each file once, in load order
    assert_round_trip(spec)


def test_nested_include_remaps_absolute_keys(write):
    write("leaf.yaml", "root: {t_read: {inp: /t/value}}\n")
    write("mid.yaml", "root: {include: {file: leaf.yaml}}\n")
    main = write(
        "main.yaml",
        """
        root:
          sequence:
            children:
              - t_write: {out: /real}
              - include: {file: mid.yaml, remap: {/t/value: /real}}
        """,
    )
    built = build_tree(load_tree(main))
    assert built.root.children[1].keys["inp"] == "/real"


def test_imports_and_control_rate(write, tmp_path):
    (tmp_path / "local_skills_mod.py").write_text(
        "from executive.registry import skill\nfrom executive.skill import Skill\n"
        "@skill('t_local_only')\nclass L(Skill):\n    '''A skill beside the tree file.'''\n"
        "    def update(self):\n        return None\n"
    )
    main = write("tree.yaml", "imports: [local_skills_mod]\ncontrol_rate: 25\nroot: {t_local_only: {}}\n")
    spec = load_tree(main)
    assert spec.control_rate == 25.0 and spec.imports == ["local_skills_mod"]
    assert build_tree(spec).root.name == "t_local_only"


def test_yaml_anchors_and_merge_keys():
    spec, built = one(
        "  sequence:\n    children:\n      - t_move: &m {duration: 2}\n      - t_move: {<<: *m, fail: true}\n"
    )
    a, b = built.root.children
    assert a.params.duration == 2 and b.params.duration == 2 and b.params.fail is True
