"""Mutation testing of the modules whose logic the unit tests must pin down (`make mutate`; not in `make test`).

Each module is mutated on its own, with mutmut, in a copy of the working tree under build/mutate/<name>/, and
each of its mutants is judged by that module's fast unit tests only (mutmut runs, of those, the tests that
reach the mutated function). The score is killed / (killed + survived); a mutant that times out counts as
killed, one that no selected test reaches ("no tests") as survived.

    python tools/mutate.py                      # every module
    python tools/mutate.py select verify        # some of them
    python tools/mutate.py --head               # the last commit instead of the working tree
    python tools/mutate.py --list               # the modules and their tests

Prints one line per module and writes build/mutate/summary.json; the survivors of a module are listed by
`mutmut results` and shown by `mutmut show NAME`, run in build/mutate/<name>/.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "build" / "mutate"
PACKAGES = ("executive", "skills", "robots", "world")

# name -> (the module, the fast unit tests that must kill its mutants)
MODULES: dict[str, tuple[str, list[str]]] = {
    "select": ("skills/select.py", ["tests/skills/test_select.py"]),
    "classify": ("skills/perception/classify.py", ["tests/perception/test_perception_classify.py"]),
    "verify": ("skills/verify.py", ["tests/skills/test_verify.py"]),
    "validation": ("executive/validation.py", ["tests/executive/test_executive_validation.py"]),
    "scoring": ("world/scoring.py", ["tests/world/test_scoring.py"]),
    "rulebook": ("world/rulebook.py", ["tests/world/test_scoring.py"]),
    "referee": ("world/referee.py", ["tests/world/test_referee.py"]),
}

KILLED = {"killed", "timeout", "segfault", "suspicious"}
SURVIVED = {"survived", "no tests"}


def _toml_list(values: list[str]) -> str:
    return "[" + ", ".join(json.dumps(v) for v in values) + "]"


def prepare(name: str, head: bool = False) -> Path:
    """A fresh copy of the working tree's files (with `head`, of the last commit's), with a mutmut section for
    `name`."""
    module, tests = MODULES[name]
    work = OUT / name
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    if head:
        archive = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(work)], input=archive, check=True)
    else:
        files = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT,
            check=True,
            capture_output=True,
        ).stdout.split(b"\0")
        for raw in files:
            rel = raw.decode()
            src = ROOT / rel
            if not rel or not src.is_file():
                continue
            dst = work / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    package = module.split("/")[0]
    others = [p + "/" for p in PACKAGES if p != package] + ["trees/", "faults/"]
    section = f"""

[tool.mutmut]
source_paths = [{json.dumps(package + "/")}]
only_mutate = [{json.dumps(module)}]
also_copy = {_toml_list(others)}
pytest_add_cli_args_test_selection = {_toml_list(tests)}
pytest_add_cli_args = ["-p", "no:cacheprovider", "-p", "no:randomly", "-q"]
use_git_change_detection = false
"""
    with (work / "pyproject.toml").open("a", encoding="utf-8") as f:
        f.write(section)
    return work


def run(name: str, children: int, head: bool = False) -> dict:
    work = prepare(name, head)
    mutmut = Path(sys.executable).with_name("mutmut")
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    log = OUT / f"{name}.log"
    with log.open("w", encoding="utf-8") as out:
        subprocess.run([str(mutmut), "run", "--max-children", str(children)], cwd=work, env=env, stdout=out, stderr=out)
    stats = collect(work)
    stats["module"] = MODULES[name][0]
    stats["tests"] = MODULES[name][1]
    return stats


def collect(work: Path) -> dict:
    """Counts and survivors from mutmut's result listing."""
    mutmut = Path(sys.executable).with_name("mutmut")
    listing = subprocess.run(
        [str(mutmut), "results", "--all", "true"], cwd=work, capture_output=True, text=True, check=False
    ).stdout
    counts: dict[str, int] = {}
    survivors = []
    for line in listing.splitlines():
        if ":" not in line:
            continue
        mutant, status = (s.strip() for s in line.rsplit(":", 1))
        counts[status] = counts.get(status, 0) + 1
        if status in SURVIVED:
            survivors.append(mutant)
    killed = sum(n for s, n in counts.items() if s in KILLED)
    survived = sum(n for s, n in counts.items() if s in SURVIVED)
    total = killed + survived
    return {
        "counts": counts,
        "killed": killed,
        "survived": survived,
        "score": round(killed / total, 4) if total else None,
        "survivors": survivors,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help=f"which modules (default all: {', '.join(MODULES)})")
    ap.add_argument("--children", type=int, default=2, help="parallel mutant runs (default 2)")
    ap.add_argument("--head", action="store_true", help="mutate the last commit, not the working tree")
    ap.add_argument("--list", action="store_true", help="list the modules and their tests")
    args = ap.parse_args(argv)
    if args.list:
        for name, (module, tests) in MODULES.items():
            print(f"{name:12} {module:34} {' '.join(tests)}")
        return 0
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        print(f"unknown module(s) {', '.join(unknown)}; known: {', '.join(MODULES)}", file=sys.stderr)
        return 2
    summary_path = OUT / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    for name in args.modules or list(MODULES):
        stats = run(name, args.children, args.head)
        summary[name] = stats
        score = "n/a" if stats["score"] is None else f"{100 * stats['score']:.1f} %"
        print(f"{name:12} {stats['module']:34} killed {stats['killed']:4}  survived {stats['survived']:4}  {score}")
        summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
