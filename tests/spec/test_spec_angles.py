"""The one reader of angular spec values: in rad under ``key`` or in degrees under ``key_deg``.

Every combination: one angle, a list of angles (one per axis), one range of motion, a list of
ranges; each given in rad, in degrees, under both keys (an error) and under neither (the default).
Expected values are exact fractions of π (30° = π/6, 45° = π/4, 90° = π/2).
"""
from __future__ import annotations

import math

import pytest

from nmsgen.errors import SpecError
from nmsgen.spec.checks import Checker

FIELD = "joints[0] (hip)"


def read(entry: dict, key: str, **how):
    return Checker("f.toml").in_radians(entry, FIELD, key, **how)


# -- one angle ----------------------------------------------------------------------------------

def test_one_angle_in_rad():
    assert read({"initial_angle": 0.25}, "initial_angle", item="angle", default=0.0) == 0.25


def test_one_angle_in_degrees():
    assert read({"initial_angle_deg": 30}, "initial_angle", item="angle", default=0.0) == pytest.approx(
        math.pi / 6, rel=1e-15)


def test_one_angle_under_neither_key_is_the_default():
    assert read({}, "initial_angle", item="angle", default=0.0) == 0.0
    assert read({"range": [0, 1]}, "angle", item="angle", default=None) is None


# -- a list of angles, one per axis ---------------------------------------------------------------

def test_angles_per_axis_in_rad():
    assert read({"initial_angle": [0.1, -0.2, 0]}, "initial_angle", item="angle", per_axis=3,
                default=0.0) == [0.1, -0.2, 0.0]


def test_angles_per_axis_in_degrees():
    angles = read({"initial_angle_deg": [90, -45]}, "initial_angle", item="angle", per_axis=2, default=0.0)
    assert angles == pytest.approx([math.pi / 2, -math.pi / 4], rel=1e-15)


def test_angles_per_axis_under_neither_key_are_the_default():
    assert read({}, "initial_angle", item="angle", per_axis=3, default=0.0) == [0.0, 0.0, 0.0]


# -- one range of motion ----------------------------------------------------------------------------

def test_one_range_in_rad():
    assert read({"range": [-1, 2.5]}, "range", item="range") == (-1.0, 2.5)


def test_one_range_in_degrees():
    assert read({"range_deg": [-90, 45]}, "range", item="range") == pytest.approx((-math.pi / 2, math.pi / 4),
                                                                                 rel=1e-15)


def test_one_range_under_neither_key_is_the_default():
    assert read({"initial_angle": 0.1}, "range", item="range") is None


# -- a list of ranges, one per axis -------------------------------------------------------------------

def test_ranges_per_axis_in_rad():
    assert read({"range": [[-1, 1], [0, 2]]}, "range", item="range", per_axis=2) == [(-1.0, 1.0), (0.0, 2.0)]


def test_ranges_per_axis_in_degrees():
    ranges = read({"range_deg": [[-30, 30], [0, 90], [-45, 0]]}, "range", item="range", per_axis=3)
    expected = [(-math.pi / 6, math.pi / 6), (0.0, math.pi / 2), (-math.pi / 4, 0.0)]
    assert len(ranges) == 3
    for got, want in zip(ranges, expected):
        assert got == pytest.approx(want, rel=1e-15)


def test_ranges_per_axis_under_neither_key_are_the_default():
    assert read({}, "range", item="range", per_axis=2) == [None, None]


# -- both keys, and values of the wrong shape -------------------------------------------------------

@pytest.mark.parametrize("key, item, per_axis, rad, deg", [
    ("initial_angle", "angle", None, 0.1, 10),
    ("initial_angle", "angle", 2, [0.1, 0.2], [10, 20]),
    ("range", "range", None, [-1, 1], [-60, 60]),
    ("range", "range", 2, [[-1, 1], [-1, 1]], [[-60, 60], [-60, 60]]),
])
def test_both_keys_are_an_error(key, item, per_axis, rad, deg):
    with pytest.raises(SpecError) as error:
        read({key: rad, f"{key}_deg": deg}, key, item=item, per_axis=per_axis)
    assert str(error.value) == f"f.toml: {FIELD}.{key}: give either '{key}' (rad) or '{key}_deg', not both"


@pytest.mark.parametrize("unit", ["", "_deg"])
def test_a_list_of_the_wrong_length_is_an_error(unit):
    with pytest.raises(SpecError) as error:
        read({f"initial_angle{unit}": [1, 2]}, "initial_angle", item="angle", per_axis=3, default=0.0)
    assert str(error.value) == (f"f.toml: {FIELD}.initial_angle{unit}: must list 3 angles, one per axis, "
                                "got [1, 2]")
    with pytest.raises(SpecError) as error:
        read({f"range{unit}": [[0, 1]]}, "range", item="range", per_axis=2)
    assert str(error.value) == f"f.toml: {FIELD}.range{unit}: must list 2 [minimum, maximum] pairs, one per axis"


def test_an_item_of_a_list_is_named_by_its_index():
    with pytest.raises(SpecError) as error:
        read({"initial_angle_deg": [10, "x"]}, "initial_angle", item="angle", per_axis=2, default=0.0)
    assert str(error.value) == f"f.toml: {FIELD}.initial_angle_deg[1]: must be a number, got a string"
    with pytest.raises(SpecError) as error:
        read({"range": [[-1, 1], [1, -1]]}, "range", item="range", per_axis=2)
    assert str(error.value) == f"f.toml: {FIELD}.range[1]: minimum (1) must be less than maximum (-1)"


def test_the_angle_rule_applies_in_rad_whatever_the_unit():
    """|angle| <= 100 rad (the angle rule of nmsgen.parameters): 6000° = 104.7 rad is refused."""
    assert read({"initial_angle_deg": 5000}, "initial_angle", item="angle") == pytest.approx(
        5000 * math.pi / 180, rel=1e-15)
    with pytest.raises(SpecError, match=r"initial_angle_deg: angle must be at most 100 rad in magnitude, got 104\.7"):
        read({"initial_angle_deg": 6000}, "initial_angle", item="angle")
    with pytest.raises(SpecError, match=r"range_deg\[1\]: angle must be at most 100 rad in magnitude"):
        read({"range_deg": [0, 6000]}, "range", item="range")
