"""Every validation error, on a crafted bad file, with the line (and column) it points at."""

from __future__ import annotations

import textwrap
import typing

import pytest

from executive.errors import TreeError
from executive.loader import build_tree, load_tree, load_tree_text


def diags(text: str):
    with pytest.raises(TreeError) as info:
        load_tree_text(textwrap.dedent(text).lstrip("\n"), file="bad.yaml")
    return info.value.diagnostics


def only(text: str, code: str):
    ds = diags(text)
    assert [d.code for d in ds] == [code], [d.format() for d in ds]
    return ds[0]


def ok(text: str):
    """The spec of a tree that must load: a TreeError fails the test with every diagnostic."""
    try:
        spec = load_tree_text(textwrap.dedent(text).lstrip("\n"))
    except TreeError as exc:
        pytest.fail(f"the tree should load, but:\n{exc.format()}")
    assert build_tree(spec).root is not None
    return spec


def test_yaml_syntax_error_has_its_line():
    d = only(
        """
        root:
          sequence:
            children:
              - t_write: {value: 1
              - t_read: {}
        """,
        "yaml",
    )
    assert d.mark.file == "bad.yaml" and d.mark.line in (4, 5) and "syntax" in d.message


def test_tabs_get_a_hint():
    d = diags("root:\n\tsequence: {}\n")[0]
    assert d.mark.line == 2 and "tab" in d.hint.lower()


def test_duplicate_key():
    d = only(
        """
        root:
          t_move: {duration: 1, duration: 2}
        """,
        "yaml",
    )
    assert (d.mark.line, d.mark.column) == (2, 25) and "duplicate key `duration`" in d.message


def test_unknown_skill_with_did_you_mean():
    d = only(
        """
        root:
          sequence:
            children:
              - t_writ: {value: 1}
        """,
        "unknown",
    )
    assert (d.mark.line, d.mark.column) == (4, 9) and "`t_write`" in d.hint


def test_unknown_option_and_parameter_suggest_names():
    ds = diags("""
        root:
          sequence:
            memroy: false
            children:
              - t_move: {duraton: 1}
        """)
    assert [(d.mark.line, d.code) for d in ds] == [(3, "tree"), (5, "params")]
    assert "`memory`" in ds[0].hint and "`duration`" in ds[1].hint


def test_missing_and_mistyped_parameters():
    ds = diags("""
        root:
          sequence:
            children:
              - wait: {}
              - t_move: {duration: fast}
              - retry: {attempts: two, child: {always_success: {}}}
              - timeout: {seconds: -1, child: {always_success: {}}}
        """)
    got = [(d.mark.line, d.code) for d in ds]
    assert got == [(4, "params"), (5, "params"), (6, "params"), (7, "params")]
    assert "missing parameter `seconds`" in ds[0].message
    assert "duration" in ds[1].message and "'fast'" in ds[1].message
    assert "attempts" in ds[2].message and "integer" in ds[2].hint
    assert "greater than 0" in ds[3].message


def test_wrong_child_counts():
    ds = diags("""
        root:
          sequence:
            children:
              - selector: {}
              - sequence: {children: []}
              - retry: {attempts: 2}
              - inverter:
                  child:
                    - always_success: {}
                    - always_failure: {}
              - repeat: {count: 2, children: [{always_success: {}}]}
              - t_move: {child: {always_success: {}}}
              - sequence: {children: {always_success: {}}}
        """)
    assert [(d.mark.line, d.code) for d in ds] == [
        (4, "children"),
        (5, "children"),
        (6, "children"),
        (9, "children"),
        (11, "children"),
        (12, "params"),
        (13, "children"),
    ]
    assert "`selector` has no `children`" in ds[0].message
    assert "at least one child" in ds[1].message
    assert "no `child`" in ds[2].message
    assert "list of 2" in ds[3].message and "sequence" in ds[3].hint
    assert "exactly one `child`" in ds[4].message
    assert "leaf" in ds[5].message


def test_node_shape_errors():
    ds = diags("""
        root:
          sequence:
            children:
              - t_write
              - {t_write: {}, name: x}
              - 42
              - {}
        """)
    assert [(d.mark.line, d.code) for d in ds] == [(4, "tree"), (5, "tree"), (6, "tree"), (7, "tree")]
    assert "t_write: {}" in ds[0].hint
    assert "indent `name` under `t_write:`" in ds[1].hint
    assert "number 42" in ds[2].message


def test_top_level_errors():
    ds = diags("""
        nmae: x
        imports: [no_such_module_anywhere, "not a module"]
        control_rate: fast
        """)
    msgs = {(d.mark.line, d.code): d for d in ds if "root" not in d.message}
    assert "did you mean `name`" in msgs[(1, "tree")].hint
    assert msgs[(2, "import")].mark.column == 11
    assert "`control_rate`" in msgs[(3, "tree")].message
    assert any("no `root:`" in d.message for d in ds)
    assert any(d.code == "tree" and d.mark.line == 2 and "module names" in d.message for d in ds)


def test_bad_blackboard_key():
    d = only("root: {t_read_optional: {inp: 'has space'}}\n", "key")
    assert (d.mark.line, d.mark.column) == (1, 31)


def test_port_type_clash():
    d = only(
        """
        root:
          sequence:
            children:
              - t_write: {out: /shared}
              - t_list_reader: {inp: /shared}
        """,
        "types",
    )
    assert d.mark.line == 5 and "`list`" in d.message and "`int`" in d.message and "bad.yaml:4" in d.message


def test_data_flow_in_a_sequence():
    d = only(
        """
        root:
          sequence:
            children:
              - t_read: {}
              - t_write: {}
        """,
        "dataflow",
    )
    assert (d.mark.line, d.mark.column) == (4, 9) and "`/t/value`" in d.message
    assert "cannot run before" in d.hint


def test_data_flow_port_set_in_the_tree_points_at_the_value():
    d = only("root: {t_read: {inp: /elsewhere}}\n", "dataflow")
    assert d.mark.column == 22


def test_data_flow_selector_earlier_branch_counts():
    ok("""
        root:
          selector:
            children:
              - sequence: {children: [{t_write: {}}, {always_failure: {}}]}
              - t_read: {}
        """)


def test_data_flow_parallel_earlier_sibling_counts_later_does_not():
    ok("root: {parallel: {children: [{t_write: {}}, {t_read: {}}]}}\n")
    d = only("root: {parallel: {children: [{t_read: {}}, {t_write: {}}]}}\n", "dataflow")
    assert d.mark.line == 1


def test_data_flow_loops_do_not_count_for_the_first_pass():
    d = only(
        """
        root:
          retry:
            attempts: 3
            child:
              sequence:
                children:
                  - t_read: {}
                  - t_write: {}
        """,
        "dataflow",
    )
    assert d.mark.line == 7


def test_data_flow_branches_and_decorators():
    ok("""
        root:
          sequence:
            children:
              - selector:
                  children:
                    - inverter: {child: {t_write: {}}}
                    - always_success: {}
              - timeout: {seconds: 3, child: {t_read: {}}}
              - set_blackboard: {key: /items, value: [1, 2]}
              - for_each: {source: /items, target: /t/value, child: {t_read: {}}}
        """)


def test_data_flow_optional_ports_and_guards():
    ok("root: {t_read_optional: {}}\n")
    d = only("root: {eternal_guard: {key: /never, child: {always_success: {}}}}\n", "dataflow")
    assert d.mark.column == 29


def test_one_typo_does_not_cascade_into_data_flow_errors():
    d = only(
        """
        root:
          sequence:
            children:
              - t_writte: {}
              - t_read: {}
        """,
        "unknown",
    )
    assert d.mark.line == 4


def test_all_errors_at_once():
    ds = diags("""
        root:
          sequence:
            children:
              - t_read: {}
              - t_nope: {}
              - wait: {seconds: soon}
              - retry: {child: {always_success: {}}}
        """)
    assert len(ds) == 4 and sorted(d.mark.line for d in ds) == [4, 5, 6, 7]


def test_include_missing_file_and_cycle(write):
    write("a.yaml", "root: {include: {file: b.yaml}}\n")
    write("b.yaml", "root:\n  sequence:\n    children:\n      - include: {file: a.yaml}\n")
    with pytest.raises(TreeError) as info:
        load_tree(
            write(
                "top.yaml",
                "root:\n  sequence:\n    children:\n      - include: {file: a.yaml}\n"
                "      - include: {file: subtree/missing.yaml}\n",
            )
        )
    ds = info.value.diagnostics
    cycle = [d for d in ds if "cycle" in d.message]
    missing = [d for d in ds if "not found" in d.message]
    assert len(cycle) == 1 and cycle[0].mark.file.endswith("b.yaml") and cycle[0].mark.line == 4
    assert "a.yaml -> " in cycle[0].message and cycle[0].message.endswith("a.yaml")
    assert len(missing) == 1 and missing[0].mark.file.endswith("top.yaml") and missing[0].mark.line == 5


def test_include_errors_point_into_the_included_file(write):
    write("sub.yaml", "root:\n  sequence:\n    children:\n      - t_move: {duration: -3}\n")
    with pytest.raises(TreeError) as info:
        load_tree(write("top.yaml", "root: {include: {file: sub.yaml, remap: {objct: /x}}}\n"))
    ds = info.value.diagnostics
    assert {(d.mark.file.split("/")[-1], d.mark.line) for d in ds} == {("sub.yaml", 4), ("top.yaml", 1)}


def test_remap_of_a_key_the_subtree_does_not_use(write):
    write("sub.yaml", "root: {t_read_optional: {inp: object}}\n")
    with pytest.raises(TreeError) as info:
        load_tree(write("top.yaml", "root:\n  include:\n    file: sub.yaml\n    remap: {objct: /task/target}\n"))
    (d,) = info.value.diagnostics
    assert (d.mark.line, d.mark.column) == (4, 13) and "`object`" in d.hint


def test_parallel_selected_must_name_children():
    d = only(
        """
        root:
          parallel:
            policy: success_on_selected
            selected: [a, c]
            children: [{always_success: {name: a}}, {always_success: {name: b}}]
        """,
        "params",
    )
    assert (d.mark.line, d.mark.column) == (4, 19)


def test_skill_constructor_errors_are_reported_at_the_node(write):
    write(
        "boom_mod.py",
        """
        from executive.registry import skill
        from executive.skill import Skill
        @skill("t_ctor_boom")
        class Boom(Skill):
            '''Fails to construct.'''
            def __init__(self, name, params=None, keys=None):
                raise ValueError("no camera configured")
            def update(self):
                return None
        """,
    )
    spec = load_tree(write("t.yaml", "imports: [boom_mod]\nroot:\n  t_ctor_boom: {}\n"))
    with pytest.raises(TreeError) as info:
        build_tree(spec)
    (d,) = info.value.diagnostics
    assert d.code == "build" and d.mark.line == 3 and "no camera configured" in d.message


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(TreeError) as info:
        load_tree(tmp_path / "nope.yaml")
    assert info.value.diagnostics[0].message == "file not found"
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"name: caf\xe9\nroot: {always_success: {}}\n")
    with pytest.raises(TreeError) as info:
        load_tree(bad)
    d = info.value.diagnostics[0]
    assert (d.mark.line, d.mark.column) == (1, 10) and "UTF-8" in d.message


def test_subtree_inputs_are_available_standalone_but_must_be_written_by_the_includer(write):
    sub = write("sub.yaml", "name: sub\ninputs: [target]\nroot: {t_read: {inp: target}}\n")
    assert load_tree(sub).inputs == ["/target"]
    good = write(
        "good.yaml",
        "root:\n  sequence:\n    children:\n      - t_write: {out: /x}\n"
        "      - include: {file: sub.yaml, remap: {target: /x}}\n",
    )
    assert build_tree(load_tree(good)).root.children[1].keys == {"inp": "/x"}
    bad = write(
        "bad.yaml",
        "root:\n  sequence:\n    children:\n      - include: {file: sub.yaml, remap: {target: /x}}\n"
        "      - t_write: {out: /x}\n",
    )
    with pytest.raises(TreeError) as info:
        load_tree(bad)
    (d,) = info.value.diagnostics
    assert d.code == "dataflow" and d.mark.file.endswith("sub.yaml") and d.mark.line == 3


# --- the messages and the type rules, exactly ---------------------------------------------------------------


def test_a_missing_read_names_the_reader_and_says_why():
    d = only("root: {t_read: {}}\n", "dataflow")
    assert (
        d.message == "skill `t_read` reads `/t/value` (port `inp`), but nothing that can run before it writes that key"
    )
    assert d.hint == (
        "no node in the tree writes it: add one that does earlier, or point the port at another key "
        "(a subtree file that expects its includer to write the key declares it under `inputs:`)"
    )
    # a node that is not a skill is named by its kind
    d = only("root: {for_each: {source: /items, target: /t/value, child: {t_read: {}}}}\n", "dataflow")
    assert d.message.startswith("`for_each` reads `/items` (port `source`)")


def test_a_missing_read_points_at_the_late_writer_or_a_key_of_nearly_the_same_name():
    d = only("root: {sequence: {children: [{t_read: {}}, {t_write: {}}]}}\n", "dataflow")
    assert d.hint == (
        "`t_write` (bad.yaml:1:45) writes it, but cannot run before this node; move the writer earlier "
        "(loops such as retry do not count for the first pass)"
    )
    d = only("root: {sequence: {children: [{t_write: {}}, {t_read: {inp: /t/valeu}}]}}\n", "dataflow")
    assert d.hint == "did you mean `/t/value`?"


def test_a_type_clash_is_reported_at_the_port_that_disagrees_with_the_writer():
    # the reader comes first in the file, yet the writer's type is the reference: the clash is the reader's
    ds = diags("root: {sequence: {children: [{t_list_reader: {}}, {t_write: {}}, {t_read: {}}]}}\n")
    (d,) = [d for d in ds if d.code == "types"]
    assert d.mark.column == 31
    assert d.message == (
        "`/t/value` is read as `list` by `t_list_reader` (port `inp`), "
        "but written as `int` by `t_write` (bad.yaml:1:52)"
    )
    assert d.hint == "point one of the ports at another key, or make the port types agree"
    # a compatible reader before the clashing one does not hide it
    ds = diags("root: {sequence: {children: [{t_write: {}}, {t_read: {}}, {t_list_reader: {}}]}}\n")
    assert [(d.code, d.mark.column) for d in ds] == [("types", 60)]
    # nor does an untyped key before it (set_blackboard writes whatever its value is)
    ds = diags(
        "root: {sequence: {children: [{set_blackboard: {key: /x, value: 1}}, {t_write: {}}, {t_list_reader: {}}]}}\n"
    )
    assert [(d.code, d.mark.column) for d in ds] == [("types", 85)]


def test_type_names_in_messages():
    import typing

    from executive.validation import _type_name

    assert _type_name(int) == "int" and _type_name("ObjectInfo") == "ObjectInfo"
    assert _type_name(list[int]) == "list[int]"
    assert _type_name(typing.List[int]) == "List[int]"  # noqa: UP006 - the typing alias, as old code declares it
    assert _type_name(3) == "3"  # anything without a name: its text


class _Base:
    pass


class _Derived(_Base):
    pass


class _Other:
    pass


@pytest.mark.parametrize(
    ("a", "b", "compatible"),
    [
        # anything matches an undeclared type, Any or object
        (None, int, True),
        (int, None, True),
        (None, "ObjectInfo", True),
        (object, "ObjectInfo", True),
        (typing.Any, dict, True),
        # names (forward references) compare by their last part
        ("ObjectInfo", "skills.perception.objects.ObjectInfo", True),
        ("skills.perception.objects.ObjectInfo", "ObjectInfo", True),
        ("x.ObjectInfo", "x.Other", False),
        ("_Base", _Base, True),
        # int and float mix; otherwise a subclass either way
        (int, float, True),
        (float, int, True),
        (str, int, False),
        (int, str, False),
        (bool, int, True),
        (int, bool, True),
        (_Derived, _Base, True),
        (_Base, _Derived, True),
        (_Base, _Other, False),
        # unions: any member
        (int | None, float, True),
        (float, int | None, True),
        (typing.Optional[str], str, True),  # noqa: UP045 - the typing spelling too
        (str | None, int, False),
        (dict, list | dict, True),
        # generics: the origin, then the arguments when both sides give them
        (list[int], list[float], True),
        (list[int], list[str], False),
        (list[int], list, True),
        (list, list[str], True),
        (dict, dict, True),
        (dict[str, int], dict[str, str], False),
        (tuple[int, ...], tuple[int, int], True),
        (tuple[int, ...], tuple[str, int], False),
        (list[int], dict[str, int], False),
        # what is not a class compares equal or not at all
        (typing.Literal["a"], typing.Literal["a"], True),
        (typing.Literal["a"], typing.Literal["b"], False),
    ],
)
def test_types_compatible(a, b, compatible):
    from executive.validation import types_compatible

    assert types_compatible(a, b) is compatible
