"""YAML with positions: read an input file safely and parse it into values that remember file, line and column.

Every YAML file the product reads (trees, and through `world.scenario` the scenarios, fault files and
rulebooks) goes through here, so every one gets the same limits:

- `read_source` reads only a regular file (never a directory, a FIFO, a device or a symlink loop), at most
  `MAX_FILE_BYTES`, as UTF-8; a non-UTF-8 byte is reported at its line and column.
- `parse_yaml` builds `Y` values (a scalar, a list or a string-keyed mapping, each with its mark) from PyYAML's
  event stream, without recursion: nesting deeper than `MAX_DEPTH` levels, more than `MAX_VALUES` values once
  aliases are expanded (an "alias bomb"), recursive or undefined aliases, duplicate keys (with the line of the
  first), keys that are not names, a second document, YAML tags other than the plain types, and values that
  cannot be read (an integer of more than 4300 digits, `!!int twelve`) are diagnostics at their place.
  Aliases share the value they point to, so expansion costs no memory; `MAX_VALUES` bounds the work of any walk.
"""

from __future__ import annotations

import errno
import os
import stat
from dataclasses import dataclass, field
from typing import Any

import yaml
from yaml.resolver import Resolver

from executive.errors import Diagnostic, Mark

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MAX_FILE_BYTES = 1 << 20  # 1 MiB: the challenge tree is 6 kB, a scenario 3 kB
MAX_DEPTH = 200
MAX_VALUES = 50_000  # once aliases are expanded; the challenge tree has 700
MAX_DIAGNOSTICS = 100  # per file: after that many, stop (the rest is usually the same mistake again)
_MAX_DEPTH = MAX_DEPTH  # older names
_MAX_NODES = MAX_VALUES
_TAG = "tag:yaml.org,2002:"
_MERGE_TAG = _TAG + "merge"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null")}
_MAP_TAGS = {None, "!", _TAG + "map"}
_SEQ_TAGS = {None, "!", _TAG + "seq"}


@dataclass
class Y:
    """A YAML value with its position. `value` is a python scalar, a list of Y, or a dict str -> Y."""

    value: Any
    mark: Mark
    key_marks: dict[str, Mark] = field(default_factory=dict)  # mappings only: where each key is written

    @property
    def is_map(self) -> bool:
        return isinstance(self.value, dict)

    @property
    def is_seq(self) -> bool:
        return isinstance(self.value, list)

    @property
    def is_scalar(self) -> bool:
        return not isinstance(self.value, dict | list)

    def key_mark(self, key: str) -> Mark:
        """Where `key` is written in this mapping (the mapping's own mark if absent)."""
        return self.key_marks.get(key, self.mark)

    def plain(self) -> Any:
        """The python value without positions (aliases become shared python objects, as PyYAML makes them)."""
        return _plain(self, {})

    def at(self, path: tuple) -> Y:
        """The deepest sub-value along `path` (keys / indices); stops where the path leaves the data."""
        node = self
        for step in path:
            in_map = isinstance(node.value, dict) and isinstance(step, str) and step in node.value
            in_list = isinstance(node.value, list) and isinstance(step, int) and 0 <= step < len(node.value)
            if in_map or in_list:
                node = node.value[step]
            else:
                break
        return node


def _plain(y: Y, memo: dict[int, Any]) -> Any:
    got = memo.get(id(y))
    if got is not None:
        return got
    if isinstance(y.value, dict):
        out: Any = {}
        memo[id(y)] = out
        for k, v in y.value.items():
            out[k] = _plain(v, memo)
        return out
    if isinstance(y.value, list):
        out = []
        memo[id(y)] = out
        out.extend(_plain(v, memo) for v in y.value)
        return out
    return y.value


def describe(y: Y) -> str:
    """A short description of a value's YAML type, for messages."""
    if y.is_map:
        return "a mapping"
    if y.is_seq:
        return "a list"
    v = y.value
    if v is None:
        return "nothing (null)"
    if isinstance(v, bool):
        return f"the boolean {str(v).lower()}"
    if isinstance(v, int | float):
        text = str(v)
        return f"the number {text if len(text) <= 40 else text[:20] + '…'}"
    if isinstance(v, str):
        text = repr(v)
        return f"the string {text if len(text) <= 80 else text[:60] + '…'}"
    return f"{type(v).__name__} {v!r}"


def _mark(file: str, m: Any) -> Mark:
    if m is None:
        return Mark(file, 1, 1)
    return Mark(file, int(m.line) + 1, int(m.column) + 1)


def position_of(text: str, index: int) -> tuple[int, int]:
    """(line, column), 1-based, of the character at `index` of `text`."""
    index = max(0, min(index, len(text)))
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


class _Abort(Exception):
    """Stop building: the document is past a limit, or has too many problems."""


@dataclass
class _Frame:
    y: Y
    anchor: str | None
    size: int = 1
    key: Any = None  # mappings: the key waiting for its value (None: the next value is a key)
    key_mark: Mark | None = None
    skip_value: bool = False  # the key was bad: drop its value
    merges: list[Y] = field(default_factory=list)
    merge_next: bool = False


class _Builder:
    """Y values from PyYAML events, without recursion, with the limits of the module docstring."""

    def __init__(self, text: str, file: str, diagnostics: list[Diagnostic]):
        self.text = text
        self.file = file
        self.diags = diagnostics
        self.start = len(diagnostics)
        self.resolver = Resolver()
        self.constructor = yaml.constructor.SafeConstructor()
        self.anchors: dict[str, tuple[Y, int]] = {}
        self.open_anchors: set[str] = set()
        self.count = 0
        self.stack: list[_Frame] = []
        self.root: Y | None = None
        self.documents = 0
        self.plain_cache: dict[str, tuple[Any]] = {}  # plain scalar text -> (its value,), for values read fine

    def error(self, mark: Mark, message: str, hint: str = "", fatal: bool = False) -> None:
        self.diags.append(Diagnostic(mark, message, hint, code="yaml"))
        if fatal:
            raise _Abort
        if len(self.diags) - self.start >= MAX_DIAGNOSTICS:
            self.diags.append(
                Diagnostic(mark, f"more than {MAX_DIAGNOSTICS} problems in this file; stopped here", code="yaml")
            )
            raise _Abort

    def build(self) -> Y | None:
        try:
            for event in yaml.parse(self.text, Loader=_Loader):
                self.event(event)
        except _Abort:
            return None
        return self.root

    def event(self, ev: yaml.Event) -> None:
        if isinstance(ev, yaml.ScalarEvent):
            y = self.scalar(ev)
            self.count_values(1, ev)
            self.register(ev.anchor, y, 1)
            self.add(y, 1, ev)
        elif isinstance(ev, yaml.AliasEvent):
            self.alias(ev)
        elif isinstance(ev, yaml.SequenceStartEvent | yaml.MappingStartEvent):
            mark = _mark(self.file, ev.start_mark)
            if len(self.stack) >= MAX_DEPTH:
                self.error(
                    mark,
                    f"nesting deeper than {MAX_DEPTH} levels",
                    "split the file (a tree: with `include`)",
                    fatal=True,
                )
            is_map = isinstance(ev, yaml.MappingStartEvent)
            if ev.tag not in (_MAP_TAGS if is_map else _SEQ_TAGS):
                self.error(mark, f"the YAML tag `{ev.tag}` is not supported here", "remove the tag")
            self.count_values(1, ev)
            if ev.anchor is not None:
                self.open_anchors.add(ev.anchor)
            self.stack.append(_Frame(Y({} if is_map else [], mark), ev.anchor))
        elif isinstance(ev, yaml.SequenceEndEvent | yaml.MappingEndEvent):
            frame = self.stack.pop()
            if frame.merges:
                self.merge(frame)
            if frame.anchor is not None:
                self.open_anchors.discard(frame.anchor)
            self.register(frame.anchor, frame.y, frame.size)
            self.add(frame.y, frame.size, ev)
        elif isinstance(ev, yaml.DocumentStartEvent):
            self.documents += 1
            if self.documents > 1:
                self.error(
                    _mark(self.file, ev.start_mark),
                    "a second YAML document (`---`) in the file",
                    "keep one document per file",
                    fatal=True,
                )

    def count_values(self, n: int, ev: yaml.Event) -> None:
        self.count += n
        if self.count > MAX_VALUES:
            self.error(
                _mark(self.file, ev.start_mark),
                f"the file expands to more than {MAX_VALUES} YAML values",
                "aliases (`*name`) are expanded; do not nest them exponentially",
                fatal=True,
            )

    def register(self, anchor: str | None, y: Y, size: int) -> None:
        if anchor is not None:
            self.anchors[anchor] = (y, size)

    def alias(self, ev: yaml.AliasEvent) -> None:
        mark = _mark(self.file, ev.start_mark)
        if ev.anchor in self.open_anchors:
            self.error(mark, "recursive alias: a value contains itself", "remove the self-referencing `*alias`")
            self.add(None, 0, ev)
            return
        got = self.anchors.get(ev.anchor)
        if got is None:
            self.error(mark, f"undefined alias `*{ev.anchor}`", f"define it first with `&{ev.anchor}`")
            self.add(None, 0, ev)
            return
        y, size = got
        self.count_values(size, ev)
        self.add(y, size, ev)

    def scalar(self, ev: yaml.ScalarEvent) -> Y | None:
        mark = _mark(self.file, ev.start_mark)
        value = ev.value
        tag = ev.tag
        if tag is None and not ev.implicit[0]:  # quoted: a string
            return Y(value, mark)
        if tag is None and len(value) <= 64:  # plain and short: the same text reads the same way every time
            got = self.plain_cache.get(value)
            if got is not None:
                return Y(got[0], mark)
        if tag is None or tag == "!":
            tag = self.resolver.resolve(yaml.ScalarNode, value, ev.implicit)
        if tag == _MERGE_TAG:
            return Y(_Merge, mark)
        if tag in (_TAG + "timestamp", _TAG + "value") and ev.tag is None:
            return Y(value, mark)  # dates and a bare `=`: keep the text as written
        if tag == _TAG + "str":
            if ev.tag is None and len(value) <= 64:
                self.plain_cache[value] = (value,)
            return Y(value, mark)
        if tag == _TAG + "binary":
            self.error(mark, "binary values are not supported here", "use a plain string")
            return None
        if tag not in _SCALAR_TAGS:
            self.error(mark, f"the YAML tag `{ev.tag}` is not supported here", "remove the tag, or quote the value")
            return None
        node = yaml.ScalarNode(tag, value, ev.start_mark, ev.end_mark, ev.style)
        try:
            got = self.constructor.construct_object(node, deep=True)
        except ValueError as exc:
            if "digits" in str(exc):
                self.error(mark, "this number has more than 4300 digits", "write a smaller number")
            else:
                self.error(mark, f"cannot read `{_short(value)}` as {tag.rsplit(':', 1)[-1]}", "quote it, or fix it")
            return None
        except Exception as exc:  # noqa: BLE001 - a constructor of PyYAML failing on odd text (e.g. `!!bool maybe`)
            what = getattr(exc, "problem", None) or type(exc).__name__
            self.error(mark, f"cannot read `{_short(value)}` as {tag.rsplit(':', 1)[-1]} ({what})", "quote it")
            return None
        if ev.tag is None and len(value) <= 64:
            self.plain_cache[value] = (got,)
        return Y(got, mark)

    def add(self, y: Y | None, size: int, ev: yaml.Event) -> None:
        """Put a finished value into the collection being built (or make it the document)."""
        if not self.stack:
            if self.root is None and y is not None:
                self.root = y
            return
        parent = self.stack[-1]
        parent.size += size
        if parent.y.is_seq:
            if y is not None and y.value is not _Merge:
                parent.y.value.append(y)
            elif y is not None:
                self.error(y.mark, "`<<` merges mappings; it is not a value", "quote it: '<<'")
            return
        if parent.key is None and not parent.skip_value and not parent.merge_next:
            self.key(parent, y, ev)
            return
        # a value
        if parent.merge_next:
            parent.merge_next = False
            if y is None:
                return
            sources = y.value if y.is_seq else [y]
            for src in sources:
                if src.is_map:
                    parent.merges.append(src)
                else:
                    self.error(src.mark, "`<<` merges only mappings")
            return
        key, kmark, skip = parent.key, parent.key_mark, parent.skip_value
        parent.key, parent.key_mark, parent.skip_value = None, None, False
        if skip or y is None:
            return
        if y.value is _Merge:
            self.error(y.mark, "`<<` merges mappings; it is not a value", "quote it: '<<'")
            return
        out = parent.y.value
        if key in out:
            first = parent.y.key_marks[key]
            self.error(
                kmark,
                f"duplicate key `{_short(key)}` (first at line {first.line})",
                "YAML keeps only the last one; remove or rename one of them",
            )
            return
        out[key] = y
        parent.y.key_marks[key] = kmark

    def key(self, parent: _Frame, y: Y | None, ev: yaml.Event) -> None:
        kmark = _mark(self.file, ev.start_mark) if y is None else y.mark
        if y is None:
            parent.skip_value = True
            return
        if y.value is _Merge:
            parent.merge_next = True
            return
        if not y.is_scalar:
            self.error(y.mark, "a key must be a plain name, not a list or a mapping")
            parent.skip_value = True
            return
        key = y.value
        if not isinstance(key, str):
            if key is None or isinstance(key, bool):
                text = _source_text(self.text, y.mark)
                self.error(
                    kmark,
                    f"the key {text!r} is not a name (YAML reads it as {key!r})",
                    f'quote it: "{text}"',
                )
                parent.skip_value = True
                return
            key = _source_text(self.text, y.mark) or str(key)
        parent.key, parent.key_mark = key, kmark

    def merge(self, frame: _Frame) -> None:
        out, marks = frame.y.value, frame.y.key_marks
        for src in frame.merges:
            for k, v in src.value.items():
                if k not in out:
                    out[k] = v
                    marks[k] = src.key_mark(k)


class _MergeMarker:
    def __repr__(self) -> str:
        return "<<"


_Merge = _MergeMarker()


def _short(value: Any, n: int = 60) -> str:
    text = str(value)
    return text if len(text) <= n else text[: n - 1] + "…"


def _source_text(text: str, mark: Mark) -> str:
    """The plain scalar written at `mark` (up to `:`, `,`, `}` or the end of the line), for messages."""
    lines = text.split("\n", mark.line)[mark.line - 1 : mark.line]
    if not lines:
        return ""
    rest = lines[0][mark.column - 1 :]
    for stop in (": ", ":\t", ",", "}", "]", " #"):
        cut = rest.find(stop)
        if cut >= 0:
            rest = rest[:cut]
    return _short(rest.rstrip(":").strip())


def parse_yaml(text: str, file: str, diagnostics: list[Diagnostic], empty_hint: str = "") -> Y | None:
    """Parse one YAML document into a `Y`; problems go to `diagnostics` (returns None on failure)."""
    builder = _Builder(text, file, diagnostics)
    try:
        y = builder.build()
    except yaml.reader.ReaderError as exc:
        diagnostics.append(_reader_diagnostic(exc, text, file))
        return None
    except yaml.MarkedYAMLError as exc:
        diagnostics.append(_syntax_diagnostic(exc, text, file))
        return None
    except yaml.YAMLError as exc:
        diagnostics.append(Diagnostic(Mark(file, 1, 1), f"YAML error: {_short(exc, 200)}", code="yaml"))
        return None
    if y is None and len(diagnostics) == builder.start:
        first = _first_line(text)
        diagnostics.append(
            Diagnostic(
                Mark(file, first, 1),
                "the file is empty" if builder.documents == 0 or not text.strip() else "the document is empty",
                empty_hint or "a tree file needs at least `root:`",
                code="yaml",
            )
        )
    return y


def _first_line(text: str) -> int:
    for i, line in enumerate(text.split("\n"), start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            return i
    return 1


def _reader_diagnostic(exc: yaml.reader.ReaderError, text: str, file: str) -> Diagnostic:
    """A character YAML does not allow (a control character, say), at its line and column."""
    # the C parser counts the position in UTF-8 bytes of the text, the Python one in characters
    pos = int(getattr(exc, "position", 0) or 0)
    if _Loader is not yaml.SafeLoader:
        pos = len(text.encode("utf-8")[:pos].decode("utf-8", errors="ignore"))
    line, col = position_of(text, pos)
    char = exc.character
    code = f"#x{ord(char):04x}" if isinstance(char, str) else f"#x{char:04x}" if isinstance(char, int) else "?"
    return Diagnostic(
        Mark(file, line, col),
        f"a character YAML does not allow ({code}, a control character)",
        "remove it; write it as an escape (\\x07) inside double quotes if it belongs in a string",
        code="yaml",
    )


def _syntax_diagnostic(exc: yaml.MarkedYAMLError, text: str, file: str) -> Diagnostic:
    m = exc.problem_mark or exc.context_mark
    problem = exc.problem or str(exc)
    if exc.context:
        problem = f"{problem} ({exc.context}"
        if exc.context_mark is not None and exc.context_mark is not m:
            problem += f" at line {exc.context_mark.line + 1}"
        problem += ")"
    char = ""
    if m is not None:
        lines = text.splitlines()
        if 0 <= m.line < len(lines) and 0 <= m.column < len(lines[m.line]):
            char = lines[m.line][m.column]
    return Diagnostic(_mark(file, m), f"YAML syntax error: {problem}", _syntax_hint(problem, char), code="yaml")


def _syntax_hint(problem: str, char: str = "") -> str:
    p = problem.lower()
    if "tab" in p or char == "\t":
        return "YAML indents with spaces, never tabs"
    if "mapping values are not allowed" in p:
        return "a value containing `: ` must be quoted, or a key is mis-indented"
    if "expected <block end>" in p or "indentation" in p:
        return "check the indentation of this line against the lines above"
    if "found character" in p:
        return "quote values that start with special characters such as `@`, `%` or a backtick"
    return "check the line above as well: YAML often notices a mistake one line late"


_NOT_A_FILE = {
    stat.S_IFDIR: "a directory",
    stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
}


def _os_problem(exc: OSError | ValueError) -> str:
    if isinstance(exc, ValueError):
        return "the path contains a NUL character"
    return {
        errno.ENOENT: "file not found",
        errno.ELOOP: "a symlink loop: the path's links point at each other",
        errno.ENAMETOOLONG: "the path is too long",
        errno.ENOTDIR: "a part of the path is a file, not a folder",
        errno.EACCES: "permission denied",
    }.get(exc.errno, f"cannot read the file: {exc.strerror or exc}")


def file_problem(path: str | os.PathLike) -> str:
    """Why `path` cannot be read as an input file ('' when it is a regular file within the size limit)."""
    try:
        st = os.stat(path)
    except (OSError, ValueError) as exc:
        return _os_problem(exc)
    kind = stat.S_IFMT(st.st_mode)
    if kind != stat.S_IFREG:
        return f"this is {_NOT_A_FILE.get(kind, 'not a regular file')}, not a file"
    if st.st_size > MAX_FILE_BYTES:
        return f"the file is {st.st_size:,} bytes; input files are at most {MAX_FILE_BYTES:,} bytes"
    return ""


def read_bytes(path: str | os.PathLike) -> tuple[bytes | None, str]:
    """The bytes of a regular file of at most MAX_FILE_BYTES, or (None, why not). Never blocks on a FIFO."""
    problem = file_problem(path)
    if problem:
        return None, problem
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except (OSError, ValueError) as exc:
        return None, _os_problem(exc)
    try:
        st = os.fstat(fd)  # what was opened, in case the path changed since the stat
        if not stat.S_ISREG(st.st_mode):
            return None, f"this is {_NOT_A_FILE.get(stat.S_IFMT(st.st_mode), 'not a regular file')}, not a file"
        chunks, size = [], 0
        while size <= MAX_FILE_BYTES:
            chunk = os.read(fd, min(1 << 16, MAX_FILE_BYTES + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > MAX_FILE_BYTES:
            return None, f"the file is over {MAX_FILE_BYTES:,} bytes, the limit for input files"
        return b"".join(chunks), ""
    except OSError as exc:
        return None, _os_problem(exc)
    finally:
        os.close(fd)


def decode_text(raw: bytes, name: str, diagnostics: list[Diagnostic]) -> str | None:
    """UTF-8 text (a BOM is dropped); a byte that is not UTF-8 becomes a diagnostic at its line and column."""
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        diagnostics.append(
            Diagnostic(Mark(name, 1, 1), "the file is UTF-16 text, not UTF-8", "save it as UTF-8", code="file")
        )
        return None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        start_of_line = raw.rfind(b"\n", 0, exc.start) + 1
        col = len(raw[start_of_line : exc.start].decode("utf-8", errors="replace")) + 1
        diagnostics.append(
            Diagnostic(
                Mark(name, line, col),
                f"the file is not UTF-8 text: byte 0x{raw[exc.start]:02x} cannot be read",
                "save it as UTF-8",
                code="file",
            )
        )
        return None


def read_source(path: str, diagnostics: list[Diagnostic], display: str | None = None) -> str | None:
    """Read an input file as UTF-8 text (see `read_bytes`); any problem becomes a diagnostic."""
    name = display or str(path)
    raw, problem = read_bytes(path)
    if raw is None:
        diagnostics.append(Diagnostic(Mark(name, 1, 1), problem, code="file"))
        return None
    return decode_text(raw, name, diagnostics)
