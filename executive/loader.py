"""Tree files -> validated `TreeSpec` -> py_trees behaviours.

`load_tree(path)` reads a YAML tree file (and every file it includes), imports the modules listed under
`imports:`, checks every node against the built-in kinds and the skill registry, runs the data-flow and type
checks of `executive.validation`, and raises one `TreeError` with all problems found, each with file, line and
column. `build_tree(spec)` then creates the py_trees behaviours.

Blackboard keys: a key starting with `/` is absolute. In the main tree a relative key `k` means `/k`; in an
included tree it is local to that include (`/<include name>/k`) unless the include remaps it. An include's
`remap: {inner: outer}` maps a key as the subtree writes it (relative or absolute) to a key of the including
tree; remaps apply to the subtree and to everything it includes in turn.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import os
import re
import sys
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import ParallelPolicy, Status
from pydantic import BaseModel, ValidationError

from executive import builtins as _builtins  # noqa: F401  (registers the built-in leaf skills)
from executive import decorators, registry
from executive.errors import Diagnostic, Mark, TreeError, did_you_mean
from executive.skill import Port
from executive.source import Y, describe, file_problem, parse_yaml, read_source
from executive.spec import KINDS, KeyUse, NodeSpec, TreeSpec
from executive.validation import check_data_flow, check_port_types

TOP_LEVEL_KEYS = ("name", "description", "imports", "inputs", "root", "control_rate", "strategy")
STRATEGIES = ("direct", "tray", "profile")  # `strategy:`: racks and basket, the tray, or the robot profile's choice
_KEY_RE = re.compile(r"^/?[A-Za-z0-9_.\-]+(/[A-Za-z0-9_.\-]+)*$")
_MAX_INCLUDE_DEPTH = 32
MAX_TREE_NODES = 5_000  # after includes and aliases: a bound on the work of loading, checking and ticking
_MODULE_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")
INSTALLED_PREFIX = "dishwasher:"  # `include: {file: dishwasher:subtrees/pick.yaml}`: a tree installed with the package
TREES_PACKAGE = "dishwasher_trees"  # the package that holds the installed trees (the checkout's trees/)
TREE_PATH_ENV = "DISHWASHER_TREE_PATH"  # folders (os.pathsep-separated) that includes may also come from
NO_LOCAL_IMPORTS_ENV = "DISHWASHER_NO_LOCAL_IMPORTS"  # "1": refuse `imports:` of modules beside the tree


def installed_trees() -> Path | None:
    """The folder of the trees installed with the package (`dishwasher:` in includes), or None."""
    with contextlib.suppress(ImportError, ValueError, AttributeError):
        spec = importlib.util.find_spec(TREES_PACKAGE)
        if spec is not None and spec.submodule_search_locations:
            return Path(list(spec.submodule_search_locations)[0])
    checkout = Path(__file__).resolve().parent.parent / "trees"  # a checkout that was not installed again
    return checkout if (checkout / "dishwasher_challenge.yaml").is_file() else None


def tree_search_path(extra: typing.Iterable[str | os.PathLike] = ()) -> tuple[Path, ...]:
    """The folders includes may come from besides the main tree's folder: `extra`, then $DISHWASHER_TREE_PATH."""
    env = [p for p in os.environ.get(TREE_PATH_ENV, "").split(os.pathsep) if p.strip()]
    return tuple(Path(p) for p in [*extra, *env])


def local_imports_allowed() -> bool:
    """Whether `imports:` may load modules beside the tree (not when $DISHWASHER_NO_LOCAL_IMPORTS is 1)."""
    return os.environ.get(NO_LOCAL_IMPORTS_ENV, "").strip().lower() not in ("1", "true", "yes")


def _real(path: str | os.PathLike) -> Path:
    """The absolute path with symlinks resolved as far as they go (never raises on a loop)."""
    return Path(os.path.realpath(os.path.abspath(path)))


def _within(path: Path, root: Path) -> bool:
    try:
        return os.path.commonpath([str(path), str(root)]) == str(root)
    except ValueError:
        return False


def _path_problem(name: str) -> str:
    """What is wrong with a file name before the file system is asked ('' when nothing)."""
    if not name.strip():
        return "the file name is empty"
    if "\x00" in name:
        return "the file name contains a NUL character"
    if len(name) > 4096 or any(len(part) > 255 for part in name.split("/")):
        return "the file name is too long"
    return ""


def display_path(path: str | os.PathLike) -> str:
    """A path as shown in messages: relative to the working directory when below it."""
    p = os.path.abspath(path)
    try:
        rel = os.path.relpath(p)
    except ValueError:
        return p
    return p if rel.startswith("..") else rel


# --- scopes: key resolution through includes ------------------------------------------------------------


class _Scope:
    """Where keys of one tree file instance resolve to: its namespace and the remaps of its include."""

    def __init__(self, namespace: str = "", remap: dict[str, str] | None = None, parent: _Scope | None = None):
        self.namespace = namespace
        self.remap = remap or {}
        self.parent = parent
        self.used: set[str] = set()  # keys as written in this file (and absolute keys of nested includes)
        self.child_namespaces: dict[str, int] = {}

    def resolve(self, key: str) -> str:
        self.used.add(key)
        if key in self.remap:
            return self.remap[key]
        if key.startswith("/"):
            return self.parent.resolve(key) if self.parent is not None else key
        return f"{self.namespace}/{key}"

    def child(self, name: str, remap: dict[str, str]) -> _Scope:
        base = re.sub(r"[^A-Za-z0-9_.\-]+", "_", name).strip("_") or "subtree"
        n = self.child_namespaces.get(base, 0) + 1
        self.child_namespaces[base] = n
        ns = f"{self.namespace}/{base}" + (f"_{n}" if n > 1 else "")
        return _Scope(ns, remap, self)


@dataclass
class _File:
    path: Path  # absolute
    display: str
    doc: Y | None
    imports_done: bool = False


# --- the loader ---------------------------------------------------------------------------------------------


class _Loader:
    def __init__(
        self, search_path: typing.Iterable[str | os.PathLike] | None = None, local_imports: bool | None = None
    ):
        self.diags: list[Diagnostic] = []
        self.files: dict[Path, _File] = {}
        self.order: list[str] = []
        self.imports: list[str] = []
        self.local_imports: list[str] = []  # imported from beside a tree file (code that comes with the tree)
        self.allow_local = local_imports_allowed() if local_imports is None else bool(local_imports)
        self.search_path = tuple(_real(p) for p in tree_search_path(search_path or ()))
        installed = installed_trees()
        self.installed = _real(installed) if installed is not None else None
        self.roots: list[Path] = []  # includes resolve inside these folders only (set by the main tree)
        self.node_count = 0

    # diagnostics
    def err(self, mark: Mark, message: str, hint: str = "", code: str = "tree") -> None:
        self.diags.append(Diagnostic(mark, message, hint, code))

    def _placeholder(self, mark: Mark, name: str = "?") -> NodeSpec:
        return NodeSpec(kind="error", name=name, mark=mark)

    # files
    def read_file(self, path: Path, display: str) -> _File:
        path = _real(path)
        f = self.files.get(path)
        if f is None:
            text = read_source(str(path), self.diags, display)
            doc = parse_yaml(text, display, self.diags) if text is not None else None
            f = _File(path, display, doc)
            self.files[path] = f
            self.order.append(display)
        return f

    def set_roots(self, folder: Path) -> None:
        self.roots = [_real(folder), *self.search_path]
        if self.installed is not None:
            self.roots.append(self.installed)

    def load_text(self, text: str, display: str, base: Path) -> TreeSpec | None:
        doc = parse_yaml(text, display, self.diags)
        f = _File(_real(base) / "<text>", display, doc)
        self.order.append(display)
        self.set_roots(base)
        return self.tree(f, _Scope(), stack=[])

    def load_path(self, path: Path) -> TreeSpec | None:
        text = str(path)
        if text.startswith(INSTALLED_PREFIX):
            if self.installed is None:
                self.err(Mark(text, 1, 1), "the installed trees are missing", "reinstall: pip install -e .", "file")
                return None
            path = self.installed / text[len(INSTALLED_PREFIX) :]
            if not _within(_real(path), self.installed):
                self.err(Mark(text, 1, 1), f"`{text}` is not inside the installed trees", code="file")
                return None
        problem = _path_problem(str(path))
        if problem:
            self.err(Mark(display_path(path)[:300], 1, 1), problem, code="file")
            return None
        f = self.read_file(path, display_path(path))
        self.set_roots(f.path.parent)
        return self.tree(f, _Scope(), stack=[])

    # documents
    def document(self, f: _File) -> dict[str, Y] | None:
        doc = f.doc
        if doc is None:
            return None
        if not doc.is_map:
            self.err(
                doc.mark,
                f"a tree file is a mapping with `name`, `root` (and optionally `imports`), found {describe(doc)}",
                "start the file with `root:`",
            )
            return None
        return doc.value

    def tree(self, f: _File, scope: _Scope, stack: list[Path]) -> TreeSpec | None:
        top = self.document(f)
        if top is None:
            return None
        doc = f.doc
        for key in top:
            if key not in TOP_LEVEL_KEYS:
                self.err(
                    doc.key_mark(key),
                    f"unknown top-level key `{key}`",
                    did_you_mean(key, TOP_LEVEL_KEYS) or f"allowed: {', '.join(TOP_LEVEL_KEYS)}",
                )
        name = self.string_field(top, doc, "name", default=Path(f.display).stem)
        description = self.string_field(top, doc, "description", default="")
        if not f.imports_done:
            self.do_imports(top.get("imports"), f)
            f.imports_done = True
        control_rate = None
        if "control_rate" in top and not stack:
            y = top["control_rate"]
            v = y.value
            if isinstance(v, bool) or not isinstance(v, int | float) or not (0 < v <= 10_000):
                self.err(
                    y.mark,
                    f"`control_rate` must be a number of ticks per second (0 < hz <= 10000), found {describe(y)}",
                    "for example `control_rate: 10`",
                )
            else:
                control_rate = float(v)
        strategy = self.strategy(top.get("strategy")) if not stack else None
        inputs = self.inputs(top.get("inputs"), scope)
        if "root" not in top:
            self.err(doc.mark, "the tree has no `root:`", "add `root:` with one node, e.g. a `sequence`")
            return None
        root = self.node(top["root"], f, scope, stack + [f.path])
        return TreeSpec(
            name=name,
            path=f.display,
            root=root,
            imports=list(self.imports),
            inputs=inputs,
            control_rate=control_rate,
            description=description,
            files=list(self.order),
            strategy=strategy,
            local_imports=list(self.local_imports),
        )

    def strategy(self, y: Y | None) -> str | None:
        """`strategy:`, the placing strategy the team declares to the referee (one per trial)."""
        if y is None:
            return None
        if y.value not in STRATEGIES:
            self.err(
                y.mark,
                f"`strategy` is one of {', '.join(STRATEGIES)}, found {describe(y)}",
                "direct: racks and basket; tray: the tray; profile: what the robot's profile says",
            )
            return None
        return str(y.value)

    def inputs(self, y: Y | None, scope: _Scope) -> list[str]:
        """`inputs:`: keys the including tree writes before the include (resolved in this file's scope)."""
        if y is None:
            return []
        if not y.is_seq:
            self.err(y.mark, f"`inputs` lists blackboard keys, found {describe(y)}", "e.g. `inputs: [target]`")
            return []
        keys = [self.key_value(item, scope) for item in y.value]
        return [k for k in keys if k]

    def string_field(self, top: dict[str, Y], doc: Y, key: str, default: str) -> str:
        y = top.get(key)
        if y is None:
            return default
        if not isinstance(y.value, str) or not y.value.strip():
            self.err(y.mark, f"`{key}` must be a non-empty string, found {describe(y)}")
            return default
        return y.value

    def do_imports(self, y: Y | None, f: _File) -> None:
        if y is None:
            return
        items = y.value if y.is_seq else [y]
        for item in items:
            mod = item.value
            if not isinstance(mod, str) or len(mod) > 200 or not _MODULE_RE.fullmatch(mod):
                self.err(
                    item.mark,
                    f"`imports` lists python module names, found {describe(item)}",
                    "for example `imports: [my_team.skills]`",
                )
                continue
            if "__main__" in mod.split("."):
                self.err(
                    item.mark,
                    f"`{mod}` is a program's entry point, not a module of skills",
                    "list the module that defines the skills",
                    code="import",
                )
                continue
            problem, local = import_module_from(mod, f.path.parent, allow_local=self.allow_local)
            if problem:
                hint = (
                    "install the package (pip install -e .), or allow modules beside the tree"
                    if local
                    else "install the package (pip install -e .), or put the module beside the tree file"
                )
                self.err(item.mark, f"cannot import `{mod}`: {problem}", hint, code="import")
                continue
            if not registers_skills(mod):
                self.err(
                    item.mark,
                    f"`{mod}` registers no skills",
                    "`imports:` lists modules whose import registers skills (`@skill`); importing others only "
                    "runs their code",
                    code="import",
                )
                continue
            if mod not in self.imports:
                self.imports.append(mod)
            if local and mod not in self.local_imports:
                self.local_imports.append(mod)

    # nodes
    def node(self, y: Y, f: _File, scope: _Scope, stack: list[Path]) -> NodeSpec:
        self.node_count += 1
        if self.node_count > MAX_TREE_NODES:
            if self.node_count == MAX_TREE_NODES + 1:
                self.err(
                    y.mark,
                    f"the tree has more than {MAX_TREE_NODES} nodes once its includes and aliases are expanded",
                    "the challenge tree has under 100; include a subtree fewer times",
                )
            return self._placeholder(y.mark)
        if not y.is_map:
            if isinstance(y.value, str) and (y.value in KINDS or registry.get(y.value)):
                self.err(
                    y.mark,
                    f"`{y.value}` must be written as a mapping",
                    f"write `{y.value}: {{}}` (with its parameters inside the braces)",
                )
            else:
                self.err(
                    y.mark,
                    f"expected a node (a mapping with one key: a composite, a decorator, `include` "
                    f"or a skill name), found {describe(y)}",
                )
            return self._placeholder(y.mark)
        if len(y.value) != 1:
            keys = list(y.value)
            if not keys:
                self.err(y.mark, "empty node `{}`", "a node is a mapping with one key, e.g. `sequence:`")
            else:
                kinds = [k for k in keys if k in KINDS or registry.get(k)]
                others = [k for k in keys if k not in kinds]
                hint = "a node is a mapping with exactly one key"
                if len(kinds) == 1 and others:
                    hint = f"indent {', '.join(f'`{k}`' for k in others)} under `{kinds[0]}:`"
                elif len(kinds) > 1:
                    hint = "in a list, start each node with its own `- `"
                self.err(
                    y.key_mark(keys[1]) if len(keys) > 1 else y.mark,
                    f"a node must have exactly one key, found {len(keys)}: " + ", ".join(f"`{k}`" for k in keys),
                    hint,
                )
            return self._placeholder(y.mark)
        ((key, body),) = y.value.items()
        kmark = y.key_mark(key)
        if key in KINDS:
            kind = KINDS[key]
            if kind.category == "composite":
                return self.composite(key, body, kmark, f, scope, stack)
            if kind.category == "decorator":
                return self.decorator(key, body, kmark, f, scope, stack)
            return self.include(body, kmark, f, scope, stack)
        cls = registry.get(key)
        if cls is not None:
            return self.skill_node(key, cls, body, kmark, scope)
        hint = did_you_mean(key, list(KINDS) + registry.names())
        more = (
            "skills register when their module is imported: list it under `imports:` or install its "
            "plugin (entry point group `dishwasher.skills`); `dishwasher skills` lists what is known"
        )
        self.err(kmark, f"unknown node or skill `{key}`", f"{hint} {more}" if hint else more, code="unknown")
        return self._placeholder(kmark, key)

    def node_name(self, body: dict[str, Y], default: str) -> str:
        y = body.get("name")
        if y is None:
            return default
        if not isinstance(y.value, str) or not y.value.strip():
            self.err(y.mark, f"`name` must be a non-empty string, found {describe(y)}")
            return default
        return y.value

    def body_map(self, kind: str, body: Y, kmark: Mark, needs: str) -> dict[str, Y] | None:
        if body.value is None:
            self.err(kmark, f"`{kind}` needs {needs}")
            return None
        if not body.is_map:
            self.err(
                body.mark,
                f"`{kind}` takes a mapping ({needs}), found {describe(body)}",
                f"write `{kind}:` and indent its fields below it",
            )
            return None
        return body.value

    def options(self, kind: str, body: Y, fields: dict[str, Y], kmark: Mark) -> dict[str, Any] | None:
        model: type[BaseModel] = KINDS[kind].options
        data = {k: v.plain() for k, v in fields.items()}
        allowed = list(model.model_fields)
        structural = ["name"] + (["children"] if KINDS[kind].category == "composite" else ["child"])
        unknown = [k for k in data if k not in model.model_fields]
        for k in unknown:
            hint = did_you_mean(k, allowed + structural) or (
                f"`{kind}` takes {', '.join(f'`{a}`' for a in allowed + structural)}"
            )
            self.err(body.key_mark(k), f"unknown option `{k}` for `{kind}`", hint)
            data.pop(k)
        try:
            opts = model.model_validate(data).model_dump()
        except ValidationError as exc:
            self.pydantic_errors(exc, body, kind, model, missing_mark=kmark)
            return None
        return opts

    def pydantic_errors(
        self,
        exc: ValidationError,
        body: Y,
        what: str,
        model: type[BaseModel],
        prefix: str = "option",
        missing_mark: Mark | None = None,
    ) -> None:
        for e in exc.errors():
            loc = tuple(e.get("loc", ()))
            field_name = loc[0] if loc else ""
            finfo = model.model_fields.get(field_name) if isinstance(field_name, str) else None
            expected = _type_text(finfo.annotation) if finfo is not None else ""
            if e.get("type") == "missing":
                desc = f" ({finfo.description})" if finfo is not None and finfo.description else ""
                self.err(
                    missing_mark or body.mark,
                    f"`{what}` is missing {prefix} `{field_name}`{desc}",
                    f"add `{field_name}: <{expected}>`" if expected else "",
                    code="params",
                )
                continue
            target = body.at(loc) if loc else body
            where = ".".join(str(p) for p in loc)
            got = describe(target) if target is not body else repr(e.get("input"))
            hint = f"`{field_name}` is {expected}" if expected else ""
            self.err(
                target.mark,
                f"{prefix} `{where}` of `{what}`: {e.get('msg', 'invalid')} (got {got})",
                hint,
                code="params",
            )

    def children(
        self,
        kind: str,
        body: Y,
        fields: dict[str, Y],
        kmark: Mark,
        f: _File,
        scope: _Scope,
        stack: list[Path],
    ) -> list[NodeSpec]:
        y = fields.get("children")
        if y is None:
            hint = "a composite lists its nodes under `children:`"
            if "child" in fields:
                hint = "composites take `children:` (a list); `child:` is for decorators"
            self.err(kmark, f"`{kind}` has no `children`", hint, code="children")
            return []
        if not y.is_seq:
            self.err(
                y.mark,
                f"`children` of `{kind}` must be a list of nodes, found {describe(y)}",
                "start each child with `- `",
                code="children",
            )
            return []
        if not y.value:
            self.err(y.mark, f"`{kind}` needs at least one child", code="children")
            return []
        return [self.node(c, f, scope, stack) for c in y.value]

    def composite(self, kind: str, body: Y, kmark: Mark, f: _File, scope: _Scope, stack: list[Path]) -> NodeSpec:
        fields = self.body_map(kind, body, kmark, "`children:`")
        if fields is None:
            return self._placeholder(kmark, kind)
        name = self.node_name(fields, kind)
        rest = {k: v for k, v in fields.items() if k not in ("name", "children")}
        opts = self.options(kind, body, rest, kmark)
        kids = self.children(kind, body, fields, kmark, f, scope, stack)
        node = NodeSpec(
            kind=kind,
            name=name,
            mark=kmark,
            options=opts or {},
            children=kids,
            namespace=scope.namespace,
            named="name" in fields,
        )
        if opts is None:
            node.broken = True
        if kind == "parallel" and opts is not None:
            selected = opts.get("selected")
            if opts["policy"] == "success_on_selected":
                if not selected:
                    self.err(
                        kmark,
                        "`policy: success_on_selected` needs `selected:` (names of children)",
                        code="params",
                    )
                else:
                    names = [c.name for c in kids]
                    for i, s in enumerate(selected):
                        if s not in names:
                            self.err(
                                body.at(("selected", i)).mark,
                                f"`selected` names `{s}`, which is not a child of this parallel",
                                did_you_mean(s, names) or "children: " + ", ".join(names),
                                code="params",
                            )
            elif selected:
                self.err(
                    body.key_mark("selected"),
                    "`selected` is used only with `policy: success_on_selected`",
                    code="params",
                )
        return node

    def decorator(self, kind: str, body: Y, kmark: Mark, f: _File, scope: _Scope, stack: list[Path]) -> NodeSpec:
        fields = self.body_map(kind, body, kmark, "`child:`")
        if fields is None:
            return self._placeholder(kmark, kind)
        name = self.node_name(fields, _decorator_default_name(kind, fields))
        rest = {k: v for k, v in fields.items() if k not in ("name", "child", "children")}
        opts = self.options(kind, body, rest, kmark)
        child_y = fields.get("child")
        child: NodeSpec | None = None
        if "children" in fields:
            self.err(
                body.key_mark("children"),
                f"`{kind}` is a decorator: it takes exactly one `child`",
                "use `child:`; to decorate several nodes, wrap them in a `sequence`",
                code="children",
            )
        elif child_y is None:
            self.err(kmark, f"`{kind}` has no `child`", "add `child:` with one node", code="children")
        elif child_y.is_seq:
            self.err(
                child_y.mark,
                f"`child` of `{kind}` must be one node, found a list of {len(child_y.value)}",
                "wrap the nodes in a `sequence`, or remove the `- `",
                code="children",
            )
        else:
            child = self.node(child_y, f, scope, stack)
        node = NodeSpec(
            kind=kind,
            name=name,
            mark=kmark,
            options=opts or {},
            children=[child] if child is not None else [],
            namespace=scope.namespace,
            named="name" in fields,
        )
        if opts is None or child is None:
            node.broken = True
            return node
        # blackboard keys of the decorators that touch the blackboard
        key_fields = {
            "eternal_guard": ("key",),
            "status_to_blackboard": ("key",),
            "for_each": ("source", "target"),
        }
        for field_name in key_fields.get(kind, ()):
            y_key = body.value[field_name]
            key = self.key_value(y_key, scope)
            if key is None:
                node.broken = True
                continue
            node.options[field_name] = key
            if kind == "eternal_guard":
                node.reads.append(KeyUse(key, object, field_name, y_key.mark))
            elif kind == "status_to_blackboard":
                node.writes.append(KeyUse(key, Status, field_name, y_key.mark))
            elif field_name == "source":
                node.reads.append(KeyUse(key, list, field_name, y_key.mark))
            else:
                node.writes_before_child.append(KeyUse(key, object, field_name, y_key.mark))
        return node

    def key_value(self, y: Y, scope: _Scope) -> str | None:
        """Check that `y` is a blackboard key and resolve it in `scope` (None when it is not a key)."""
        v = y.value
        if not isinstance(v, str) or not _KEY_RE.match(v):
            self.err(
                y.mark,
                f"expected a blackboard key (e.g. `/task/target` or `target`), found {describe(y)}",
                "keys are names separated by `/`, made of letters, digits, `_`, `-` and `.`",
                code="key",
            )
            return None
        return scope.resolve(v)

    def include(self, body: Y, kmark: Mark, f: _File, scope: _Scope, stack: list[Path]) -> NodeSpec:
        fields = self.body_map("include", body, kmark, "`file:` (and optionally `remap:`)")
        if fields is None:
            return self._placeholder(kmark, "include")
        rest = {k: v for k, v in fields.items() if k != "name"}
        opts = self.options("include", body, rest, kmark)
        if opts is None:
            return self._placeholder(kmark, "include")
        file_y = fields["file"]
        rel = opts["file"]
        if len(stack) >= _MAX_INCLUDE_DEPTH:
            self.err(kmark, f"includes nested deeper than {_MAX_INCLUDE_DEPTH} files", code="include")
            return self._placeholder(kmark, "include")
        target, problem, hint = self.include_target(rel, f)
        if target is None:
            self.err(file_y.mark, problem, hint, code="include")
            return self._placeholder(kmark, "include")
        if target in stack:
            chain = " -> ".join(display_path(p) for p in stack[stack.index(target) :] + [target])
            self.err(
                file_y.mark,
                f"include cycle: {chain}",
                "a tree cannot include itself, directly or not",
                code="include",
            )
            return self._placeholder(kmark, "include")
        # remaps resolve in the including scope
        remap: dict[str, str] = {}
        remap_y = fields.get("remap")
        for inner in opts["remap"]:
            iy = remap_y.value[inner]
            bad = False
            if not _KEY_RE.match(inner):
                self.err(remap_y.key_mark(inner), f"remap: `{inner}` is not a blackboard key", code="key")
                bad = True
            resolved = self.key_value(iy, scope)
            if resolved is None or bad:
                continue
            remap[inner] = resolved
        sub = self.read_file(target, display_path(target))
        top = self.document(sub)
        if top is None:
            return self._placeholder(kmark, "include")
        default_name = top["name"].value if "name" in top and isinstance(top["name"].value, str) else target.stem
        name = self.node_name(fields, default_name)
        child_scope = scope.child(name, remap)
        spec = self.tree(sub, child_scope, stack)
        if spec is None:
            return self._placeholder(kmark, name)
        for inner in remap:
            if inner not in child_scope.used:
                used = sorted(child_scope.used)
                hint = did_you_mean(inner, used) or (
                    f"keys used there: {', '.join(used)}" if used else "that tree uses no blackboard keys"
                )
                self.err(
                    remap_y.key_mark(inner),
                    f"remap: no node in `{rel}` uses the key `{inner}`",
                    hint,
                    code="include",
                )
        # absolute keys of the subtree count as used here too (outer includes may remap them)
        for k in child_scope.used:
            if k.startswith("/") and k not in remap:
                scope.used.add(k)
        root = spec.root
        # the subtree's root takes the include's name, else the subtree's `name:` unless it was named itself
        if root.kind != "error" and ("name" in fields or not root.named):
            root.name = name
            root.named = True
        root.include = sub.display
        return root

    def include_target(self, rel: str, f: _File) -> tuple[Path | None, str, str]:
        """(the file an include names, '', '') or (None, what is wrong, a hint).

        `file:` is relative to the including file; `dishwasher:PATH` is a tree installed with the package; a
        relative name not found beside the including file is looked for in the search path. The file must lie
        inside the main tree's folder, the installed trees or a folder of the search path.
        """
        shown = rel if len(rel) <= 120 else rel[:100] + "…"
        problem = _path_problem(rel)
        if problem:
            return None, f"include `{shown}`: {problem}", "name a tree file, relative to this one"
        where = "beside the including file"
        if rel.startswith(INSTALLED_PREFIX):
            if self.installed is None:
                return None, "the installed trees are missing", "reinstall the package: pip install -e ."
            candidates = [self.installed / rel[len(INSTALLED_PREFIX) :]]
            where = "in the installed trees"
        elif os.path.isabs(rel):
            candidates = [Path(rel)]
        else:
            candidates = [f.path.parent / rel] + [folder / rel for folder in self.search_path]
        real = [_real(c) for c in candidates]
        inside = [r for r in real if any(_within(r, root) for root in self.roots)]
        if not inside:
            roots = ", ".join(display_path(r) for r in self.roots[:1])
            return (
                None,
                f"include `{shown}` is outside the tree's folder ({roots}) and the installed trees",
                "includes resolve inside the main tree's folder, the installed trees (`dishwasher:subtrees/pick.yaml`)"
                f" and the folders of --tree-path or ${TREE_PATH_ENV}",
            )
        for r in inside:
            if not file_problem(r):
                return r, "", ""
        problem = file_problem(inside[0])
        if problem == "file not found":
            folder = inside[0].parent if where != "beside the including file" else f.path.parent
            near = _nearby_tree_files(folder)
            hint = did_you_mean(rel, near) or (
                f"files here: {', '.join(near[:8])}" if near else f"no .yaml files in {display_path(folder)}"
            )
            return None, f"included file `{shown}` not found (looked in {display_path(inside[0])})", hint
        return None, f"included file `{shown}`: {problem}", "include a tree file"

    def skill_node(self, key: str, cls: Any, body: Y, kmark: Mark, scope: _Scope) -> NodeSpec:
        if body.value is None:
            fields: dict[str, Y] = {}
        elif body.is_map:
            fields = body.value
        else:
            self.err(
                body.mark,
                f"the parameters of skill `{key}` must be a mapping, found {describe(body)}",
                f"write `{key}: {{}}` or `{key}: {{param: value}}`",
                code="params",
            )
            return NodeSpec(kind="error", name=key, mark=kmark)
        name = self.node_name(fields, key)
        ports = cls.ports
        pmodel = cls.Params
        broken = _skill_declaration_problem(cls)
        if broken:
            self.err(
                kmark,
                f"skill `{key}` ({cls.__module__}.{cls.__qualname__}) is broken: {broken}",
                "fix the skill's class",
                code="params",
            )
            return NodeSpec(kind="error", name=name, mark=kmark)
        node = NodeSpec(
            kind="skill",
            name=name,
            mark=kmark,
            skill=key,
            skill_cls=cls,
            namespace=scope.namespace,
            named="name" in fields,
        )
        param_data: dict[str, Any] = {}
        for k, v in fields.items():
            if k == "name":
                continue
            if k in ports:
                continue
            if k in pmodel.model_fields:
                param_data[k] = v.plain()
                continue
            if k in ("children", "child"):
                self.err(
                    body.key_mark(k),
                    f"skill `{key}` is a leaf: it has no `{k}`",
                    "to run nodes after it, put both in a `sequence`",
                    code="params",
                )
                continue
            accepted = list(ports) + list(pmodel.model_fields)
            hint = did_you_mean(k, accepted) or (
                "it takes " + ", ".join(f"`{a}`" for a in accepted) if accepted else f"`{key}` takes no parameters"
            )
            self.err(body.key_mark(k), f"skill `{key}` has no parameter or port `{k}`", hint, code="params")
        # ports
        for port, spec in ports.items():
            if port in fields:
                y = fields[port]
                resolved = self.key_value(y, scope)
                if resolved is None:
                    continue
                mark = y.mark
            elif spec.default:
                resolved = scope.resolve(spec.default)
                mark = kmark
            else:
                self.err(
                    kmark,
                    f"skill `{key}` needs port `{port}` ({spec.direction}, {spec.type_name})",
                    f"add `{port}: <blackboard key>`",
                    code="params",
                )
                continue
            node.keys[port] = resolved
            use = KeyUse(resolved, spec.type, port, mark, spec.required)
            (node.reads if spec.direction == "in" else node.writes).append(use)
        # parameters
        try:
            node.params = pmodel.model_validate(param_data)
        except ValidationError as exc:
            self.pydantic_errors(
                exc,
                body if body.is_map else Y({}, kmark),
                key,
                pmodel,
                prefix="parameter",
                missing_mark=kmark,
            )
            node.params = None
        except Exception as exc:  # a validator in the skill's own Params raised something else
            self.err(
                body.mark if body.is_map else kmark,
                f"the parameters of `{key}` could not be checked: {type(exc).__name__}: {exc}",
                "the skill's Params validators should raise ValueError",
                code="params",
            )
            node.params = None
        return node


def _skill_declaration_problem(cls: Any) -> str:
    """What is wrong with a skill class's declarations (`Params`, `ports`), or ''."""
    if not (isinstance(cls.Params, type) and issubclass(cls.Params, BaseModel)):
        return "`Params` must be a pydantic model (subclass executive.skill.SkillParams)"
    if not isinstance(cls.ports, dict) or not all(
        isinstance(k, str) and isinstance(p, Port) for k, p in cls.ports.items()
    ):
        return "`ports` must map names to In(...) / Out(...)"
    return ""


def _decorator_default_name(kind: str, fields: dict[str, Y]) -> str:
    def val(k: str) -> Any:
        y = fields.get(k)
        return y.value if y is not None else None

    if kind == "retry" and isinstance(val("attempts"), int):
        return f"retry ×{val('attempts')}"
    if kind == "repeat" and isinstance(val("count"), int):
        return "repeat ∞" if val("count") == -1 else f"repeat ×{val('count')}"
    if kind in ("timeout", "delay") and isinstance(val("seconds"), int | float):
        return f"{kind} {val('seconds'):g} s"
    return kind


def _type_text(annotation: Any) -> str:
    if annotation is None:
        return ""
    if typing.get_origin(annotation) is typing.Literal:
        return "one of " + ", ".join(f"`{a}`" for a in typing.get_args(annotation))
    name = getattr(annotation, "__name__", None)
    text = name if name and not getattr(annotation, "__args__", None) else str(annotation)
    text = text.replace("typing.", "")
    return {"int": "an integer", "float": "a number", "bool": "true or false", "str": "a string"}.get(text, text)


def _nearby_tree_files(folder: Path, max_depth: int = 3, max_entries: int = 2000) -> list[str]:
    """YAML files up to `max_depth` folders below `folder` (at most 200), looking at `max_entries` entries."""
    out: list[str] = []
    seen = 0
    todo = [(folder, 0)]
    while todo and len(out) < 200 and seen < max_entries:
        current, depth = todo.pop(0)
        try:
            entries = sorted(os.scandir(current), key=lambda e: e.name)
        except (OSError, ValueError):
            continue
        for entry in entries:
            seen += 1
            try:
                if entry.is_dir(follow_symlinks=False):
                    if depth + 1 < max_depth:
                        todo.append((Path(entry.path), depth + 1))
                elif entry.name.endswith((".yaml", ".yml")):
                    out.append(str(Path(entry.path).relative_to(folder)))
            except OSError:
                continue
    return sorted(out)


def registers_skills(module: str) -> bool:
    """Whether a registered skill's class comes from `module` or one of its submodules."""
    for name in registry.names():
        owner = getattr(registry.get(name), "__module__", "") or ""
        if owner == module or owner.startswith(module + "."):
            return True
    return False


def _origin_within(spec: Any, folder: Path) -> bool:
    places = [spec.origin] if getattr(spec, "origin", None) else []
    places += list(getattr(spec, "submodule_search_locations", None) or [])
    return any(_within(_real(p), folder) for p in places if p and p not in ("built-in", "frozen"))


def _beside(folder: Path, top: str) -> bool:
    try:
        return (folder / f"{top}.py").is_file() or (folder / top).is_dir()
    except (OSError, ValueError):
        return False


def import_module_from(module: str, near: Path | None = None, allow_local: bool = True) -> tuple[str, bool]:
    """Import `module` so its skills register: ('', local) on success, else (what went wrong, local).

    `local` says the module is (or would be) the one beside the tree file, in the folder `near`: it is tried
    when no installed module has that name, and refused when `allow_local` is false. Whatever the module
    prints goes to stderr, never to stdout (where `--json` output goes).
    """
    top = module.split(".")[0]
    folder = _real(near) if near is not None else None
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError, AttributeError):
        spec = None
    beside = folder is not None and _beside(folder, top)
    installed = spec is not None and not (folder is not None and _origin_within(spec, folder))
    local = beside and not installed
    if local and not allow_local:
        return f"it is a module beside the tree ({display_path(folder / top)}), and local imports are off", True
    if not installed and not local:
        return "no module of that name is installed", False
    added = False
    if local and str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
        added = True
    try:
        with contextlib.redirect_stdout(sys.stderr):
            registry.import_module(module)
        return "", local
    except ModuleNotFoundError as exc:
        if exc.name not in (module, top) and not module.startswith(f"{exc.name}."):
            return f"it needs `{exc.name}`, which is not installed", local
        return "no module of that name is installed", local
    except (Exception, SystemExit) as exc:  # the module's own code failed: report it, never a traceback
        where = f" (from {display_path(folder)})" if local else ""
        text = str(exc)
        return (
            f"importing it{where} raised {type(exc).__name__}: {text if len(text) <= 300 else text[:300] + '…'}",
            local,
        )
    finally:
        if added:
            with contextlib.suppress(ValueError):
                sys.path.remove(str(folder))


def import_skill_module(module: str, near: Path | None = None, allow_local: bool = True) -> str:
    """Import `module` so its skills register; '' on success, else what went wrong (see `import_module_from`)."""
    return import_module_from(module, near, allow_local)[0]


def _finish(loader: _Loader, spec: TreeSpec | None) -> TreeSpec:
    if spec is not None:
        loader.diags.extend(check_data_flow(spec.root, available=spec.inputs))
        loader.diags.extend(check_port_types(spec.root))
        if any(n.kind == "error" or n.broken for n in spec.root.iter()) and not loader.diags:
            loader.err(spec.root.mark, "the tree has nodes that could not be read")
    if loader.diags or spec is None:
        raise TreeError(_dedupe(loader.diags) or [Diagnostic(Mark("<tree>", 1, 1), "the tree could not be read")])
    return spec


def _dedupe(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[tuple] = set()
    out = []
    for d in diags:
        k = (d.mark, d.message)
        if k not in seen:
            seen.add(k)
            out.append(d)
    return out


def load_tree(
    path: str | os.PathLike,
    *,
    search_path: typing.Iterable[str | os.PathLike] | None = None,
    local_imports: bool | None = None,
) -> TreeSpec:
    """Read, check and resolve a tree file (with includes and imports); `TreeError` lists all faults.

    `path` may name an installed tree as `dishwasher:dishwasher_challenge.yaml`. Includes resolve inside the
    tree's folder, the installed trees and the folders of `search_path` (and of $DISHWASHER_TREE_PATH).
    `local_imports=False` refuses `imports:` of modules beside the tree (None: unless
    $DISHWASHER_NO_LOCAL_IMPORTS is 1).
    """
    loader = _Loader(search_path, local_imports)
    return _finish(loader, loader.load_path(Path(path)))


def load_tree_text(
    text: str,
    file: str = "<text>",
    base_dir: str | os.PathLike = ".",
    *,
    search_path: typing.Iterable[str | os.PathLike] | None = None,
    local_imports: bool | None = None,
) -> TreeSpec:
    """As `load_tree`, from a string; includes resolve relative to `base_dir`, inside it."""
    loader = _Loader(search_path, local_imports)
    return _finish(loader, loader.load_text(text, file, Path(base_dir)))


# --- building py_trees behaviours ---------------------------------------------------------------------------


@dataclass
class BuiltTree:
    """The py_trees tree of a `TreeSpec`; `nodes` pairs each behaviour with its spec, parents first."""

    spec: TreeSpec
    root: py_trees.behaviour.Behaviour
    nodes: list[tuple[py_trees.behaviour.Behaviour, NodeSpec]] = field(default_factory=list)

    def spec_of(self, behaviour: py_trees.behaviour.Behaviour) -> NodeSpec | None:
        for b, s in self.nodes:
            if b is behaviour:
                return s
        return None


_CONVERTERS = {
    "inverter": py_trees.decorators.Inverter,
    "failure_is_success": py_trees.decorators.FailureIsSuccess,
    "failure_is_running": py_trees.decorators.FailureIsRunning,
    "running_is_failure": py_trees.decorators.RunningIsFailure,
    "running_is_success": py_trees.decorators.RunningIsSuccess,
    "success_is_failure": py_trees.decorators.SuccessIsFailure,
    "success_is_running": py_trees.decorators.SuccessIsRunning,
    "pass_through": py_trees.decorators.PassThrough,
}
_STATUS = {"success": Status.SUCCESS, "failure": Status.FAILURE, "running": Status.RUNNING}


def _make(node: NodeSpec, pairs: list, diags: list[Diagnostic]) -> py_trees.behaviour.Behaviour | None:
    index = len(pairs)
    pairs.append(None)  # keep parents before children
    kids = []
    for c in node.children:
        b = _make(c, pairs, diags)
        if b is not None:
            kids.append(b)
    if len(kids) != len(node.children):
        return None
    o = node.options
    k = node.kind
    try:
        if k == "skill":
            b = node.skill_cls(node.name, params=node.params, keys=dict(node.keys))
        elif k == "sequence":
            b = py_trees.composites.Sequence(node.name, memory=o["memory"], children=kids)
        elif k == "selector":
            b = py_trees.composites.Selector(node.name, memory=o["memory"], children=kids)
        elif k == "parallel":
            if o["policy"] == "success_on_all":
                policy = ParallelPolicy.SuccessOnAll(synchronise=o["synchronise"])
            elif o["policy"] == "success_on_one":
                policy = ParallelPolicy.SuccessOnOne()
            else:
                chosen = [kid for kid, c in zip(kids, node.children, strict=True) if c.name in o["selected"]]
                policy = ParallelPolicy.SuccessOnSelected(chosen, synchronise=o["synchronise"])
            b = py_trees.composites.Parallel(node.name, policy=policy, children=kids)
        elif k == "retry":
            b = py_trees.decorators.Retry(node.name, kids[0], num_failures=o["attempts"])
        elif k == "repeat":
            b = py_trees.decorators.Repeat(node.name, kids[0], num_success=o["count"])
        elif k == "timeout":
            b = decorators.Timeout(node.name, kids[0], seconds=o["seconds"])
        elif k == "delay":
            b = decorators.Delay(node.name, kids[0], seconds=o["seconds"])
        elif k in _CONVERTERS:
            b = _CONVERTERS[k](node.name, kids[0])
        elif k == "one_shot":
            policy = (
                py_trees.common.OneShotPolicy.ON_COMPLETION
                if o["policy"] == "on_completion"
                else py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION
            )
            b = py_trees.decorators.OneShot(node.name, kids[0], policy=policy)
        elif k == "condition":
            b = py_trees.decorators.Condition(node.name, kids[0], status=_STATUS[o["status"]])
        elif k == "eternal_guard":
            extra = {"equals": o["equals"]} if o.get("equals") is not None else {}
            b = decorators.BlackboardGuard(node.name, kids[0], key=o["key"], **extra)
        elif k == "status_to_blackboard":
            b = py_trees.decorators.StatusToBlackboard(node.name, kids[0], variable_name=o["key"])
        elif k == "for_each":
            b = py_trees.decorators.ForEach(node.name, kids[0], source_key=o["source"], target_key=o["target"])
        else:
            raise ValueError(f"cannot build node kind {k!r}")
    except Exception as exc:  # a skill's constructor is user code: report it at the node
        what = f"skill `{node.skill}`" if k == "skill" else f"`{k}`"
        diags.append(
            Diagnostic(
                node.mark,
                f"creating {what} raised {type(exc).__name__}: {exc}",
                "fix the skill's __init__, or its parameters",
                code="build",
            )
        )
        return None
    pairs[index] = (b, node)
    return b


def build_tree(spec: TreeSpec) -> BuiltTree:
    """Create the py_trees behaviours of a loaded tree. Raises `TreeError` when a skill cannot be created."""
    pairs: list = []
    diags: list[Diagnostic] = []
    root = _make(spec.root, pairs, diags)
    if root is None:
        raise TreeError(diags or [Diagnostic(spec.root.mark, "the tree could not be built")])
    return BuiltTree(spec=spec, root=root, nodes=[p for p in pairs if p is not None])


def load_and_build(path: str | os.PathLike) -> BuiltTree:
    """`load_tree` then `build_tree`."""
    return build_tree(load_tree(path))


def spec_to_dict(node: NodeSpec) -> dict:
    """The tree as plain data (kinds, names, options, parameters, keys), e.g. for JSON or comparisons."""
    d: dict[str, Any] = {"kind": node.kind, "name": node.name}
    if node.kind == "skill":
        d["skill"] = node.skill
        d["params"] = node.params.model_dump(mode="json") if node.params is not None else None
        d["keys"] = dict(node.keys)
    else:
        d["options"] = {k: (v if not isinstance(v, Status) else v.value) for k, v in node.options.items()}
    if node.include:
        d["include"] = node.include
    if node.children:
        d["children"] = [spec_to_dict(c) for c in node.children]
    return d


__all__ = [
    "BuiltTree",
    "TreeError",
    "build_tree",
    "display_path",
    "import_skill_module",
    "load_and_build",
    "load_tree",
    "load_tree_file",
    "load_tree_text",
    "spec_to_dict",
]

# Older name some callers use.
load_tree_file = load_tree


def spec_to_node_data(node: NodeSpec) -> dict:
    """A node as tree-file data again (includes inlined, keys resolved); `dump_tree` writes it as YAML."""
    if node.kind == "skill":
        body: dict[str, Any] = {}
        if node.name != node.skill:
            body["name"] = node.name
        if node.params is not None:
            body.update(node.params.model_dump(mode="json", include=node.params.model_fields_set))
        body.update(node.keys)
        return {node.skill: body}
    body = {}
    default = _decorator_default_name(node.kind, {k: Y(v, node.mark) for k, v in node.options.items()})
    if node.name != default:
        body["name"] = node.name
    for k, v in node.options.items():
        if v is None or (k == "equals" and v is None):
            continue
        body[k] = v.value if isinstance(v, Status) else v
    if node.category == "composite":
        body["children"] = [spec_to_node_data(c) for c in node.children]
    elif node.children:
        body["child"] = spec_to_node_data(node.children[0])
    return {node.kind: body}


def dump_tree(spec: TreeSpec) -> str:
    """The tree as one YAML file (subtrees inlined, every key absolute) that loads back to the same tree."""
    import yaml

    data: dict[str, Any] = {"name": spec.name}
    if spec.imports:
        data["imports"] = list(spec.imports)
    if spec.control_rate:
        data["control_rate"] = spec.control_rate
    if spec.strategy:
        data["strategy"] = spec.strategy
    data["root"] = spec_to_node_data(spec.root)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
