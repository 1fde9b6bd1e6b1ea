"""The README's results are the shipped standard sweep's: every table line between the
README's result markers is a line of docs/results/standard/report.md, the figure it shows
is that report's, and the report is of a complete sweep; every relative link of the README
and of docs/ resolves."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUMMARY = ROOT / "docs" / "results" / "standard"
BEGIN, END = "<!-- results: standard sweep -->", "<!-- /results -->"


def _block() -> str:
    text = (ROOT / "README.md").read_text()
    assert text.count(BEGIN) == 1 and text.count(END) == 1, "README needs one results block"
    return text.split(BEGIN, 1)[1].split(END, 1)[0]


def test_the_readme_tables_are_the_shipped_reports():
    report = set((SUMMARY / "report.md").read_text().splitlines())
    rows = [line for line in _block().splitlines() if line.startswith("|")]
    assert len(rows) >= 6, "the block holds the headline and improvement tables"
    missing = [line for line in rows if line not in report]
    assert missing == [], f"README rows not in report.md (re-copy them): {missing[:3]}"


def test_the_readme_figure_is_the_reports_and_the_sweep_is_complete():
    figures = re.findall(r"\]\((docs/results/standard/figures/[^)]+)\)", _block())
    assert figures and all((ROOT / f).is_file() for f in figures), figures
    results = json.loads((SUMMARY / "results.json").read_text())
    assert results["progress"]["complete"], "the README shows a complete sweep only"
    assert results["suite"] == "standard"


def test_every_relative_link_of_the_readme_and_docs_exists():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken, checked = [], 0
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            path = target.split("#", 1)[0]
            if not path or re.match(r"[a-z]+:", path):
                continue  # an anchor on the same page, or a URL
            checked += 1
            if not (page.parent / path).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert checked > 40 and broken == [], broken
