"""Placing footprints: tableware is not put down on tableware placed before, but for a plate centred on a bowl in
a rack."""

from __future__ import annotations

import math

from robots.body import Region
from skills.placing import held_object, spots


def _held(cls: str, radius: float):
    grasp = {"closing": [0.0, 1.0, 0.0], "position": [0.0, 0.0, 0.9], "hold_depth": 0.04}
    return held_object(grasp, {"class": cls, "centroid": [0.0, radius - 0.01, 0.9], "radius": radius}, 0.01)


def test_a_bowl_is_not_put_on_a_plate_in_a_tray_but_may_be_in_a_rack_and_cutlery_may_lie_close():
    tray = Region(center=(0.5, 0.0, 0.9), size=(0.4, 0.3, 0.05))
    rack = Region(center=(0.5, 0.0, 0.3), size=(0.4, 0.3, 0.12))
    bowl = _held("bowl", 0.08)
    assert bowl.kind == "tableware" and bowl.radius == 0.08
    plate = [0.38, 0.0, 0.1]
    free = spots(tray, bowl, 0.0, [], (0.0, 0.0))
    after = spots(tray, bowl, 0.0, [plate], (0.0, 0.0))
    assert after and len(after) < len(free)
    assert all(math.dist(s.centre, plate[:2]) >= plate[2] + bowl.radius - 1e-9 for s in after)
    assert any(math.dist(s.centre, plate[:2]) < plate[2] + bowl.radius for s in free)
    # no room left beside a plate that fills the tray, nor in a rack: a bowl does not go onto a plate wider than
    # itself; a rack deep enough holds a plate centred on a bowl, resting on its rim
    assert not spots(tray, bowl, 0.0, [[0.5, 0.0, 0.2]], (0.0, 0.0))
    assert not spots(rack, bowl, 0.0, [[0.5, 0.0, 0.2, False, 0.3]], (0.0, 0.0))
    on_bowl = spots(rack, _held("dish", 0.12), 0.0, [[0.5, 0.0, 0.08, False, 0.3]], (0.0, 0.0))
    assert on_bowl and all(s.on_top and math.dist(s.centre, (0.5, 0.0)) < 0.02 for s in on_bowl)
    fork = held_object(
        {"closing": [0.0, 1.0, 0.0], "position": [0.0, 0.0, 0.9], "hold_depth": 0.03},
        {"class": "cutlery", "centroid": [0.0, 0.0, 0.9], "length": 0.18, "width": 0.02, "axis": [1.0, 0.0]},
        0.01,
    )
    assert fork.kind == "cutlery" and fork.radius == 0.0
    assert len(spots(tray, fork, 0.0, [[0.5, 0.0, 0.0]], (0.0, 0.0))) == len(spots(tray, fork, 0.0, [], (0.0, 0.0)))


def test_in_a_rack_a_plate_goes_beside_a_bowl_before_onto_it():
    rack = Region(center=(0.15, -1.15, 0.22), size=(0.53, 0.49, 0.12))  # the default lower rack
    bowl = [0.25, -1.2, 0.08, False, 0.3]  # its rim 0.3 m up: a plate may be stacked on it
    plate = _held("dish", 0.12)
    ranked = spots(rack, plate, 0.0, [bowl], (0.8, -1.2), spacing=0.03)
    gap = [math.dist(s.centre, bowl[:2]) - bowl[2] - plate.radius for s in ranked]
    assert gap[0] >= 0.0  # the best spot, though farther from the robot, leaves the bowl free
    assert min(gap) < 0.0  # spots on the bowl remain, ranked last, for a rack with no room beside it
    assert [s.on_top for s in ranked] == [g < 0.0 for g in gap]
    overlapping = [i for i, g in enumerate(gap) if g < 0.0]
    assert overlapping[0] > max(i for i, g in enumerate(gap) if g >= 0.0)
