"""Segmentation on hand-made label images: touching colours, hulls, broken objects, highlights, specks."""

from __future__ import annotations

import cv2
import numpy as np

from skills.perception.segmentation import SegmentationParams, Segmenter, foot_hidden

NAMES = ["red", "green", "blue"]


def seg(**kw) -> Segmenter:
    return Segmenter(NAMES, SegmentationParams(**kw))


def disc(img, centre, r, label):
    cv2.circle(img, centre, r, int(label), -1)
    return img


def full(inst, shape):
    out = np.zeros(shape, bool)
    x, y, w, h = inst.box
    out[y : y + h, x : x + w] = inst.mask
    return out


def test_touching_objects_of_two_colours_stay_apart():
    labels = np.zeros((120, 160), np.uint8)
    disc(labels, (50, 60), 25, 1)
    disc(labels, (100, 60), 25, 2)  # touches the red disc
    insts = seg().segment(labels)
    assert sorted(i.colour for i in insts) == ["green", "red"]
    masks = {i.colour: full(i, labels.shape) for i in insts}
    assert not (masks["red"] & masks["green"]).any()
    assert not masks["red"][labels == 2].any() and not masks["green"][labels == 1].any()
    assert masks["red"][labels == 1].mean() > 0.99


def test_hull_fills_a_highlight_but_not_a_neighbour():
    labels = np.zeros((120, 160), np.uint8)
    disc(labels, (60, 60), 30, 1)
    labels[50:65, 50:70] = 0  # a highlight the colour ranges missed
    disc(labels, (100, 60), 12, 2)  # a neighbour pressed into the red disc's hull region
    insts = {i.colour: i for i in seg().segment(labels)}
    red = full(insts["red"], labels.shape)
    assert red[50:65, 50:70].all(), "the hull fills the highlight"
    assert not red[labels == 2].any(), "the hull does not take the green neighbour"


def test_an_object_broken_by_a_highlight_band_is_joined_where_no_table_shows():
    labels = np.zeros((120, 160), np.uint8)
    disc(labels, (80, 60), 40, 1)
    labels[55:68, :] = 0  # a bright band across the dish: no colour, no depth (not the bare table)
    joined = seg().segment(labels, bare_table=lambda ys, xs: np.zeros(ys.size, bool))
    assert len(joined) == 1 and full(joined[0], labels.shape)[60, 80]
    apart = seg().segment(labels, bare_table=lambda ys, xs: np.ones(ys.size, bool))
    assert len(apart) == 2, "two parts with bare table between them are two objects"


def test_close_parts_of_one_colour_join_without_depth():
    labels = np.zeros((120, 160), np.uint8)
    cv2.ellipse(labels, (80, 60), (50, 30), 0, 0, 360, 1, 4)  # a thin rim, broken in two places
    labels[58:63, 25:35] = 0
    labels[58:63, 125:135] = 0
    insts = seg().segment(labels)
    assert len(insts) == 1
    assert full(insts[0], labels.shape)[60, 80], "the hull of the joined rim covers the dish"


def test_a_blob_enclosed_by_another_object_is_merged_into_it():
    labels = np.zeros((120, 160), np.uint8)
    disc(labels, (80, 60), 40, 3)  # a blue bowl
    disc(labels, (80, 60), 12, 2)  # its highlight, read as another colour
    insts = seg().segment(labels)
    assert [i.colour for i in insts] == ["blue"]
    assert full(insts[0], labels.shape)[60, 80]


def test_an_object_in_front_of_another_is_not_merged():
    labels = np.zeros((140, 160), np.uint8)
    disc(labels, (80, 50), 40, 1)  # a dish
    labels[60:120, 70:95] = 2  # a glass standing in front of it: its foot is on the table below the dish
    insts = seg().segment(labels)
    assert sorted(i.colour for i in insts) == ["green", "red"]


def test_specks_are_not_objects():
    labels = np.zeros((120, 160), np.uint8)
    rng = np.random.default_rng(0)
    ys, xs = rng.integers(0, 120, 40), rng.integers(0, 160, 40)
    labels[ys, xs] = 2
    assert seg().segment(labels) == []


def test_pixel_counts_match_masks():
    labels = np.zeros((120, 160), np.uint8)
    disc(labels, (60, 60), 20, 1)
    disc(labels, (120, 60), 15, 3)
    for inst in seg().segment(labels):
        assert inst.pixels == np.count_nonzero(inst.mask)
        assert inst.mask.shape == (inst.box[3], inst.box[2])


def test_foot_hidden_by_an_object_in_front():
    labels = np.zeros((120, 160), np.uint8)
    labels[20:60, 40:70] = 3  # a glass standing on the table
    labels[20:60, 100:130] = 3  # another one, behind a green bowl
    disc(labels, (115, 75), 22, 2)
    insts = sorted(seg().segment(labels), key=lambda i: i.box[0])
    glass_free, bowl, glass_behind = insts
    assert (glass_free.colour, bowl.colour, glass_behind.colour) == ("blue", "green", "blue")
    assert not foot_hidden(glass_free, labels)
    assert foot_hidden(glass_behind, labels)
    assert not foot_hidden(bowl, labels)
