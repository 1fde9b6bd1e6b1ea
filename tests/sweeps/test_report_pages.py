"""The report's tables and page (``sweeps/tables.py``, ``sweeps/html_report.py``): the
control comparison leads, every number is coloured on its metric's one scale in the
metric's direction, and the markdown keeps the same text."""

from __future__ import annotations

import csv
import json
import re

import pytest

from sweeps.html_report import ColourScale, colour_scales, slug
from sweeps.tables import COMPARISON_METRICS, Cell, Section, sections


def test_a_scale_is_green_at_the_best_end_in_the_metrics_direction():
    success = ColourScale("success", 0.0, 1.0, higher_is_better=True)
    assert success.colour(1.0) == "hsl(120, 70%, 80%)"
    assert success.colour(0.0) == "hsl(0, 70%, 80%)"
    error = ColourScale("rms_position_error_m", 0.01, 1.0, higher_is_better=False, log=True)
    assert error.goodness(0.01) == 1.0 and error.goodness(1.0) == 0.0
    assert error.goodness(0.1) == pytest.approx(0.5)  # half way on the log scale
    assert error.goodness(5.0) == 0.0  # outside: clamped
    flat = ColourScale("overshoot_pct", 2.0, 2.0, higher_is_better=False)
    assert flat.goodness(2.0) == 0.5


def test_one_scale_per_metric_spans_every_table_of_the_page():
    secs = [Section(2, "a", "", [["h", "x"], ["g", Cell("0.5 [0.4, 0.6]", 0.5, "success")],
                                 ["h", Cell("0.02", 0.02, "rms_position_error_m")]]),
            Section(2, "b", "", [["h", "x"], ["g", Cell("0.9", 0.9, "rms_position_error_m")],
                                 ["h", Cell("n/a")], ["i", Cell("0.7", 0.7, "probability")]])]
    scales = colour_scales(secs)
    assert set(scales) == {"success", "rms_position_error_m", "probability"}
    assert (scales["success"].lo, scales["success"].hi) == (0.0, 1.0)  # a rate: fixed
    rms = scales["rms_position_error_m"]
    assert (rms.lo, rms.hi, rms.higher_is_better, rms.log) == (0.02, 0.9, False, True)
    assert scales["probability"].higher_is_better
    assert slug("Probability of improvement on physical: gust_peak_deviation_m") == (
        "probability-of-improvement-on-physical-gust-peak-deviation-m")


def test_the_comparison_leads_the_report_and_the_markdown_is_the_same_text(smoke):
    out, first = smoke
    assert first.returncode == 0
    results = json.loads((out / "results.json").read_text())
    groups = list(results["groups"])
    secs = sections(results, groups)
    comparison = secs[0]
    assert comparison.title == "Control comparison on randomized"  # the smoke's one scenario
    head, *body = comparison.rows
    assert head[3:] == [f"randomized: {m}" if m == "success" else
                        f"randomized: {m} [{u}]" for m, u in zip(
                            COMPARISON_METRICS, ["-", "s", "%", "m", "m", "s"], strict=True)]
    assert [r[0] for r in body] == groups
    pid = body[groups.index("pid")]
    assert pid[3].value == results["groups"]["pid"]["scenarios"]["randomized"]["success"][
        "mean"] and pid[3].scale == "success"
    md = (out / "report.md").read_text()
    assert md.index("## Control comparison on randomized") < md.index(
        "## Take-off success on each test scenario")
    assert "| pid | controller | 1 | " + " | ".join(str(c) for c in pid[3:]) + " |" in md
    page = (out / "report.html").read_text()
    assert len(re.findall(r'<td data-scale="', page)) > len(groups)


def test_the_figures_are_drawn_from_results_json_alone(smoke, tmp_path):
    """Every figure of the report but the flights (drawn from the recorded flights) is what
    results.json draws, byte for byte; the aggregates it draws are rliable's on the runs'
    success rates."""
    import numpy as np
    from rliable import metrics

    from sweeps.figures import write_figures

    out, first = smoke
    assert first.returncode == 0
    results = json.loads((out / "results.json").read_text())
    groups = list(results["groups"])
    controllers = {g for g in groups if results["groups"][g]["kind"] == "controller"}
    drawn = write_figures(tmp_path, results, groups, controllers)
    shipped = sorted(p.name for p in (out / "figures").iterdir())
    assert sorted(p.name for p in drawn) == [n for n in shipped if not n.startswith("flight_")]
    for p in drawn:
        assert p.read_bytes() == (out / "figures" / p.name).read_bytes(), p.name
    with (out / "runs.csv").open() as fh:
        runs = sorted((r["policy"], float(r["score"])) for r in csv.DictReader(fh)
                      if r["group"] == "ppo-default-randomized" and r["metric"] == "success")
    scores = np.array([[v] for _, v in runs])
    agg = results["aggregate_success"]["ppo-default-randomized"]
    assert agg["iqm"] == pytest.approx(metrics.aggregate_iqm(scores))
    assert agg["optimality_gap"] == pytest.approx(metrics.aggregate_optimality_gap(scores))
    assert (agg["runs"], agg["tasks"], agg["interval"]) == (2, 1, "runs")
    assert results["aggregate_success"]["pid"]["interval"] == "none"


def test_each_scenario_has_a_picture_of_the_recorded_flight(smoke):
    """An evaluation records its first test episode (without and with the gust) as it
    flew it: the same positions as flying that episode again; the report draws one
    picture per test scenario from those records."""
    import numpy as np

    from baselines import NominalModel
    from baselines.registry import policy_spec
    from hauq_env.evaluation.disturbances import GUST_PROTOCOLS
    from hauq_env.evaluation.results import fly_episodes, read_flight_csv
    from hauq_env.scenarios import make_scenario

    out, first = smoke
    assert first.returncode == 0
    recorded = read_flight_csv(out / "evaluations" / "pid--randomized" / "flight.csv")
    assert sorted(recorded) == ["base", "gust"]
    scenario = make_scenario("randomized")

    model = NominalModel.from_scenario(scenario)
    again = fly_episodes(policy_spec("pid")(model, seed=2000000), scenario, 1, 2000000,
                         GUST_PROTOCOLS["standard"], keep_runs=True).runs
    for run in ("base", "gust"):
        pos = np.stack([recorded[run][c] for c in ("x_m", "y_m", "z_m")], axis=1)
        np.testing.assert_array_equal(pos, again[run].position)
        np.testing.assert_array_equal(recorded[run]["time_s"], again[run].time)
    assert (out / "figures" / "flight_randomized.png").stat().st_size > 10_000
    assert "flight_randomized" in (out / "report.html").read_text()


def test_the_figure_note_names_the_days_and_the_machines():
    from sweeps.tables import figure_note

    prov = {"finished_utc": ["2026-12-23T20:44:01Z", "2026-12-24T01:02:03Z"],
            "processors": {"AMD EPYC 7B13": 40, "unrecorded": 3},
            "cluster_cpus": {"2": 40, "unrecorded": 3}}
    assert figure_note("standard", prov) == (
        "sweep 'standard', tasks finished 2026-12-23 to 2026-12-24, on AMD EPYC 7B13 "
        "(Ray cluster of 2 CPUs)")
    prov = {"finished_utc": None, "processors": {"unrecorded": 1}, "cluster_cpus": {}}
    assert figure_note("t", prov) == ("sweep 't', finishing dates unrecorded, on processors "
                                      "unrecorded")


def test_a_figure_note_is_printed_below_the_axes_and_kept_in_the_png(tmp_path):
    import matplotlib.pyplot as plt
    from PIL import Image

    from hauq_env.evaluation.plots import save_figure

    paths = {}
    for note in (None, "sweep 'x', tasks finished 2026-12-23, on a test machine"):
        fig, ax = plt.subplots(figsize=(6, 3))
        ax.plot([0, 1], [0, 1])
        texts = fig.texts
        paths[note] = save_figure(fig, tmp_path / f"{note is None}.png", dpi=100, note=note)
        assert [t.get_text() for t in texts] == ([] if note is None else [note])
        if note is not None:  # under the axes, inside the figure
            assert 0.0 < texts[0].get_position()[1] < ax.get_position().y0
    with Image.open(paths[None]) as plain, Image.open(paths[next(k for k in paths if k)]) as im:
        assert "Description" not in plain.text
        assert im.text["Description"] == "sweep 'x', tasks finished 2026-12-23, on a test machine"
        assert im.size == plain.size == (600, 300)


def test_every_figure_of_the_report_names_its_sweep_days_and_machines(smoke):
    from PIL import Image

    from sweeps.tables import figure_note

    out, first = smoke
    assert first.returncode == 0
    results = json.loads((out / "results.json").read_text())
    prov = results["provenance"]
    note = figure_note(results["suite"], prov)
    assert prov["finished_utc"][0][:10] in note and next(iter(prov["processors"])) in note
    figures = sorted((out / "figures").glob("*.png"))
    assert any(p.name.startswith("flight_") for p in figures) and len(figures) >= 4
    for p in figures:
        with Image.open(p) as im:
            assert im.text.get("Description") == note, p.name


def test_a_sweeps_name_is_text_in_every_page_and_figure(smoke, tmp_path):
    """A suite's name is a user's text: report.md quotes it escaped (HTML and Markdown), as
    report.html does, and a "$" in it is no mathtext in the figures' notes."""
    import shutil

    from sweeps.report import build_report

    out, first = smoke
    assert first.returncode == 0
    copy = tmp_path / "copy"
    shutil.copytree(out, copy, ignore=shutil.ignore_patterns(".lock"))
    name = "<b>bold</b> $x^{2$ *star*"
    resolved = json.loads((copy / "suite.resolved.json").read_text())
    (copy / "suite.resolved.json").write_text(json.dumps({**resolved, "name": name}))
    build_report(copy)
    md = (copy / "report.md").read_text()
    assert "<b>" not in md and "&lt;b&gt;bold&lt;/b&gt; \\$x^\\{2\\$ \\*star\\*" in md
    assert "<b>bold" not in (copy / "report.html").read_text()
    pngs = sorted((copy / "figures").glob("*.png"))
    assert pngs and all(p.stat().st_size > 1000 for p in pngs)
