"""The authors' code as a program (edqd.authors_code): the run's properties file, the checks, the arm's settings.

No authors' code here (CI has none): a fake checkout is enough for the checks; building and running are measured
by hand (docs/authors-arm.md).
"""

from __future__ import annotations

import pytest

from edqd.authors_code import (
    ARM_DEFAULTS,
    CHECKOUT_NEEDS,
    AuthorsCodeError,
    arm_settings,
    check_checkout,
    properties_text,
    run,
)
from edqd.authors_logs import read_properties


def test_properties_import_the_treatments_files_and_set_only_the_seed(tmp_path):
    text = properties_text("EDQD-M2", 17)
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    assert lines == ["import(config/GECCO2018-EXP_EDQD-M2.properties)",
                     "import(config/GECCO2018-EDQD-general.properties)",
                     "import(config/GECCO2018-EDQD-objects.properties)", "gRandomSeed = 17"]
    p = tmp_path / "run.properties"
    p.write_text(properties_text("mEDEA-fps", 0, max_it=8000))
    assert read_properties(p) == {"gRandomSeed": "0", "gMaxIt": "8000"}
    for bad, msg in (({"treatment": "EDQD"}, "treatment: got 'EDQD'"), ({"seed": -1}, "seed: got -1"),
                     ({"seed": 2**31}, "seed: got 2147483648"), ({"max_it": 100}, "max_it: got 100")):
        kw = {"treatment": "EDQD-R", "seed": 1, **bad}
        with pytest.raises(AuthorsCodeError, match=msg):
            properties_text(**kw)


def test_check_checkout_names_what_is_missing(tmp_path):
    for name in CHECKOUT_NEEDS:
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.touch() if "." in p.name or p.name == "Makefile" else p.mkdir(exist_ok=True)
    assert check_checkout(str(tmp_path)) == tmp_path.resolve()
    (tmp_path / "config/GECCO2018-EXP_EDQD-M3.properties").unlink()
    with pytest.raises(AuthorsCodeError, match=r"it lacks config/GECCO2018-EXP_EDQD-M3\.properties"):
        check_checkout(tmp_path)
    for unset in (None, "", "null"):
        with pytest.raises(AuthorsCodeError, match="authors_code: not set"):
            check_checkout(unset)
    # the binary is needed before a run starts, and nothing is written
    (tmp_path / "config/GECCO2018-EXP_EDQD-M3.properties").touch()
    with pytest.raises(AuthorsCodeError, match="roborobo missing; build it first"):
        run(tmp_path, "EDQD-M3", 1, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_arm_settings_come_out_of_the_config_checked():
    config = {"seeds": 30, "authors_code": "/x", "authors_seeds": 2}
    overrides = {"preset": "smoke", "authors_generations": 10}
    out = arm_settings(config, overrides)
    assert config == {"seeds": 30}
    assert overrides == {"preset": "smoke"}
    assert out == {**ARM_DEFAULTS, "authors_code": "/x", "authors_seeds": 2, "authors_generations": 10}
    assert arm_settings({"authors_treatments": "EDQD-M1"}, {})["authors_treatments"] == ["EDQD-M1"]
    for bad, msg in (({"authors_seeds": True}, "authors_seeds: got True"),
                     ({"authors_treatments": ["EDQD-M1", "EDQD-M1"]}, "authors_treatments"),
                     ({"authors_code": 3}, "authors_code: got 3"), ({"authors_x": 1}, r"unknown key\(s\)")):
        with pytest.raises(AuthorsCodeError, match=msg):
            arm_settings(dict(bad), {})
