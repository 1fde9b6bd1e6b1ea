"""``report.html``: the sweep's report as one self-contained page, read by looking.

A table of contents links every section; the control comparison comes first. Each cell
that shows a number is coloured by it on its metric's one scale for the whole page
(:func:`colour_scales`): from red (the worst value on the page) through yellow to green
(the best), in the metric's direction (success and the probability of improvement: larger
is better; every other metric: smaller), logarithmic where a metric's values span more
than a factor of ten; the scales are drawn under the contents. The interval stays in the
cell's text. Wide tables scroll inside their own box, so the page itself fits a 1280 px
window. Figures are embedded (PNG as data URIs): the page needs no network and no file
beside it but the tables it links to.
"""

from __future__ import annotations

import base64
import html
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sweeps.layout import EPISODES, RESULTS_JSON, RUNS_CSV
from sweeps.statistics import HIGHER_IS_BETTER
from sweeps.tables import (
    NOTE,
    PROBABILITY,
    SUMMARY_NOTE,
    Cell,
    Section,
    progress_note,
    provenance_note,
    sections,
)

__all__ = ["ColourScale", "colour_scales", "render", "slug"]


@dataclass(frozen=True)
class ColourScale:
    """The colour scale of one metric over the page.

    Attributes:
        name: the metric (or ``probability``).
        lo, hi: the smallest and largest value it spans.
        higher_is_better: direction: green at ``hi`` if true, at ``lo`` if not.
        log: logarithmic (positive values spanning more than a factor of ten).
    """

    name: str
    lo: float
    hi: float
    higher_is_better: bool
    log: bool = False

    def goodness(self, value: float) -> float:
        """0 (worst, red) to 1 (best, green) for ``value``."""
        lo, hi, v = self.lo, self.hi, min(max(value, self.lo), self.hi)
        if self.log:
            lo, hi, v = math.log(lo), math.log(hi), math.log(v)
        t = 0.5 if hi == lo else (v - lo) / (hi - lo)
        return t if self.higher_is_better else 1.0 - t

    def colour(self, value: float) -> str:
        """A light background for ``value``: hue 0 (red) to 120 (green) degrees."""
        return f"hsl({round(120 * self.goodness(value))}, 70%, 80%)"


#: Scales fixed in advance (rates and probabilities): 0 to 1.
_FIXED = {"success": (0.0, 1.0), "crashed": (0.0, 1.0), PROBABILITY: (0.0, 1.0)}


def colour_scales(secs: list[Section]) -> dict[str, ColourScale]:
    """One :class:`ColourScale` per metric that any cell of ``secs`` shows, spanning the
    values of all of them (success and probabilities: always 0 to 1)."""
    values: dict[str, list[float]] = {}
    for sec in secs:
        for row in sec.rows[1:]:
            for c in row:
                if isinstance(c, Cell) and c.scale and c.value is not None \
                        and math.isfinite(c.value):
                    values.setdefault(c.scale, []).append(c.value)
    out = {}
    for name, vs in values.items():
        lo, hi = _FIXED.get(name, (min(vs), max(vs)))
        log = name not in _FIXED and lo > 0 and hi > 10 * lo
        out[name] = ColourScale(name, lo, hi, name in HIGHER_IS_BETTER or name == PROBABILITY,
                                log)
    return out


def slug(title: str) -> str:
    """The anchor of a heading: lower case, runs of other characters as one ``-``."""
    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")


def _text(text: str) -> str:
    """A cell's text, its interval (``[lo, hi]`` after the value) on a line of its own."""
    value, sep, rest = text.partition(" [")
    if not sep:
        return html.escape(text)
    return f'{html.escape(value)}<br><small>{html.escape(sep.strip() + rest)}</small>'


def _td(c: Any, scales: dict[str, ColourScale]) -> str:
    if isinstance(c, Cell) and c.scale in scales and c.value is not None \
            and math.isfinite(c.value):
        return (f'<td data-scale="{html.escape(c.scale)}" style="background:'
                f'{scales[c.scale].colour(c.value)}">{_text(c.text)}</td>')
    return f"<td>{_text(str(c))}</td>"


def _table(sec: Section, scales: dict[str, ColourScale],
           labels: dict[str, str] | None = None) -> str:
    """A section's table in its own horizontally scrolling box; ``labels`` adds HTML
    after a row label (links to run folders)."""
    head, *body = sec.rows
    header = sec.header or (tuple((str(c), 1) for c in head),)
    th = "</tr><tr>".join("".join(
        f'<th colspan="{n}">{html.escape(t)}</th>' if n > 1 else f"<th>{html.escape(t)}</th>"
        for t, n in row) for row in header)
    trs = []
    for label, *cells in body:
        extra = (labels or {}).get(str(label), "")
        trs.append(f"<tr><th scope=\"row\">{html.escape(str(label))}{extra}</th>"
                   + "".join(_td(c, scales) for c in cells) + "</tr>")
    return (f'<div class="scroll"><table><thead><tr>{th}</tr></thead>'
            f"<tbody>{''.join(trs)}</tbody></table></div>")


def _legend(scales: dict[str, ColourScale]) -> str:
    """Each scale as a gradient bar from its worst to its best value."""
    rows = []
    for s in sorted(scales.values(), key=lambda s: (s.name != "success", s.name)):
        worst, best = (s.lo, s.hi) if s.higher_is_better else (s.hi, s.lo)
        rows.append(f'<tr><th scope="row">{html.escape(s.name)}</th>'
                    f"<td>{worst:.3g}</td><td class=\"bar\"></td><td>{best:.3g}</td>"
                    f"<td>{'logarithmic' if s.log else 'linear'}</td></tr>")
    return ('<div class="scroll"><table class="legend"><thead><tr><th>scale</th>'
            "<th>worst (red)</th><th></th><th>best (green)</th><th></th></tr></thead>"
            f"<tbody>{''.join(rows)}</tbody></table></div>")


_STYLE = (
    "body{font-family:sans-serif;max-width:1400px;margin:1.5em auto;padding:0 1em;"
    "line-height:1.4}"
    ".scroll{overflow-x:auto;max-width:100%;margin:0.8em 0}"
    "table{border-collapse:collapse;font-size:80%}"
    "td,th{border:1px solid #bbb;padding:2px 5px;text-align:right;white-space:nowrap}"
    "thead th{background:#eee;position:sticky;top:0}"
    "tbody th{text-align:left;background:#fafafa}"
    "td.bar{width:12em;background:linear-gradient(to right,hsl(0,70%,80%),"
    "hsl(60,70%,80%),hsl(120,70%,80%))}"
    "nav ol{font-size:90%;margin:0.2em 0}"
    "nav ol ol{padding-left:1.5em}nav ol ol li{display:inline;margin-right:1em}"
    "nav ol ol li::marker{content:none}"
    "img{max-width:100%;height:auto}")


def render(results: dict, groups: list[str], links: dict[str, list[tuple[str, str]]],
           figures: list[Path], summary: bool) -> str:
    """The page.

    Args:
        results: the content of ``results.json``.
        groups: the groups in table order.
        links: group -> ``(label, href)`` of its run folders (none in a summary copy).
        figures: PNG files to embed, in order.
        summary: a summary copy (says so; links no ``episodes.csv``).
    """
    secs = sections(results, groups)
    scales = colour_scales(secs)
    labels = {g: "".join(f' <a href="{html.escape(h)}">{html.escape(t)}</a>' for t, h in ls)
              for g, ls in links.items()}
    toc: list[tuple[int, str, str]] = []
    body: list[str] = []
    for i, sec in enumerate(secs):
        anchor = slug(sec.title)
        toc.append((sec.level, sec.short or sec.title, anchor))
        body.append(f'<h{sec.level} id="{anchor}">{html.escape(sec.title)}</h{sec.level}>')
        if sec.note:
            body.append(f"<p>{html.escape(sec.note)}</p>")
        if sec.rows:
            body.append(_table(sec, scales, labels if i == 0 else None))
        if i == 0:  # the colours explained right under the first coloured table
            toc.append((2, "How to read the colours", "colours"))
            body.append('<h2 id="colours">How to read the colours</h2>'
                        "<p>Each number is coloured on its metric's one scale for the whole "
                        "page, from its worst value here (red) to its best (green); the "
                        "interval is in the text.</p>" + _legend(scales))
    if figures:
        toc.append((2, "Figures", "figures"))
        body.append('<h2 id="figures">Figures</h2>')
    for p in figures:
        name = p.stem.replace("_", " ")
        toc.append((3, name, slug(name)))
        data = base64.b64encode(p.read_bytes()).decode()
        body.append(f'<h3 id="{slug(name)}">{html.escape(name)}</h3>'
                    f'<img alt="{html.escape(p.stem)}" src="data:image/png;base64,{data}">')
    files = [RUNS_CSV, RESULTS_JSON] + ([] if summary else [EPISODES])
    body.append("<p>Tables for any other tool: " + ", ".join(
        f'<a href="{f}">{f}</a>' for f in files) + ".</p>")
    head = [f"<h1>Sweep {html.escape(results['suite'])}</h1>"]
    if note := progress_note(results, groups):
        head.append(f"<p><strong>{html.escape(note)}</strong></p>")
    head += [f"<p>{html.escape(NOTE)}</p>",
             f"<p>{html.escape(provenance_note(results['provenance']))}</p>"]
    if summary:
        head.append(f"<p>{html.escape(SUMMARY_NOTE)}</p>")
    head.append(_toc(toc))
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>Sweep {html.escape(results['suite'])}</title><style>{_STYLE}</style>"
            "</head><body>\n" + "\n".join(head + body) + "\n</body></html>\n")


def _toc(entries: list[tuple[int, str, str]]) -> str:
    """A nested list: each level-3 entry under the level-2 entry before it."""
    tree: list[tuple[str, list[str]]] = []
    for level, title, anchor in entries:
        item = f'<a href="#{anchor}">{html.escape(title)}</a>'
        if level == 3 and tree:
            tree[-1][1].append(item)
        else:
            tree.append((item, []))
    lis = "".join(f"<li>{item}" + (f"<ol>{''.join(f'<li>{c}</li>' for c in sub)}</ol>"
                                    if sub else "") + "</li>" for item, sub in tree)
    return f'<nav id="contents"><h2>Contents</h2><ol>{lis}</ol></nav>'
