"""The tables of a sweep's report, from ``results.json`` alone, and their markdown form.

Every table is a list of rows, the first its header (plain strings); a body row is its
row label followed by :class:`Cell` values: the text shown (``IQM [lo, hi]``) and the
number that text leads with, tagged with the colour scale it belongs to (a metric's name,
or :data:`PROBABILITY` for the probability-of-improvement matrices), so that the HTML
report can colour every cell of one metric on one scale (:mod:`sweeps.html_report`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hauq_env.evaluation.metrics import METRIC_UNITS

__all__ = ["Cell", "Section", "PROBABILITY", "COMPARISON_SCENARIOS", "COMPARISON_METRICS",
           "sections", "markdown", "markdown_table", "group_cell"]

#: The colour scale of the probability-of-improvement cells (0 to 1, larger: the row better).
PROBABILITY = "probability"
#: The scenarios of the comparison table (those the sweep tested; else its first scenario).
COMPARISON_SCENARIOS = ("randomized", "physical")
#: The metrics of the comparison table: take-off success and the control metrics.
COMPARISON_METRICS = ("success", "settle_time_s", "overshoot_pct", "rms_position_error_m",
                      "gust_peak_deviation_m", "gust_recovery_time_s")


@dataclass(frozen=True)
class Cell:
    """One table cell.

    Attributes:
        text: what the cell shows.
        value: the number it shows first (the IQM, the mean, the probability), or None.
        scale: the colour scale of ``value``: a metric name or :data:`PROBABILITY`.
    """

    text: str
    value: float | None = None
    scale: str | None = None

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Section:
    """One section of the report: a heading, an optional note and a table.

    Attributes:
        level: heading level (2 or 3).
        title: the heading.
        note: a paragraph under the heading ("" for none).
        rows: the table, header first; body rows are ``[label, *cells]``; empty for a
            heading over the sections that follow it.
        header: the HTML form of the header where it differs from ``rows[0]``: rows of
            ``(text, columns spanned)``.
        short: its entry in a table of contents under the section before it ("": the
            title).
    """

    level: int
    title: str
    note: str
    rows: list[list[Any]]
    header: tuple[tuple[tuple[str, int], ...], ...] = ()
    short: str = ""


def _cell(stats: dict[str, Any], stat: str, scale: str) -> Cell:
    """``stat [lo, hi]`` of one aggregate (``iqm``, ``median`` or ``mean``)."""
    if stats["n"] == 0 or stats[stat] is None:
        return Cell("n/a")
    if stats["interval"] == "none" or None in stats[f"{stat}_ci"]:
        return Cell(f"{stats[stat]:.3g} (one value, no interval)", stats[stat], scale)
    lo, hi = stats[f"{stat}_ci"]
    return Cell(f"{stats[stat]:.3g} [{lo:.3g}, {hi:.3g}]", stats[stat], scale)


def group_cell(agg: dict[str, Any], scenario: str, metric: str) -> Cell:
    """A group's cell on one scenario: a learned group's IQM over runs, a controller's
    mean over test episodes (its one run's score: the IQM of episodes would trim a binary
    outcome's failures away); ``not evaluated`` if no run of it was flown there (yet)."""
    if agg["runs_per_scenario"][scenario] == 0:
        return Cell("not evaluated")
    return _cell(agg["scenarios"][scenario][metric],
                 "mean" if agg["kind"] == "controller" else "iqm", metric)


def runs_cell(agg: dict[str, Any]) -> str:
    """``runs``, or ``runs of planned`` while the group is short of its trials."""
    if agg["runs"] == agg["runs_planned"]:
        return str(agg["runs"])
    return f"{agg['runs']} of {agg['runs_planned']}"


def _label(metric: str) -> str:
    return f"{metric} [{METRIC_UNITS.get(metric, '-')}]"


def comparison_scenarios(results: dict) -> list[str]:
    """:data:`COMPARISON_SCENARIOS` the sweep tested, else its first test scenario."""
    chosen = [s for s in COMPARISON_SCENARIOS if s in results["scenarios"]]
    return chosen or results["scenarios"][:1]


#: Short column names of the comparison's metrics (the HTML table's second header row).
_SHORT = {"success": "success", "settle_time_s": "settle time [s]",
          "overshoot_pct": "overshoot [%]", "rms_position_error_m": "RMS error [m]",
          "gust_peak_deviation_m": "gust peak [m]", "gust_recovery_time_s": "recovery [s]"}


def _comparison(results: dict, groups: list[str]) -> Section:
    """The control comparison: a row per group, success and the control metrics on the
    comparison scenarios."""
    scenarios = comparison_scenarios(results)
    metrics = [m for m in COMPARISON_METRICS if m in results["metrics"]]
    rows: list[list[Any]] = [["policy", "kind", "runs", *(
        f"{s}: {m if m == 'success' else _label(m)}" for s in scenarios for m in metrics)]]
    for g in groups:
        agg = results["groups"][g]
        rows.append([g, agg["kind"], runs_cell(agg), *(
            group_cell(agg, s, m) for s in scenarios for m in metrics)])
    header = ((("", 3), *((s, len(metrics)) for s in scenarios)),
              tuple((c, 1) for c in ["policy", "kind", "runs",
                                     *(_SHORT[m] for _ in scenarios for m in metrics)]))
    where = " and ".join(scenarios)
    return Section(2, f"Control comparison on {where}", _COMPARISON_NOTE, rows, header)


def _headline(results: dict, groups: list[str]) -> list[list[Any]]:
    """Success rate: a row per group, a column per test scenario."""
    rows: list[list[Any]] = [["policy", "kind", "runs", *results["scenarios"]]]
    for g in groups:
        agg = results["groups"][g]
        rows.append([g, agg["kind"], runs_cell(agg), *[
            group_cell(agg, s, "success") for s in results["scenarios"]]])
    return rows


def _metric_rows(results: dict, scenario: str, groups: list[str]) -> list[list[Any]]:
    """Every control metric but success on one test scenario: a row per group."""
    metrics = [m for m in results["metrics"] if m != "success"]
    rows: list[list[Any]] = [["policy", *(_label(m) for m in metrics)]]
    for g in groups:
        agg = results["groups"][g]
        rows.append([g, *(group_cell(agg, scenario, m) for m in metrics)])
    return rows


def _pi_rows(table: dict, metric: str, groups: list[str], n_tasks: int = 1
             ) -> list[list[Any]]:
    rows: list[list[Any]] = [[f"P(row > column), {metric}", *groups]]
    for x in groups:
        cells: list[Any] = []
        for y in groups:
            if x == y:
                cells.append(Cell("—"))
                continue
            r = table[x][y]
            if r["p"] is None:
                cells.append(Cell("n/a"))
                continue
            ci = ("" if r["interval"] == "none" or None in r["ci"]
                  else f" [{r['ci'][0]:.2f}, {r['ci'][1]:.2f}]")
            part = "" if r["tasks"] == n_tasks else f" ({r['tasks']})"
            cells.append(Cell(f"{r['p']:.2f}{ci}{part}", r["p"], PROBABILITY))
        rows.append([x, *cells])
    return rows


NOTE = ("IQM over training seeds with 95 % stratified bootstrap intervals (rliable) for "
        "learned policies (a run's score: its mean over the test episodes); controllers "
        "have no training seeds: a controller is one run, its figure the mean over the "
        "test episodes with an episode bootstrap (kind 'controller'). The two kinds of "
        "interval are not comparable one to one. A learned group is "
        "<algorithm>-<variant>-<training scenario>; n/a: no episode had a value (a "
        "take-off that never settles has no settle time).")
SUMMARY_NOTE = ("This is a summary copy: the per-episode table (episodes.csv) and the run "
                "folders stay in the sweep folder it was computed from.")
_COMPARISON_NOTE = ("Take-off success and the control metrics of every group on the same "
                    "seeded test episodes (settle time, overshoot and RMS error of the "
                    "take-off; peak deviation under the standard gust and the time to "
                    "recover from it). Every metric but success is better smaller.")
_PI_NOTE = ("P(row > column): the probability that a run of the row group beats a run of "
            "the column group (Mann-Whitney, ties counted 1/2; larger is better for success, "
            "smaller for every other metric), with 95 % bootstrap intervals over runs; a "
            "controller is one run, and two controllers are compared over their test "
            "episodes (the chance that an episode of the row beats one of the column, "
            "interval over episodes). Over all test scenarios: the mean of the per-scenario "
            "probabilities over the scenarios where both have a value, their number in "
            "parentheses when it is not all of them (a policy that crashes every gust run "
            "has no gust deviation there).")


def sections(results: dict, groups: list[str]) -> list[Section]:
    """The report's tables in order: the control comparison, success on every test
    scenario, the probability of improvement over all scenarios, the control metrics of
    each scenario, the probability of improvement on each scenario."""
    out = [_comparison(results, groups),
           Section(2, "Take-off success on each test scenario", "",
                   _headline(results, groups))]
    for i, (m, table) in enumerate(
            results["probability_of_improvement_all_scenarios"].items()):
        out.append(Section(2, f"Probability of improvement over all test scenarios: {m}",
                           _PI_NOTE if i == 0 else "",
                           _pi_rows(table, m, groups, len(results["scenarios"]))))
    for s in results["scenarios"]:
        out.append(Section(2, f"Control metrics on {s}", "", _metric_rows(results, s, groups)))
    if results["probability_of_improvement"]:
        out.append(Section(2, "Probability of improvement on each test scenario", "", []))
    for m, by_scenario in results["probability_of_improvement"].items():
        for s, table in by_scenario.items():
            out.append(Section(3, f"Probability of improvement on {s}: {m}", "",
                               _pi_rows(table, m, groups), short=f"{s}: {m}"))
    return out


def markdown_table(rows: list[list[Any]]) -> str:
    """A GitHub-flavoured markdown table of ``rows`` (the first is the header)."""
    head, *body = rows
    return "\n".join(["| " + " | ".join(map(str, head)) + " |", "|" + "---|" * len(head),
                      *("| " + " | ".join(map(str, r)) + " |" for r in body)]) + "\n"


def provenance_note(prov: dict[str, Any]) -> str:
    def listed(counts: dict[str, int]) -> str:
        return ", ".join(f"{k} ({n})" for k, n in counts.items())

    when = (f"finished between {prov['finished_utc'][0]} and {prov['finished_utc'][1]}"
            if prov["finished_utc"] else "finishing times unrecorded")
    return (f"{prov['tasks']} tasks (trials and evaluations), {when}; hosts: "
            f"{listed(prov['hosts'])}; processors: {listed(prov['processors'])}; CPUs of "
            f"the Ray cluster: {listed(prov['cluster_cpus'])}; code (git commit): "
            f"{listed(prov['git_commits'])}. Wall times of training depend on the machine "
            "and on what else it ran.")


def figure_note(suite: str, prov: dict[str, Any]) -> str:
    """The line at the foot of each of the report's figures: the sweep, the days its tasks
    finished on and the processors they ran on (from ``results.json``'s provenance)."""
    days = sorted({t[:10] for t in prov["finished_utc"] or ()})
    when = "tasks finished " + " to ".join(days) if days else "finishing dates unrecorded"
    processors = [k for k in prov["processors"] if k != "unrecorded"]
    where = " / ".join(processors) if processors else "processors unrecorded"
    cpus = [k for k in prov["cluster_cpus"] if k != "unrecorded"]
    cluster = f" (Ray cluster of {' or '.join(cpus)} CPUs)" if cpus else ""
    return f"sweep {suite!r}, {when}, on {where}{cluster}"


def progress_note(results: dict, groups: list[str]) -> str:
    """Empty for a complete sweep; else what the report does not hold yet."""
    prog = results["progress"]
    if prog["complete"]:
        return ""
    t, e = prog["trials"], prog["evaluations"]
    short = [f"{g} ({runs_cell(results['groups'][g])} runs)" for g in groups
             if results["groups"][g]["runs"] != results["groups"][g]["runs_planned"]]
    stale = t["stale"] + e["stale"]
    return (f"Partial report: {t['done']} of {t['planned']} trials and {e['done']} of "
            f"{e['planned']} evaluations are finished"
            + (f" ({stale} made by another configuration are left out)" if stale else "")
            + (f"; short of their runs: {', '.join(short)}" if short else "")
            + (f"; absent (no finished evaluation): {', '.join(prog['absent_groups'])}"
               if prog["absent_groups"] else "")
            + ". Every figure covers the finished runs only.")


def md_text(text: str) -> str:
    """``text`` as literal Markdown: HTML's special characters as entities (report.md is
    read as HTML too, as report.html escapes them) and CommonMark's punctuation escaped."""
    import html
    import re

    return re.sub(r"([\\`*_{}\[\]()#+\-.!|$~])", r"\\\1", html.escape(text, quote=False))


def markdown(results: dict, groups: list[str], summary: bool) -> str:
    """``report.md`` without its figures: the notes and every section's table; the sweep's
    name (a user's text) quoted literally (:func:`md_text`)."""
    parts = [f"# Sweep '{md_text(results['suite'])}'\n"]
    if note := progress_note(results, groups):
        parts.append(f"**{note}**\n")
    parts += [NOTE + "\n", provenance_note(results["provenance"]) + "\n"]
    if summary:
        parts.append(SUMMARY_NOTE + "\n")
    for sec in sections(results, groups):
        parts.append(f"{'#' * sec.level} {sec.title}\n")
        if sec.note:
            parts.append(sec.note + "\n")
        if sec.rows:
            parts.append(markdown_table(sec.rows))
    return "\n".join(parts)
