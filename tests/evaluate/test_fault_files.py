"""The example fault files in faults/ are valid fault specs of the world (world/faults.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from world import faults

FAULT_DIR = Path(__file__).resolve().parents[2] / "faults"


@pytest.mark.parametrize("path", sorted(FAULT_DIR.glob("*.yaml")), ids=lambda p: p.name)
def test_example_fault_file_loads(path):
    spec = faults.load_faults(path)
    assert spec is not None and spec != faults.FaultsSpec(), f"{path.name} injects nothing"


def test_slip20_is_twenty_percent_on_every_class():
    spec = faults.load_faults(FAULT_DIR / "slip20.yaml")
    assert spec.grasp_slip == {c: 0.2 for c in faults.CLASS_NAMES}
    assert spec.frame_dropout == 0 and spec.nudge is None and spec.blocked_rack is None


def test_everything_turns_on_every_fault():
    spec = faults.load_faults(FAULT_DIR / "everything.yaml")
    for name in faults.FaultsSpec.model_fields:
        assert getattr(spec, name), f"everything.yaml leaves {name} off"
