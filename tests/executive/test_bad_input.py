"""Bad input to the executive: odd files, odd YAML, includes that leave the tree's folder, imports that print.

Every problem is a diagnostic with file, line and column (never a traceback), reading never blocks or grows
without bound, includes stay inside the tree's folder, the installed trees and the search path, and
`validate --json` prints one JSON document whatever the tree's imports write.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

from executive.cli import main
from executive.errors import Diagnostic, TreeError
from executive.loader import MAX_TREE_NODES, installed_trees, load_tree, load_tree_text
from executive.source import MAX_DEPTH, MAX_FILE_BYTES, MAX_VALUES, parse_yaml, read_source

OK_TREE = "root: {always_success: {}}\n"


def diagnostics_of(path: Path, **options) -> list[Diagnostic]:
    with pytest.raises(TreeError) as info:
        load_tree(path, **options)
    return info.value.diagnostics


def parsed(text: str) -> tuple[object, list[Diagnostic]]:
    diags: list[Diagnostic] = []
    return parse_yaml(text, "t.yaml", diags), diags


# --- reading files -------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, says",
    [
        (lambda p: p.mkdir(), "a directory"),
        (lambda p: os.mkfifo(p), "a FIFO"),
        (lambda p: p.symlink_to("/dev/zero"), "a character device"),
        (lambda p: (p.symlink_to(p.with_name("b.yaml")), p.with_name("b.yaml").symlink_to(p.name)), "symlink loop"),
        (lambda p: p.symlink_to("nowhere.yaml"), "file not found"),
        (lambda p: p.write_bytes(b"a: 1\n" * (MAX_FILE_BYTES // 5 + 1)), "at most"),
    ],
    ids=["directory", "fifo", "dev-zero", "symlink-loop", "dangling", "too-big"],
)
def test_only_regular_files_within_the_size_limit_are_read(tmp_path, make, says):
    path = tmp_path / "a.yaml"
    make(path)
    started = time.perf_counter()
    diags: list[Diagnostic] = []
    assert read_source(str(path), diags) is None
    assert time.perf_counter() - started < 2.0  # a FIFO never blocks, /dev/zero is never read
    assert len(diags) == 1 and diags[0].code == "file" and says in diags[0].message, diags


def test_odd_paths_are_diagnostics_not_exceptions(tmp_path):
    (tmp_path / "plain.yaml").write_text(OK_TREE)
    cases = {
        tmp_path / ("n" * 300 + ".yaml"): "too long",
        tmp_path / "plain.yaml" / "inner.yaml": "not a folder",
        tmp_path / "nul\x00.yaml": "NUL",
    }
    for path, says in cases.items():
        diags = diagnostics_of(path)
        assert len(diags) == 1 and diags[0].code == "file" and says in diags[0].message, (path, diags)


def test_non_utf8_bytes_are_reported_at_their_line_and_column(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_bytes(b"root:\n  sequence: {name: \xc3\xa9\xff}\n")  # an e-acute, then a byte UTF-8 never has
    (d,) = diagnostics_of(path)
    assert (d.mark.line, d.mark.column) == (2, 21) and "0xff" in d.message and d.code == "file"
    path.write_bytes(OK_TREE.encode("utf-16"))
    (d,) = diagnostics_of(path)
    assert "UTF-16" in d.message


# --- YAML --------------------------------------------------------------------------------------------------------


def test_control_characters_are_located():
    _, diags = parsed("root:\n  x: ab\x07c\n")
    assert [(d.mark.line, d.mark.column) for d in diags] == [(2, 8)] and "#x0007" in diags[0].message


def test_deep_nesting_stops_at_the_depth_limit_with_its_line():
    for opener, closer in (("[", "]"), ("{a: ", "}")):
        text = "name: x\nroot: " + opener * 100_000 + "1" + closer * 100_000 + "\n"
        _, diags = parsed(text)
        # libyaml's own flow-depth bound (1000) may speak first: either way one located error, no recursion
        assert len(diags) == 1 and ("deeper than" in diags[0].message or "nesting depth" in diags[0].message)
        assert diags[0].mark.line == 2
    block = "root:\n" + "".join("  " * i + "- \n" for i in range(1, 400))
    _, diags = parsed(block)
    assert len(diags) == 1 and f"deeper than {MAX_DEPTH}" in diags[0].message and diags[0].mark.line == MAX_DEPTH + 1
    y, diags = parsed("root: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1) + "\n")  # the root mapping is one level
    assert y is not None and not diags


def test_an_alias_bomb_is_bounded_and_located():
    bomb = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    bomb += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 12)]
    started = time.perf_counter()
    y, diags = parsed("\n".join(bomb) + "\n")
    assert time.perf_counter() - started < 2.0
    assert y is None and len(diags) == 1 and f"more than {MAX_VALUES}" in diags[0].message
    assert diags[0].mark.line in range(5, 8)  # the first alias that passes the bound (9**5 > 50,000)


@pytest.mark.parametrize(
    "text, line, column, says",
    [
        ("a: 1\nb: 2\na: 3\n", 3, 1, "duplicate key `a` (first at line 1)"),
        ("a: &r [1, *r]\n", 1, 11, "recursive alias"),
        ("a: *nowhere\n", 1, 4, "undefined alias `*nowhere`"),
        ("a: !!bool maybe\n", 1, 4, "cannot read `maybe` as bool"),
        ("a: !!int twelve\n", 1, 4, "cannot read `twelve` as int"),
        ("a: !!timestamp tomorrow\n", 1, 4, "tag"),
        ("a: !!python/object/apply:os.system ['true']\n", 1, 4, "tag"),
        ("a: !!set {x, y}\n", 1, 4, "tag"),
        ("a: !!binary aGVsbG8=\n", 1, 4, "binary"),
        ("a: " + "9" * 5000 + "\n", 1, 4, "4300 digits"),
        ("a: 1\n---\nb: 2\n", 2, 1, "second YAML document"),
        ("? [1, 2]\n: x\n", 1, 3, "plain name"),
        ("yes: 1\n", 1, 1, "not a name"),
        ("a: {<<: 1}\n", 1, 9, "merges only mappings"),
    ],
)
def test_yaml_faults_are_located(text, line, column, says):
    _, diags = parsed(text)
    assert diags and (diags[0].mark.line, diags[0].mark.column) == (line, column) and says in diags[0].message, diags


def test_plain_values_read_as_pyyaml_reads_them():
    y, diags = parsed("a: [1, 1.5, yes, ~, '1', 2020-01-01, 0x1f, =, 1.0e+400]\nb: &m {x: 1}\nc: {<<: *m, y: 2}\n")
    assert not diags
    assert y.plain() == {
        "a": [1, 1.5, True, None, "1", "2020-01-01", 31, "=", float("inf")],
        "b": {"x": 1},
        "c": {"x": 1, "y": 2},
    }


def test_a_file_of_errors_stops_after_a_hundred():
    _, diags = parsed("a: 1\n" * 5000)
    assert 100 <= len(diags) <= 102 and "stopped here" in diags[-1].message


# --- includes ------------------------------------------------------------------------------------------------------


@pytest.fixture
def team(tmp_path):
    """A team's folder beside a folder holding a secret that no include may quote."""
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "secret.env").write_text("TOKEN=hunter2-secret\nroot: hunter2-secret\n")
    (tmp_path / "outside" / "sub.yaml").write_text("name: sub\nroot: {always_success: {}}\n")
    folder = tmp_path / "team"
    (folder / "subtrees").mkdir(parents=True)
    (folder / "subtrees" / "ok.yaml").write_text("name: ok\nroot: {include: {file: ../leaf.yaml}}\n")
    (folder / "leaf.yaml").write_text("name: leaf\nroot: {always_success: {}}\n")
    return folder


def include_tree(folder: Path, target: str) -> Path:
    path = folder / "main.yaml"
    path.write_text(f"root:\n  sequence:\n    children:\n      - include: {{file: {json.dumps(target)}}}\n")
    return path


@pytest.mark.parametrize("target", ["../outside/secret.env", "@abs", "/etc/passwd", "../../../../../../etc/passwd"])
def test_includes_cannot_leave_the_trees_folder(team, target, capsys):
    if target == "@abs":
        target = str(team.parent / "outside" / "secret.env")
    path = include_tree(team, target)
    (d,) = diagnostics_of(path)
    assert d.code == "include" and "outside the tree's folder" in d.message and (d.mark.line, d.mark.column) == (4, 25)
    assert main(["validate", str(path)]) == 2
    out = capsys.readouterr()
    assert "hunter2" not in out.out + out.err and "root:" not in out.err.replace("      - include", "")


def test_an_include_may_climb_inside_the_trees_folder_and_through_the_search_path(team, monkeypatch):
    spec = load_tree(include_tree(team, "subtrees/ok.yaml"))  # subtrees/ok.yaml includes ../leaf.yaml
    assert [n.name for n in spec.nodes()][-1] == "leaf"
    path = include_tree(team, "../outside/sub.yaml")
    assert diagnostics_of(path)[0].code == "include"
    assert load_tree(path, search_path=[team.parent / "outside"]).nodes()[-1].name == "sub"
    monkeypatch.setenv("DISHWASHER_TREE_PATH", str(team.parent / "outside"))
    assert load_tree(path).nodes()[-1].name == "sub"
    assert load_tree(include_tree(team, "sub.yaml")).nodes()[-1].name == "sub"  # looked for in the search path


def test_installed_subtrees_are_includable_from_anywhere(tmp_path, monkeypatch):
    assert installed_trees() is not None and (installed_trees() / "subtrees" / "pick.yaml").is_file()
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "mine.yaml"
    path.write_text(
        "imports: [skills]\nroot:\n  sequence:\n    children:\n"
        "      - set_blackboard: {key: /task/target, value: {class: dish}}\n"
        "      - include: {file: 'dishwasher:subtrees/pick.yaml', remap: {target: /task/target}}\n"
    )
    from executive.cli.common import load_all_skills

    load_all_skills()
    spec = load_tree(path)
    assert any(n.include.endswith("pick.yaml") for n in spec.nodes())
    assert load_tree("dishwasher:dishwasher_challenge.yaml").name == "dishwasher_challenge"
    (d,) = diagnostics_of(include_tree(tmp_path, "dishwasher:../../../etc/passwd"))
    assert "outside" in d.message


@pytest.mark.parametrize(
    "target, says",
    [
        ("main.yaml", "include cycle"),
        ("subtrees", "a directory"),
        ("fifo.yaml", "a FIFO"),
        ("loop.yaml", "symlink loop"),
        ("x" * 300 + ".yaml", "too long"),
        ("a\x00b.yaml", "NUL"),
        ("", "empty"),
        ("nope.yaml", "not found"),
    ],
)
def test_odd_include_targets_are_located(team, target, says):
    os.mkfifo(team / "fifo.yaml")
    (team / "loop.yaml").symlink_to("loop2.yaml")
    (team / "loop2.yaml").symlink_to("loop.yaml")
    (d,) = diagnostics_of(include_tree(team, target))
    assert d.code == "include" and says in d.message and d.mark.line == 4, d


def test_a_tree_that_expands_past_the_node_limit_stops(team):
    (team / "wide.yaml").write_text(
        "name: wide\nroot:\n  sequence:\n    children:\n" + "      - always_success: {}\n" * 60
    )
    many = "\n".join(["      - include: {file: wide.yaml}"] * (MAX_TREE_NODES // 60 + 2))
    path = team / "main.yaml"
    path.write_text("root:\n  sequence:\n    children:\n" + many + "\n")
    started = time.perf_counter()
    diags = diagnostics_of(path)
    assert time.perf_counter() - started < 10
    assert any(f"more than {MAX_TREE_NODES} nodes" in d.message for d in diags)


# --- imports --------------------------------------------------------------------------------------------------------


SKILL_MODULE = (
    "print('imported, and printing')\n"
    "import os\nos.write(1, b'written to fd 1\\n')\n"
    "from executive.registry import skill\nfrom executive.skill import Skill\n"
    "@skill('t_beside_the_tree')\nclass T(Skill):\n    '''A skill from beside the tree.'''\n"
    "    def update(self):\n        from py_trees.common import Status\n        return Status.SUCCESS\n"
)


def test_imports_of_modules_beside_the_tree_are_marked_local_and_can_be_refused(tmp_path, monkeypatch, capfd):
    (tmp_path / "team_beside_mod.py").write_text(SKILL_MODULE)
    path = tmp_path / "t.yaml"
    path.write_text("imports: [team_beside_mod]\nroot: {t_beside_the_tree: {}}\n")
    d, unknown = diagnostics_of(path, local_imports=False)  # and its skill is then unknown
    assert (
        unknown.code == "unknown"
        and d.code == "import"
        and "local imports are off" in d.message
        and (d.mark.line, d.mark.column) == (1, 11)
    )
    monkeypatch.setenv("DISHWASHER_NO_LOCAL_IMPORTS", "1")
    assert "local imports are off" in diagnostics_of(path)[0].message
    monkeypatch.delenv("DISHWASHER_NO_LOCAL_IMPORTS")
    assert main(["validate", "--no-local-imports", str(path)]) == 2
    capfd.readouterr()
    spec = load_tree(path)
    assert spec.local_imports == ["team_beside_mod"] and spec.imports == ["team_beside_mod"]
    assert main(["validate", str(path)]) == 0
    err = capfd.readouterr().err
    assert "from beside the tree file" in err and "run python code" in err


def test_validate_json_is_one_json_document_whatever_the_imports_print(tmp_path, capfd):
    (tmp_path / "team_printing_mod.py").write_text(SKILL_MODULE.replace("t_beside_the_tree", "t_printing"))
    path = tmp_path / "t.yaml"
    path.write_text("imports: [team_printing_mod, this]\nroot: {t_printing: {}}\n")
    assert main(["validate", "--json", str(path)]) == 2
    out, err = capfd.readouterr()
    doc = json.loads(out)  # stdout holds the JSON and nothing else
    (d,) = doc["files"][str(path)]
    assert "`this` registers no skills" in d["message"] and (d["line"], d["column"]) == (1, 30)
    assert doc["local_imports"] == {} and "imported, and printing" in err and "written to fd 1" in err


@pytest.mark.parametrize(
    "imports, says",
    [
        ("[os]", "registers no skills"),
        ("[json.__main__]", "entry point"),
        ("['a..b']", "module names"),
        ("[" + "x" * 300 + "]", "module names"),
        ("{a: b}", "module names"),
        ("[no_such_module_anywhere_xyz]", "no module of that name"),
    ],
)
def test_odd_imports_are_located_errors(imports, says):
    with pytest.raises(TreeError) as info:
        load_tree_text(f"imports: {imports}\n{OK_TREE}", file="t.yaml")
    (d,) = info.value.diagnostics
    assert says in d.message and d.mark.line == 1 and d.mark.column >= 10, d


# --- the command line ----------------------------------------------------------------------------------------------


def test_skills_json_is_json_and_a_pipe_gets_plain_blocks(capsys):
    assert main(["skills", "--json"]) == 0
    names = [s["name"] for s in json.loads(capsys.readouterr().out)["skills"]]
    assert "always_success" in names and names == sorted(names)
    assert main(["skills"]) == 0  # captured: not a terminal
    out = capsys.readouterr().out
    assert "┃" not in out and "│" not in out and "\nalways_success  (executive.builtins)\n" in out
    assert "Return SUCCESS at once" in out


def test_the_human_output_never_opens_what_is_not_a_regular_file(tmp_path, capsys):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    started = time.perf_counter()
    assert main(["validate", str(fifo), str(tmp_path)]) == 2
    assert time.perf_counter() - started < 5  # printing the diagnostics' source lines opens no FIFO
    err = capsys.readouterr().err
    assert f"{fifo}:1:1: error[file]: this is a FIFO (named pipe), not a file" in err and "a directory" in err
