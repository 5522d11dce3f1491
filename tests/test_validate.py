"""edqd._validate: the type checks behind every config dataclass, on a dataclass of its own. A field's annotation
says what is allowed; a wrong value raises the given error naming the section, the field, the value and the
allowed type in words; a good one is stored converted (an int as float, a list as tuple)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from edqd._validate import ConfigFileError, check_types, describe


class RefusedError(ValueError):
    pass


@dataclass(frozen=True)
class Sample:
    count: int = 1
    scale: float = 1.0
    on: bool = False
    name: str = "x"
    limit: float | None = None
    box: tuple[float, float] = (0.0, 0.0)
    counts: tuple[int, ...] = (1,)

    def __post_init__(self):
        check_types(self, "sample", RefusedError)


def test_good_values_are_stored_converted():
    s = Sample(count=3, scale=2, limit=5, box=[1, 2.5], counts=[4, 5, 6])
    assert (s.scale, s.limit, s.box, s.counts) == (2.0, 5.0, (1.0, 2.5), (4, 5, 6))
    assert type(s.scale) is float
    assert type(s.box) is tuple
    assert type(s.box[0]) is float
    assert Sample(limit=None).limit is None


@pytest.mark.parametrize(("field", "value", "allowed"), [
    ("count", 2.5, "an integer"),
    ("count", True, "an integer"),  # a bool is not a number here
    ("count", "3", "an integer"),
    ("scale", math.inf, "a finite number"),
    ("scale", math.nan, "a finite number"),
    ("scale", 10**400, "a finite number"),  # an int beyond the float range
    ("on", 1, "true or false"),
    ("name", 1, "a string"),
    ("limit", "big", "a finite number or null"),
    ("box", [1.0], r"a list of 2: \[a finite number, a finite number\]"),
    ("box", 1.0, r"a list of 2: \[a finite number, a finite number\]"),
    ("counts", [1, 2.5], "a list of integers"),
])
def test_a_wrong_value_names_the_section_the_field_the_value_and_what_is_allowed(field, value, allowed):
    with pytest.raises(RefusedError, match=rf"^sample\.{field}: got .*, allowed: {allowed}$"):
        Sample(**{field: value})


def test_skipped_fields_are_left_unchecked():
    @dataclass(frozen=True)
    class Loose:
        count: int = 1
        free: int = 0

        def __post_init__(self):
            check_types(self, "loose", RefusedError, skip=("free",))

    assert Loose(free="anything").free == "anything"
    with pytest.raises(RefusedError, match=r"loose\.count"):
        Loose(count="anything")


def test_describe_puts_an_annotation_in_words():
    assert describe("int") == "an integer"
    assert describe("tuple[float, ...]") == "a list of finite numbers"
    assert describe("tuple[int, tuple[float, float]]") == (
        "a list of 2: [an integer, a list of 2: [a finite number, a finite number]]")
    assert describe("str | None") == "a string or null"


def test_a_config_file_error_is_a_value_error():
    assert issubclass(ConfigFileError, ValueError)
