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


def test_every_config_check_raises_the_one_config_error():
    """Issue 36: one ConfigError (edqd._validate), under the names callers import it by."""
    from edqd import config, workflow
    from edqd._validate import ConfigError
    from edqd.evo import EvoConfigError
    from edqd.sim import ConfigError as SimConfigError

    assert issubclass(ConfigError, ValueError)
    for name in (ConfigFileError, EvoConfigError, SimConfigError, config.ConfigFileError,
                 workflow.WorkflowConfigError):
        assert name is ConfigError


@pytest.mark.parametrize(("build", "message"), [
    ("sim", "sim.n_robots: got 0, allowed: an integer in [1, 100000]"),
    ("evo", "evo.n_bins: got 1, allowed: an integer in [2, 1000]"),
    ("run", "run.lifetime: got 1, allowed: an integer in [2, 1000000]"),
])
def test_the_range_checks_of_sim_evo_and_run_word_their_errors_alike(build, message):
    from edqd._validate import ConfigError
    from edqd.config import RunConfig
    from edqd.evo import EvoConfig
    from edqd.sim import SimConfig

    make = {"sim": lambda: SimConfig(n_robots=0).validate(), "evo": lambda: EvoConfig(n_bins=1),
            "run": lambda: RunConfig(lifetime=1)}[build]
    with pytest.raises(ConfigError) as e:
        make()
    assert str(e.value) == message


def test_field_check_names_the_section_the_field_its_value_and_what_is_allowed():
    from edqd._validate import ConfigError, field_check

    need = field_check(Sample(count=7), "sample")
    need(True, "count", "anything")  # no error
    with pytest.raises(ConfigError) as e:
        need(False, "count", "an even integer")
    assert str(e.value) == "sample.count: got 7, allowed: an even integer"
    with pytest.raises(ConfigError, match=r"sample\.counts: got <tuple of 100 items>, allowed: short"):
        field_check(Sample(counts=(1,) * 100), "sample")(False, "counts", "short")
