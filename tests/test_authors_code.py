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


def fake_config(root):
    """The authors' four properties files of one treatment, hand-made and tiny, in their layout."""
    (root / "config").mkdir(parents=True, exist_ok=True)
    (root / "config/GECCO2018-EXP_EDQD-M2.properties").write_text(
        "# M2\ngSelectionMethod = 1\n\nimport(config/GECCO2018-EDQD-general.properties)\n"
        "import(config/GECCO2018-EDQD-objects.properties)\n")
    (root / "config/GECCO2018-EDQD-general.properties").write_text(
        "gEvaluationTime = 800\ngRandomSeed = -1\ngMaxIt = 804000 #-1\n")
    (root / "config/GECCO2018-EDQD-objects.properties").write_text("gNbOfPhysicalObjectGroups = 2\n")
    return root


def test_properties_are_the_treatments_files_with_only_the_seed_changed(tmp_path):
    code = fake_config(tmp_path)
    p = tmp_path / "run.properties"
    p.write_text(properties_text(code, "EDQD-M2", 17))
    assert "import(" not in p.read_text()  # roborobo stops on a key defined twice: one file, no imports
    assert read_properties(p) == {"gSelectionMethod": "1", "gEvaluationTime": "800", "gRandomSeed": "17",
                                  "gMaxIt": "804000", "gNbOfPhysicalObjectGroups": "2"}
    p.write_text(properties_text(code, "EDQD-M2", 0, max_it=8000))
    assert read_properties(p)["gMaxIt"] == "8000"
    for bad, msg in (({"treatment": "EDQD"}, "treatment: got 'EDQD'"), ({"seed": -1}, "seed: got -1"),
                     ({"seed": 2**31}, "seed: got 2147483648"), ({"max_it": 100}, "max_it: got 100"),
                     ({"treatment": "EDQD-R"}, r"EXP_EDQD-R\.properties: cannot read")):
        kw = {"treatment": "EDQD-M2", "seed": 1, **bad}
        with pytest.raises(AuthorsCodeError, match=msg):
            properties_text(code, **kw)
    (code / "config/GECCO2018-EDQD-general.properties").write_text("gRandomSeed = -1\ngRandomSeed = 3\n")
    with pytest.raises(AuthorsCodeError, match="2 lines define gRandomSeed, need exactly one"):
        properties_text(code, "EDQD-M2", 1)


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
