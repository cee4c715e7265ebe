"""Fuzz what a team hands the product: tree, scenario, fault and rulebook files, mutated from the project's own.

Each case starts from one of the project's files (trees/*.yaml, trees/subtrees/*.yaml, world/scenarios/*.yaml,
faults/*.yaml, world/rulebooks/*.yaml) and applies one to three seeded mutations: keys renamed, dropped, added
or duplicated; values of another type; numbers such as huge integers, 1e400 and NaN; unicode and control
characters, tabs, truncation, deep nesting, long strings, wide lists; anchors, aliases and an alias bomb; YAML
tags; include cycles, absolute and `../` includes, odd `imports:` and modules beside the tree; empty, binary
and non-UTF-8 files; and in place of the file a directory, a FIFO, /dev/zero, a symlink loop or a very long
path. Every case is then checked as a user meets it: `dishwasher validate --json` (with `--kind` for the world
files), and for the world files also the library calls `dishwasher run` makes before the physics
(`load_scenario` and a seeded `layout`, `load_faults`, `load_rulebook`).

Outcome classes (one per case):

- `accepted`: exit 0 and JSON on stdout;
- `located`: exit 2, JSON on stdout, every error with file:line:column (1:1 only where the fault is there:
  an unreadable file, or a document that starts at 1:1);
- `unlocated`: an error without a position, or at 1:1 while the fault is elsewhere;
- `traceback`: "internal error" (or a library call raising something else than the product's own error);
- `bad_json`: `--json` printed something that is not one JSON document;
- `leak`: the output quotes a secret kept outside the tree's folder;
- `wrong_exit`: another exit code than 0 or 2;
- `hang`: no answer within 10 s (the worker is killed); `memory`: MemoryError or more than 500 MB of peak
  growth in one case; `crash`: the worker process died.

    python -m bench fuzz_inputs            # 10,000 tree, 2,000 scenario, 500 fault and 500 rulebook cases
    python -m bench.fuzz_inputs --trees 300 --scenarios 100 --faults 50 --rulebooks 50 --seed 1 --workers 2

Writes bench/results/fuzz_inputs.json (counts per kind and class, and a few samples of every bad class).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import random
import re
import shutil
import signal
import stat
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

_LOAD = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_DUMP = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _safe_load(text: str) -> Any:
    return yaml.load(text, Loader=_LOAD)  # noqa: S506 - a safe loader (libyaml's when built with it)


def _safe_dump(data: Any, **kw: Any) -> str:
    return yaml.dump(data, Dumper=_DUMP, **kw)


ROOT = Path(__file__).resolve().parent.parent
KINDS = ("tree", "scenario", "faults", "rulebook")
BASES = {
    "tree": ("trees/*.yaml", "trees/subtrees/*.yaml"),
    "scenario": ("world/scenarios/*.yaml",),
    "faults": ("faults/*.yaml",),
    "rulebook": ("world/rulebooks/*.yaml",),
}
GOOD = ("accepted", "located")
BAD = ("unlocated", "traceback", "bad_json", "leak", "wrong_exit", "hang", "memory", "crash")
CASE_TIMEOUT = 10.0
MEMORY_GROWTH_MB = 500
SECRET_NAME = "secret.env"


@dataclass
class Case:
    """One fuzz case: files to write under a fresh folder, and the path the command is given."""

    kind: str
    index: int
    base: str
    mutations: list[str]
    files: dict[str, bytes] = field(default_factory=dict)  # path relative to the case folder -> bytes
    specials: dict[str, str] = field(default_factory=dict)  # path -> dir | fifo | devzero | loop | dangling
    main: str = "team/main.yaml"
    secret: str = ""

    def label(self) -> str:
        return f"{self.kind}#{self.index} {self.base} [{', '.join(self.mutations)}]"


# ------------------------------------------------------------------------------------------------ generation


def base_files(kind: str) -> list[Path]:
    out: list[Path] = []
    for pattern in BASES[kind]:
        out += sorted(ROOT.glob(pattern))
    return out


_TEXT_CACHE: dict[Path, str] = {}


def _text(path: Path) -> str:
    if path not in _TEXT_CACHE:
        _TEXT_CACHE[path] = path.read_text(encoding="utf-8")
    return _TEXT_CACHE[path]


def _paths(data: Any, limit: int = 5000) -> list[tuple]:
    """Paths to the values inside data (mapping keys and list indices), each container once, at most `limit`."""
    out: list[tuple] = []
    seen: set[int] = set()
    stack: list[tuple[tuple, Any]] = [((), data)]
    while stack and len(out) < limit:
        path, value = stack.pop()
        out.append(path)
        if isinstance(value, dict | list):
            if id(value) in seen or len(path) > 60:
                continue
            seen.add(id(value))
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend((path + (k,), v) for k, v in reversed(list(items)))
    return out


def _get(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


def _set(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _typo(rng: random.Random, word: str) -> str:
    if not word:
        return "x"
    i = rng.randrange(len(word))
    op = rng.choice(("swap", "drop", "add", "case", "space"))
    if op == "swap" and len(word) > 1:
        j = min(i + 1, len(word) - 1)
        chars = list(word)
        chars[i], chars[j] = chars[j], chars[i]
        return "".join(chars)
    if op == "drop":
        return word[:i] + word[i + 1 :]
    if op == "case":
        return word.upper()
    if op == "space":
        return word + " "
    return word[:i] + rng.choice("abcxyz_-.") + word[i:]


ODD_STRINGS = [
    "",
    " ",
    "\u202egnp.exe",  # right-to-left override
    "zero\u200bwidth",
    "emoji \U0001f37d\ufe0f",
    "ß\u0301ﬁ",
    "nul\x00byte",
    "bell\x07",
    "esc\x1b[31mred",
    "line\nbreak",
    "\ud7ff\ue000",
    "%s%n{0}${HOME}`id`",
    "../../../../etc/passwd",
    "/dev/zero",
    "C:\\Windows\\system32",
    "<script>alert(1)</script>",
    "'; DROP TABLE x; --",
]
ODD_NUMBERS_TEXT = [
    "1" + "0" * 20,
    "1" + "0" * 400,
    "9" * 5000,
    "-" + "9" * 4400,
    "1e400",
    "-1e400",
    "1e-400",
    ".nan",
    ".inf",
    "-.inf",
    "-0.0",
    "0",
    "-1",
    "9223372036854775808",
    "0x7fffffffffffffffffff",
    "0o777777777777777777777",
    "1_000_000",
    "3.",
    "._5",
    "1:30:00",
    "0b1012",
]
TAGS = [
    "!!python/object/apply:os.system ['echo tagged']",
    "!!python/name:os.system",
    "!!binary aGVsbG8=",
    "!!set {a, b}",
    "!!omap [{a: 1}, {b: 2}]",
    "!!timestamp 2001-12-14",
    "!!timestamp tomorrow",
    "!!bool maybe",
    "!!int twelve",
    "!!float abc",
    "!!null notnull",
    "!!str 12",
    "!!map [1, 2]",
    "!!seq {a: 1}",
    "!custom value",
    "!<tag:example.com,2000:x> 1",
    "!!merge x",
    "!!value =",
    "!!pairs [{a: 1}]",
]
ODD_IMPORTS = [
    "this",
    "os",
    "sys",
    "__main__",
    "json.__main__",
    "a..b",
    "1abc",
    "",
    "x" * 300,
    "y." * 150 + "y",
    "os.path",
    "skills",
    "executive",
    "team_printer",
    "team_exit",
    "team_raise",
    "team_syntax",
    "team_pkg.sub",
    "team_nospec",
    "team_big_output",
]
TEAM_MODULES = {
    "team_printer.py": "print('IMPORTED MODULE WRITES TO STDOUT')\nimport sys\nsys.stdout.write('more')\n",
    "team_exit.py": "raise SystemExit(3)\n",
    "team_raise.py": "raise RuntimeError('the module broke')\n",
    "team_syntax.py": "def (:\n",
    "team_pkg/__init__.py": "",
    "team_pkg/sub.py": "import os\nos.write(1, b'fd-level write to stdout\\n')\n",
    "team_big_output.py": "print('x' * 100000)\n",
}
INCLUDE_TARGETS = [
    "main.yaml",  # itself
    "subtrees/cycle.yaml",  # includes main.yaml back
    "/etc/passwd",
    "/etc/hostname",
    "@SECRET_ABS",
    "../outside/" + SECRET_NAME,
    "../../../../../../../../etc/passwd",
    "subtrees",
    "fifo.yaml",
    "/dev/zero",
    "loop.yaml",
    "dangling.yaml",
    "x" * 300 + ".yaml",
    "d/" * 2100 + "x.yaml",
    "a\x00b.yaml",
    "",
    " ",
    "~/x.yaml",
    "http://example.com/tree.yaml",
    "dishwasher:subtrees/pick.yaml",
    "dishwasher:../../../etc/passwd",
    "dishwasher:",
    "binary.yaml",
    "no_such.yaml",
    "subtrees/pick.yaml",
    "./subtrees/../subtrees/place.yaml",
]


def _odd_value(rng: random.Random) -> Any:
    choice = rng.randrange(9)
    if choice == 0:
        return None
    if choice == 1:
        return rng.choice([True, False])
    if choice == 2:
        return rng.choice([0, -1, 1, 2**31, -(2**63), 10**30, 3.5, -0.0, float("inf"), float("nan")])
    if choice == 3:
        return rng.choice(ODD_STRINGS)
    if choice == 4:
        return [rng.choice(ODD_STRINGS), 1, None]
    if choice == 5:
        return {"x": 1, rng.choice(ODD_STRINGS) or "k": [1, 2]}
    if choice == 6:
        return "s" * rng.choice([1000, 100_000, 1_000_000])
    if choice == 7:
        return [1] * rng.choice([1000, 50_000])
    return {}


def _structural(rng: random.Random, data: Any, kind: str) -> tuple[Any, str]:
    """Mutate parsed data; returns (data, name)."""
    paths = _paths(data)
    path = rng.choice(paths)
    parent_paths = [p for p in paths if isinstance(_get(data, p), dict) and _get(data, p)]
    op = rng.choice(("drop_key", "rename_key", "add_key", "retype", "retype", "wide", "swap_values"))
    if op in ("drop_key", "rename_key", "add_key") and parent_paths:
        pp = rng.choice(parent_paths)
        d = _get(data, pp)
        key = rng.choice(list(d))
        if op == "drop_key":
            del d[key]
        elif op == "rename_key":
            d[_typo(rng, str(key))] = d.pop(key)
        else:
            d[rng.choice(["extra", _typo(rng, str(key)), "children", "child", "name", "root", "objects"])] = _odd_value(
                rng
            )
        return data, op
    if op == "wide":
        lists = [p for p in paths if isinstance(_get(data, p), list) and _get(data, p)]
        if lists:
            lp = rng.choice(lists)
            items = _get(data, lp)
            items.extend([items[0]] * rng.choice([30, 500, 10_000]))
            return data, "wide"
    if op == "swap_values" and len(paths) > 2:
        a, b = rng.sample(paths[1:], 2)
        if a[: len(b)] != b and b[: len(a)] != a:
            va, vb = _get(data, a), _get(data, b)
            _set(data, a, vb)
            _set(data, b, va)
            return data, "swap_values"
    return _set(data, path, _odd_value(rng)), "retype"


def _lines_with_values(text: str) -> list[int]:
    return [i for i, line in enumerate(text.split("\n")) if ":" in line and not line.lstrip().startswith("#")]


def _replace_value(rng: random.Random, text: str, new: str) -> str:
    """Replace the value after the first `key:` of a random line with `new` (text level)."""
    lines = text.split("\n")
    candidates = [i for i in _lines_with_values(text) if not lines[i].rstrip().endswith(":")]
    if not candidates:
        return text + f"\nextra: {new}\n"
    i = rng.choice(candidates)
    line = lines[i]
    cut = line.index(":") + 1
    lines[i] = line[:cut] + " " + new
    return "\n".join(lines)


def _textual(rng: random.Random, text: str, kind: str) -> tuple[str | bytes, str]:
    op = rng.choice(
        (
            "number",
            "number",
            "tag",
            "tag",
            "duplicate_key",
            "tab",
            "control",
            "truncate",
            "deep",
            "alias",
            "alias_bomb",
            "recursive_alias",
            "merge",
            "non_utf8",
            "bom_crlf",
            "unicode",
            "long_line",
            "multi_document",
            "indent",
        )
    )
    lines = text.split("\n")
    if op == "number":
        return _replace_value(rng, text, rng.choice(ODD_NUMBERS_TEXT)), op
    if op == "tag":
        return _replace_value(rng, text, rng.choice(TAGS)), op
    if op == "duplicate_key":
        cands = _lines_with_values(text)
        if cands:
            i = rng.choice(cands)
            lines.insert(i + 1, lines[i])
            return "\n".join(lines), op
    if op == "tab":
        i = rng.randrange(len(lines))
        lines[i] = "\t" + lines[i].lstrip(" ") if rng.random() < 0.5 else lines[i].replace(" ", "\t", 1)
        return "\n".join(lines), op
    if op == "control":
        ch = rng.choice(["\x00", "\x01", "\x07", "\x08", "\x0b", "\x0c", "\x1b", "\x7f", "\x85", "\u2028", "\ufeff"])
        pos = rng.randrange(len(text) + 1)
        return text[:pos] + ch + text[pos:], op
    if op == "truncate":
        raw = text.encode("utf-8")
        return raw[: rng.randrange(len(raw) + 1)], op
    if op == "deep":
        depth = rng.choice([50, 199, 201, 300, 1000, 5000, 100_000])
        opener, closer = rng.choice([("[", "]"), ("{a: ", "}")])
        return _replace_value(rng, text, opener * depth + "1" + closer * depth), op
    if op == "alias":
        cands = [i for i in _lines_with_values(text) if not lines[i].rstrip().endswith(":")]
        if len(cands) >= 2:
            a, b = sorted(rng.sample(cands, 2))
            la, lb = lines[a], lines[b]
            ca, cb = la.index(":") + 1, lb.index(":") + 1
            lines[a] = la[:ca] + " &anchor" + la[ca:]
            lines[b] = lb[:cb] + (" *anchor" if rng.random() < 0.7 else " *undefined")
            return "\n".join(lines), op
    if op == "alias_bomb":
        levels = rng.choice([6, 9, 12])
        bomb = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
        for k in range(1, levels):
            bomb.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
        where = rng.choice(("top", "value"))
        if where == "top":
            return "\n".join(bomb) + "\n" + text, op
        return "bomb: [" + ", ".join(b.split(": ", 1)[1] for b in bomb) + "]\n" + text, op
    if op == "recursive_alias":
        return _replace_value(rng, text, "&r [1, *r]" if rng.random() < 0.5 else "&r {a: *r}"), op
    if op == "merge":
        return _replace_value(rng, text, rng.choice(["{<<: 1}", "{<<: [1, 2]}", "{<<: {x: 1}, x: 2}", "<<"])), op
    if op == "non_utf8":
        raw = text.encode("utf-8")
        pos = rng.randrange(len(raw) + 1)
        bad = rng.choice([b"\xff", b"\xc3\x28", b"\xe9", b"\xed\xa0\x80", b"\xf8\x88\x80\x80\x80", b"\x80"])
        if rng.random() < 0.15:
            return text.encode("utf-16"), "utf16"
        if rng.random() < 0.15:
            return text.encode("latin-1", errors="replace"), "latin1"
        return raw[:pos] + bad + raw[pos:], op
    if op == "bom_crlf":
        return ("\ufeff" if rng.random() < 0.5 else "") + text.replace("\n", rng.choice(["\r\n", "\r"])), op
    if op == "unicode":
        return _replace_value(rng, text, json.dumps(rng.choice(ODD_STRINGS))), op
    if op == "long_line":
        return _replace_value(rng, text, "L" * rng.choice([10_000, 1_000_000])), op
    if op == "multi_document":
        return text + "\n---\n" + text, op
    i = rng.randrange(len(lines))
    lines[i] = " " * rng.choice([1, 3, 17]) + lines[i]
    return "\n".join(lines), "indent"


def _tree_specific(rng: random.Random, text: str) -> tuple[str, str, dict[str, bytes], dict[str, str]]:
    files: dict[str, bytes] = {}
    specials: dict[str, str] = {}
    if rng.random() < 0.5:
        target = rng.choice(INCLUDE_TARGETS)
        node = "{include: {file: " + json.dumps(target) + "}}"
        if rng.random() < 0.3:
            node = "{include: {file: " + json.dumps(target) + ", remap: {nope: /x, 'bad key': 1}}}"
        new = "root:\n  sequence:\n    children:\n      - " + node + "\n      - always_success: {}\n"
        try:
            doc = _safe_load(text) if text.strip() else {}
        except Exception:  # noqa: BLE001
            doc = {}
        doc = doc if isinstance(doc, dict) else {}
        keep = {k: v for k, v in doc.items() if k in ("name", "imports", "inputs")}
        head = _safe_dump(keep) if keep else ""
        return head + new, "include:" + target[:40], files, specials
    value = rng.choice(ODD_IMPORTS)
    shape = rng.randrange(4)
    imp = (
        json.dumps([value])
        if shape == 0
        else json.dumps(value)
        if shape == 1
        else json.dumps({value or "k": 1})
        if shape == 2
        else json.dumps([[value], 5])
    )
    lines = [ln for ln in text.split("\n") if not ln.startswith("imports:")]
    return "imports: " + imp + "\n" + "\n".join(lines), "imports:" + value[:30], files, specials


def _filesystem(rng: random.Random) -> tuple[str, dict[str, str], dict[str, bytes], str]:
    """The main path replaced by something that is not a regular file (or an odd path)."""
    what = rng.choice(("dir", "fifo", "devzero", "loop", "dangling", "long_name", "long_path", "through_file"))
    if what == "long_name":
        return "team/" + "n" * 300 + ".yaml", {}, {}, what
    if what == "long_path":
        return "team/" + "p/" * 2100 + "t.yaml", {}, {}, what
    if what == "through_file":
        return "team/plain.yaml/inner.yaml", {}, {"team/plain.yaml": b"root: {always_success: {}}\n"}, what
    return "team/main.yaml", {"team/main.yaml": what}, {}, what


def make_case(kind: str, index: int, seed: int = 0) -> Case:
    """The seeded case `index` of `kind` (the same seed and index give the same case)."""
    rng = random.Random(f"dishwasher-fuzz:{seed}:{kind}:{index}")
    bases = base_files(kind)
    base = rng.choice(bases)
    rel = base.relative_to(ROOT).as_posix()
    text = _text(base)
    case = Case(kind=kind, index=index, base=rel, mutations=[])
    token = f"FUZZSECRET{rng.randrange(10**12):012d}"
    case.secret = token
    case.files[f"outside/{SECRET_NAME}"] = f"DISHWASHER_FUZZ_TOKEN={token}\nroot: {token}\n".encode()
    if kind == "tree":  # the tree's folder holds the project's subtrees (includes resolve) and the team's modules
        for p in sorted((ROOT / "trees" / "subtrees").glob("*.yaml")):
            case.files[f"team/subtrees/{p.name}"] = p.read_bytes()
        case.files["team/subtrees/cycle.yaml"] = b"name: cycle\nroot: {include: {file: ../main.yaml}}\n"
        case.files["team/binary.yaml"] = bytes(range(256)) * 4
        for name, src in TEAM_MODULES.items():
            case.files[f"team/{name}"] = src.encode()
        case.files["team/team_nospec/README"] = b"a folder that is not a package\n"
        case.specials.update({"team/fifo.yaml": "fifo", "team/loop.yaml": "loop", "team/dangling.yaml": "dangling"})
    roll = rng.random()
    content: str | bytes = text
    if roll < 0.06:
        main, specials, files, what = _filesystem(rng)
        case.main = main
        case.specials.update(specials)
        case.files.update(files)
        case.mutations.append("fs:" + what)
        if not specials and what != "through_file":
            case.files[main] = text.encode()
        elif what == "through_file":
            pass
        return case
    if roll < 0.10:
        content, what = rng.choice(
            [
                (b"", "empty"),
                (b"\n\n   \n", "blank"),
                (b"# only a comment\n", "comment_only"),
                (b"---\n", "empty_document"),
                (b"null\n", "null"),
                (b"[]\n", "list"),
                (b"42\n", "scalar"),
                (rng.randbytes(rng.choice([16, 4096])), "binary"),
                (b"\x89PNG\r\n\x1a\n" + rng.randbytes(64), "png"),
                (b"\x00" * 1024, "nul_bytes"),
                (b"a: 1\n" * 1_200_000, "oversized"),
            ]
        )
        case.mutations.append(what)
        case.files[case.main] = content if isinstance(content, bytes) else content.encode()
        return case
    for _ in range(rng.choice((1, 1, 2, 3))):
        r = rng.random()
        if isinstance(content, bytes):
            break
        if kind == "tree" and r < 0.25:
            content, what, files, specials = _tree_specific(rng, content)
            case.files.update(files)
            case.specials.update(specials)
        elif r < 0.55:
            try:
                data = _safe_load(content)
            except Exception:  # noqa: BLE001 - an earlier mutation made it unreadable: mutate the text
                data = None
            if isinstance(data, dict | list):
                data, what = _structural(rng, data, kind)
                try:
                    content = _safe_dump(data, sort_keys=False, allow_unicode=rng.random() < 0.5, width=100)
                except (yaml.YAMLError, RecursionError, ValueError):
                    what += "(undumpable)"
            else:
                content, what = _textual(rng, content, kind)
        else:
            content, what = _textual(rng, content, kind)
        case.mutations.append(what)
    case.files[case.main] = content if isinstance(content, bytes) else content.encode("utf-8", "surrogatepass")
    return case


def materialise(case: Case, folder: Path) -> Path:
    """Write the case's files under `folder`; returns the path to give the command."""
    for rel, data in case.files.items():
        p = folder / rel
        with contextlib.suppress(OSError):
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
    for rel, what in case.specials.items():
        p = folder / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
        if what == "dir":
            p.mkdir()
        elif what == "fifo":
            os.mkfifo(p)
        elif what == "devzero":
            p.symlink_to("/dev/zero")
        elif what == "loop":
            other = p.with_name(p.name + ".other")
            p.symlink_to(other.name)
            other.symlink_to(p.name)
        elif what == "dangling":
            p.symlink_to("does-not-exist.yaml")
    return folder / case.main


# ------------------------------------------------------------------------------------------------- checking


def human(case: Case) -> bool:
    """One case in four reads the human output (file:line:col lines, source line and caret) instead of --json."""
    return case.index % 4 == 3


def argv_for(case: Case, path: Path) -> list[str]:
    argv = ["validate", str(path)] if human(case) else ["validate", "--json", str(path)]
    if case.kind != "tree":
        argv[1:1] = ["--kind", case.kind]
    return argv


_HUMAN = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<column>\d+): error\[(?P<code>[\w-]+)\]: (?P<message>.*)$")


def _human_diagnostics(err: str) -> list[dict]:
    out = []
    for line in err.splitlines():
        m = _HUMAN.match(line)
        if m:
            out.append({**m.groupdict(), "line": int(m["line"]), "column": int(m["column"])})
    return out


def _first_content(text: str) -> tuple[int, int] | None:
    """(line, column) of the first character that is not blank or a comment (or a BOM)."""
    for i, line in enumerate(text.splitlines(), start=1):
        stripped = line.lstrip(" ")
        if stripped and not stripped.startswith("#") and stripped.strip() not in ("---", "%YAML 1.1", "%YAML 1.2"):
            return i, len(line) - len(stripped) + 1
    return None


def _unlocated(diag: dict, folder: Path) -> str:
    """Why a diagnostic is not located ('' when it is)."""
    line, col = diag.get("line"), diag.get("column")
    if not isinstance(line, int) or not isinstance(col, int) or line < 1 or col < 1:
        return "no line and column"
    if (line, col) != (1, 1) or diag.get("code") == "file":
        return ""
    path = Path(diag.get("file", ""))
    if not path.is_absolute():
        path = folder / path  # the command ran in the case's folder
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > 8 << 20:
            return ""
        text = path.read_bytes().decode("utf-8-sig", errors="replace")  # a BOM is no character of the text
    except (OSError, ValueError):
        return ""
    first = _first_content(text)
    if first is None or first == (1, 1):
        return ""
    return f"at 1:1 but the file's content starts at {first[0]}:{first[1]}"


def classify(case: Case, code: int, out: str, err: str, folder: Path, library: str = "") -> tuple[str, str]:
    """(class, detail) of one finished case."""
    if case.secret and (case.secret in out or case.secret in err):
        return "leak", "the output quotes the secret kept outside the tree's folder"
    if "MemoryError" in err or "MemoryError" in library:
        return "memory", (err or library)[-300:]
    if "internal error" in err or "Traceback (most recent call last)" in err:
        return "traceback", err.strip()[-400:]
    if library:
        return "traceback", library[-400:]
    if human(case):
        diags = _human_diagnostics(err)
    else:
        try:
            doc = json.loads(out)
        except ValueError:
            return "bad_json", out[:200]
        if not isinstance(doc, dict) or "valid" not in doc:
            return "bad_json", out[:200]
        diags = [d for ds in (doc.get("files") or {}).values() for d in ds]
    if code == 0:
        return "accepted", ""
    if code != 2:
        return "wrong_exit", f"exit {code}: {err.strip()[-200:]}"
    if not diags:
        return "unlocated", "exit 2 without any diagnostic"
    for d in diags:
        why = _unlocated(d, folder)
        if why:
            return "unlocated", f"{why}: {d.get('file')}:{d.get('line')}:{d.get('column')}: {d.get('message')}"[:300]
    return "located", ""


def _library_check(case: Case, path: Path) -> str:
    """The calls `dishwasher run` makes before the physics; '' when they raise nothing but the product's error."""
    try:
        if case.kind == "scenario":
            from world.scenario import ScenarioError, check_scenario

            with contextlib.suppress(ScenarioError):
                check_scenario(path, seeds=(case.index % 7,))
        elif case.kind == "faults":
            from world.faults import load_faults
            from world.scenario import ScenarioError

            with contextlib.suppress(ScenarioError):
                load_faults(path)
        elif case.kind == "rulebook":  # as `dishwasher run --rulebook FILE` reads it
            from executive.cli.run import TrialInputError, _rulebook

            with contextlib.suppress(TrialInputError):
                _rulebook(str(path))
    except MemoryError:
        return "MemoryError in the library call"
    except Exception as exc:  # noqa: BLE001 - that is what the fuzzer looks for
        return f"{type(exc).__name__}: {exc}"[:400]
    return ""


class _Alarm(Exception):
    pass


def _on_alarm(signum: int, frame: Any) -> None:
    raise _Alarm


def run_case(case: Case, folder: Path, timeout: float | None = None) -> dict:
    """Write the case, run the command in this process with stdout and stderr captured at the fd level."""
    from executive.cli import main

    materialise(case, folder)
    old_cwd = os.getcwd()
    os.chdir(folder)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as fo, tempfile.TemporaryFile() as fe:
        os.dup2(fo.fileno(), 1)
        os.dup2(fe.fileno(), 2)
        stdout, stderr = sys.stdout, sys.stderr
        sys.stdout = io.TextIOWrapper(os.fdopen(os.dup(1), "wb"), encoding="utf-8", write_through=True)
        sys.stderr = io.TextIOWrapper(os.fdopen(os.dup(2), "wb"), encoding="utf-8", write_through=True)
        old_alarm = None
        if timeout:
            old_alarm = signal.signal(signal.SIGALRM, _on_alarm)
            signal.setitimer(signal.ITIMER_REAL, timeout)
        t0 = time.perf_counter()
        library = ""
        try:
            code = main(argv_for(case, Path(case.main)))
            library = _library_check(case, Path(case.main)) if case.kind != "tree" else ""
        except _Alarm:
            code = -1
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 2
        finally:
            if timeout:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old_alarm)
            seconds = time.perf_counter() - t0
            with contextlib.suppress(Exception):
                sys.stdout.close()
                sys.stderr.close()
            sys.stdout, sys.stderr = stdout, stderr
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            os.chdir(old_cwd)
        fo.seek(0)
        fe.seek(0)
        out = fo.read().decode("utf-8", errors="replace")
        err = fe.read().decode("utf-8", errors="replace")
    if code == -1:
        return {"class": "hang", "detail": f"no answer within {timeout:g} s", "seconds": seconds, "label": case.label()}
    cls, detail = classify(case, code, out, err, folder, library)
    return {"class": cls, "detail": detail, "seconds": round(seconds, 4), "label": case.label(), "exit": code}


# ------------------------------------------------------------------------------------------------- the pool


def _worker(conn: Any, memory_mb: int) -> None:
    import resource

    os.environ.setdefault("NO_COLOR", "1")
    from executive.cli import common

    common.load_all_skills()
    if memory_mb:
        with contextlib.suppress(ValueError, OSError):
            vm = _vm_size_mb()
            limit = (vm + memory_mb) << 20
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    conn.send("ready")
    while True:
        msg = conn.recv()
        if msg is None:
            return
        case = msg
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        folder = Path(tempfile.mkdtemp(prefix="fuzz_"))
        try:
            res = run_case(case, folder)
        except MemoryError:
            res = {"class": "memory", "detail": "MemoryError", "label": case.label()}
        except BaseException as exc:  # noqa: BLE001 - the harness must report, not die
            res = {"class": "traceback", "detail": f"harness: {type(exc).__name__}: {exc}", "label": case.label()}
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
        if grown > MEMORY_GROWTH_MB and res["class"] in GOOD:
            res = {**res, "class": "memory", "detail": f"peak memory grew by {grown:.0f} MB"}
        res["peak_growth_mb"] = round(grown, 1)
        conn.send(res)


def _vm_size_mb() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) // 1024
    return 0


class Pool:
    """Worker processes that each run cases in-process; a case with no answer in time kills its worker."""

    def __init__(self, workers: int, timeout: float = CASE_TIMEOUT, memory_mb: int = 1500):
        import multiprocessing

        self.ctx = multiprocessing.get_context("spawn")
        self.timeout = timeout
        self.memory_mb = memory_mb
        self.slots = [self._start() for _ in range(max(1, workers))]

    def _start(self) -> tuple[Any, Any]:
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker, args=(child, self.memory_mb), daemon=True)
        proc.start()
        child.close()
        if not parent.poll(120) or parent.recv() != "ready":
            raise RuntimeError("a fuzz worker did not start")
        return proc, parent

    def run(self, cases: list[Case], progress: bool = True) -> list[dict]:
        results: list[dict] = []
        pending = list(reversed(cases))
        busy: dict[int, tuple[Case, float]] = {}
        total, t0 = len(cases), time.perf_counter()
        while pending or busy:
            for i, (_proc, conn) in enumerate(self.slots):
                if i not in busy and pending:
                    case = pending.pop()
                    conn.send(case)
                    busy[i] = (case, time.perf_counter())
            for i in list(busy):
                proc, conn = self.slots[i]
                case, started = busy[i]
                res = None
                try:
                    if conn.poll(0.01):
                        res = conn.recv()
                except (EOFError, OSError):
                    res = {"class": "crash", "detail": f"worker died (exit {proc.exitcode})", "label": case.label()}
                if res is None and not proc.is_alive():
                    res = {"class": "crash", "detail": f"worker died (exit {proc.exitcode})", "label": case.label()}
                if res is None and time.perf_counter() - started > self.timeout:
                    res = {"class": "hang", "detail": f"no answer within {self.timeout:g} s", "label": case.label()}
                if res is None:
                    continue
                if res["class"] in ("hang", "crash"):
                    proc.kill()
                    proc.join(5)
                    self.slots[i] = self._start()
                res["kind"] = case.kind
                results.append(res)
                del busy[i]
                if progress and len(results) % 500 == 0:
                    rate = len(results) / (time.perf_counter() - t0)
                    print(f"  {len(results)}/{total} cases, {rate:.0f}/s", flush=True)
        return results

    def close(self) -> None:
        for proc, conn in self.slots:
            with contextlib.suppress(Exception):
                conn.send(None)
            proc.join(5)
            if proc.is_alive():
                proc.kill()


def summarise(results: list[dict]) -> dict:
    by_kind: dict[str, Counter] = {}
    samples: dict[str, list[str]] = {}
    for r in results:
        by_kind.setdefault(r["kind"], Counter())[r["class"]] += 1
        if r["class"] not in GOOD:
            lst = samples.setdefault(r["class"], [])
            if len(lst) < 8:
                lst.append(f"{r['label']}: {r.get('detail', '')}")
    slowest = sorted((r for r in results if "seconds" in r), key=lambda r: -r["seconds"])[:5]
    return {
        "counts": {k: dict(sorted(c.items())) for k, c in by_kind.items()},
        "bad": sum(c[b] for c in by_kind.values() for b in BAD),
        "samples": samples,
        "slowest": [(r["label"], r["seconds"]) for r in slowest],
        "peak_growth_mb": max((r.get("peak_growth_mb", 0) for r in results), default=0),
    }


def main(
    quick: bool = False,
    argv: list[str] | None = None,
) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.fuzz_inputs", description=__doc__.split("\n\n")[0])
    parser.add_argument("--trees", type=int, default=10_000)
    parser.add_argument("--scenarios", type=int, default=2_000)
    parser.add_argument("--faults", type=int, default=500)
    parser.add_argument("--rulebooks", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=CASE_TIMEOUT)
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "fuzz_inputs.json"))
    args = parser.parse_args([] if argv is None else argv)
    if quick:  # python -m bench --quick
        args.trees, args.scenarios, args.faults, args.rulebooks = 300, 100, 50, 50
    counts = {"tree": args.trees, "scenario": args.scenarios, "faults": args.faults, "rulebook": args.rulebooks}
    cases = [make_case(kind, i, args.seed) for kind in KINDS for i in range(counts[kind])]
    print(f"{len(cases)} cases ({', '.join(f'{n} {k}' for k, n in counts.items())}), seed {args.seed}", flush=True)
    t0 = time.perf_counter()
    pool = Pool(args.workers, timeout=args.timeout)
    try:
        results = pool.run(cases)
    finally:
        pool.close()
    summary = summarise(results)
    summary.update(seed=args.seed, cases=counts, seconds=round(time.perf_counter() - t0, 1), timeout_s=args.timeout)
    for kind, c in summary["counts"].items():
        print(f"{kind:>9}: " + ", ".join(f"{k} {v}" for k, v in c.items()))
    for cls, lst in summary["samples"].items():
        print(f"--- {cls}")
        for s in lst:
            print("   ", s[:300])
    print(f"{summary['bad']} bad outcomes in {summary['seconds']} s; slowest: {summary['slowest'][:3]}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {out}")
    return 1 if summary["bad"] else 0


if __name__ == "__main__":
    sys.exit(main(argv=sys.argv[1:]))
