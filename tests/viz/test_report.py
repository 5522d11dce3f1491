"""edqd.viz.report: a report follows the config of the results it shows, and its home page is written from them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from edqd.config import apply_preset, deep_merge
from edqd.viz import report

ROOT = Path(__file__).resolve().parents[2]
CONFIG = yaml.safe_load((ROOT / "config.yaml").read_text())


def _resolve(cfg, overrides):
    """The workflow's resolution in small: config.yaml's preset, then the command line's values."""
    return deep_merge(apply_preset(cfg, cfg["preset"]), dict(overrides))


def _results(tmp_path: Path, preset: str, **extra) -> Path:
    cfg = _resolve(deep_merge(CONFIG, {"preset": preset}), extra)
    path = tmp_path / "results" / "config.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


@pytest.mark.parametrize(("argv", "expected"), [
    (["snakemake", "--report", "reports/report.html"], True),
    (["snakemake", "--report=r.html", "paper"], True),
    (["snakemake", "--cores", "2"], False),
    (["snakemake", "--report-after-run", "--report", "r.html"], False),
    (["snakemake", "--report-stylesheet", "s.css"], False),
])
def test_a_report_command_is_told_from_a_run(argv, expected):
    assert report.reporting(argv) is expected


def test_without_a_config_the_report_follows_the_results(tmp_path):
    path = _results(tmp_path, "smoke")
    config = dict(CONFIG)
    overrides = report.follow_results(config, {}, given=False, resolve=_resolve, path=path)
    assert overrides == {"preset": "smoke"}
    assert config["preset"] == "smoke"
    assert report.differing(_resolve(config, overrides), yaml.safe_load(path.read_text())) == []


def test_a_value_the_preset_does_not_give_is_followed_too(tmp_path):
    path = _results(tmp_path, "smoke", seeds=3)
    config = dict(CONFIG)
    overrides = report.follow_results(config, {}, given=False, resolve=_resolve, path=path)
    assert overrides == {"preset": "smoke", "seeds": 3}


def test_the_results_own_config_on_the_command_line_is_kept(tmp_path):
    path = _results(tmp_path, "smoke")
    config = deep_merge(CONFIG, {"preset": "smoke"})
    assert report.follow_results(config, {"preset": "smoke"}, given=True, resolve=_resolve, path=path) == {
        "preset": "smoke"}


def test_a_config_that_disagrees_with_the_results_stops_the_report_naming_both(tmp_path):
    path = _results(tmp_path, "smoke")
    with pytest.raises(report.ReportConfigError, match=r"preset 'quick' here, 'smoke' in .*results/config.yaml") as e:
        report.follow_results(deep_merge(CONFIG, {"preset": "quick"}), {"preset": "quick"}, given=True,
                              resolve=_resolve, path=path)
    assert "seeds: 5 here, 2 there" in str(e.value)
    assert "sim.n_robots: 200 here, 20 there" in str(e.value)


def test_no_results_leave_the_command_line_as_it_is(tmp_path):
    assert report.follow_results(dict(CONFIG), {"seeds": 4}, given=True, resolve=_resolve,
                                 path=tmp_path / "results" / "config.yaml") == {"seeds": 4}


def test_the_home_page_states_the_results_preset_commit_and_headline(tmp_path):
    results = tmp_path / "results"
    (results / "tables").mkdir(parents=True)
    (results / "provenance.json").write_text(json.dumps({"preset": "smoke", "commit": "abc1234567"}))
    (results / "tables" / "paper_comparison.csv").write_text(
        "table,item,paper,ours,agree\n"
        "Table 3 (numBehaviours),EDQD-R: single run,86,10,\n"
        "Table 3 (numBehaviours),EDQD-R: median,87,11.5,\n"
        "Table 3 (numBehaviours),mEDEA-fps: median,69,9,\n"
        "Table 2 (uniqB),EDQD-R vs mEDEA-fps,> sig,> sig,yes\n"
        "Table 2 (uniqB),EDQD-R vs EDQD-M1,= ns,< sig,no\n"
        "Table 4 (precisionLM),EDQD-R vs EDQD-M1,= ns,= ns,yes\n")
    cfg = _resolve(deep_merge(CONFIG, {"preset": "smoke"}), {})
    text = report.home_page(ROOT / "workflow" / "report" / "workflow.rst", cfg, results)
    assert "preset ``smoke``, 5 treatments x\n2 seeds, 20 robots, 8\ngenerations of 200 iterations" in text
    assert "commit\n``abc1234567``" in text
    assert "2 of the paper's 3 pairwise conclusions" in text
    assert "Table 2 (uniqB): 1 of 2; Table 4 (precisionLM): 1 of 1" in text
    assert "   * - EDQD-R\n     - 87\n     - 11.5" in text
    assert "single" not in text
    assert "{{" not in text
    assert "{%" not in text


def _html(text: str) -> str:
    """The page as Snakemake's report makes it (docutils), any docutils warning an error."""
    import warnings

    from docutils.core import publish_parts

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PendingDeprecationWarning)  # docutils' writer_name, as Snakemake calls it
        return publish_parts(text, writer_name="html", settings_overrides={"halt_level": 2})["html_body"]


def test_the_home_page_is_valid_restructuredtext_with_and_without_results(tmp_path):
    template = ROOT / "workflow" / "report" / "workflow.rst"
    html = _html(report.home_page(template, _resolve(CONFIG, {}), None))
    assert "EDQD reproduction" in html
    assert "Paper comparison" in html
    assert "commit" not in html
    test_the_home_page_states_the_results_preset_commit_and_headline(tmp_path)
    cfg = _resolve(deep_merge(CONFIG, {"preset": "smoke"}), {})
    html = _html(report.home_page(template, cfg, tmp_path / "results"))
    for text in ("<table", "11.5", "abc1234567"):
        assert text in html


def test_a_key_the_results_config_lacks_does_not_count_as_a_difference(tmp_path):
    path = _results(tmp_path, "smoke")
    ours = yaml.safe_load(path.read_text())
    del ours["analysis"]["dpi"]
    del ours["animation"]
    path.write_text(yaml.safe_dump(ours))
    config = deep_merge(CONFIG, {"preset": "smoke"})
    assert report.follow_results(config, {"preset": "smoke"}, given=True, resolve=_resolve, path=path) == {
        "preset": "smoke"}
    assert report.differing({"a": {"b": 1, "c": 2}}, {"a": {"b": 1}}) == []
    assert report.differing({"a": {"b": 1}}, {"a": {"b": 2}, "d": 0}) == ["a", "d"]
