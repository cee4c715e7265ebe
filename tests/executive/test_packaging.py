"""The package lists every package of the checkout, and installs the trees as `dishwasher_trees`."""

from __future__ import annotations

import tomllib
from pathlib import Path

from executive.cli.common import load_all_skills
from executive.loader import INSTALLED_PREFIX, TREES_PACKAGE, installed_trees, load_tree

ROOT = Path(__file__).resolve().parents[2]


def config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_of_the_checkout_is_listed():
    listed = set(config()["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for top in ("executive", "skills", "robots", "world")
        for p in (ROOT / top).rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"
    assert listed - found == {TREES_PACKAGE}


def test_the_trees_are_installed_as_package_data():
    cfg = config()
    assert cfg["package-dir"][TREES_PACKAGE] == "trees"
    patterns = cfg["package-data"][TREES_PACKAGE]
    shipped = {str(p.relative_to(ROOT / "trees")) for pattern in patterns for p in (ROOT / "trees").glob(pattern)}
    on_disk = {str(p.relative_to(ROOT / "trees")) for p in (ROOT / "trees").rglob("*.yaml")}
    assert shipped == on_disk and "subtrees/pick.yaml" in shipped
    folder = installed_trees()
    assert folder is not None and (folder / "dishwasher_challenge.yaml").is_file()
    load_all_skills()
    assert load_tree(f"{INSTALLED_PREFIX}subtrees/back_out.yaml").name == "back_out"
