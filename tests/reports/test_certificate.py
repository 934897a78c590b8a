"""reports/certificate.py: the Markdown certificate renders the stored Verdicts, and decides nothing.

The structure: a title naming the design file; a summary table with one row per check, in
order, each with its id and status (a ``|`` or a line break in a summary cannot break the
table); a section per check headed by its id and status, holding its summary, an evidence
table (tables of rows for lists of records), its tolerance, the region figure in the
``sync-region`` section only, and advice only where a check is refuted, vacuous or
inconclusive. The figure goes beside the certificate.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from reports.certificate import ADVICE, Certificate, figure_path, render_certificate
from sim import Case, case_from_statespace
from theorems import Paper
from theorems.papers.mustafa_modares import PAPER
from verify import Status, Verdict
from verify.certify import certify

CHECK_IDS = ("dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf")
NEEDS_ADVICE = (Status.REFUTED, Status.INCONCLUSIVE, Status.VACUOUS)
FIGURE = "cert-region.png"

# no backslash (a "\" before a "|" is out of scope), no backtick
summaries = st.text(st.characters(blacklist_characters="\\`\r", blacklist_categories=("Cs",)), min_size=1, max_size=30).filter(str.strip)
evidence_values = st.one_of(st.booleans(), st.integers(-1000, 1000), st.floats(-1e6, 1e6), st.text("abc |", max_size=8))


@st.composite
def verdict_lists(draw: st.DrawFn) -> list[Verdict]:
    ids = draw(st.lists(st.sampled_from(CHECK_IDS + ("extra-check",)), unique=True, max_size=7))
    return [
        Verdict(draw(st.sampled_from(list(Status))), check_id, "check", draw(summaries),
                evidence=draw(st.dictionaries(st.from_regex(r"[a-z_]{1,8}", fullmatch=True), evidence_values, max_size=3)),
                tolerance=draw(st.dictionaries(st.sampled_from(["atol", "rtol"]), st.floats(0, 1), max_size=2)))
        for check_id in ids
    ]


def _cells(row: str) -> list[str]:
    """The cells of a Markdown table row, split at the unescaped pipes, unescaped."""
    assert row.startswith("|") and row.endswith("|"), row
    return [cell.strip().replace("\\|", "|") for cell in re.split(r"(?<!\\)\|", row[1:-1])]


def _table_lines(text: str) -> list[str]:
    return [line for line in text.split("\n") if line.startswith("|")]


def _summary_rows(markdown: str) -> list[list[str]]:
    lines = markdown.split("\n")  # Markdown's line endings, not str.splitlines's
    start = lines.index("| check | status | summary |") + 2
    rows = []
    for line in lines[start:]:
        if not line:
            break
        rows.append(_cells(line))
    return rows


def _sections(markdown: str) -> dict[str, tuple[str, str]]:
    """check id -> (status in the heading, the section's text)."""
    parts = re.split(r"^## `([^`]+)`: (\w+)$", markdown, flags=re.MULTILINE)
    return {parts[i]: (parts[i + 1], parts[i + 2]) for i in range(1, len(parts), 3)}


@given(checks=verdict_lists(), figure=st.sampled_from([FIGURE, None]))
def test_every_check_appears_once_with_its_status_in_order(checks: list[Verdict], figure: str | None) -> None:
    """The paper-free checks' advice and the paper's (``advice``, here this paper's)."""
    markdown = render_certificate("design.toml", checks, figure, advice=PAPER.check_advice)
    advice = {**ADVICE, **PAPER.check_advice}
    assert markdown.split("\n")[0] == "# Certificate: `design.toml`"
    rows = _summary_rows(markdown)
    assert [r[:2] for r in rows] == [[f"`{v.id}`", f"**{v.status.value}**"] for v in checks]
    assert [r[2] for r in rows] == [v.summary.replace("\n", " ").strip() for v in checks]  # one row each, whatever the text
    sections = _sections(markdown)
    assert list(sections) == [v.id for v in checks]
    for v in checks:
        status, text = sections[v.id]
        assert status == v.status.value
        assert v.summary in text
        evidence = {cells[0]: cells[1] for cells in map(_cells, _table_lines(text))}
        for key, value in v.evidence.items():
            assert evidence[key] == (f"{value:.6g}" if isinstance(value, float) else str(value).strip()), key
        assert ("\nTolerance: " in text) == bool(v.tolerance)
        assert (f"*What to change:* {advice.get(v.id)}" in text) == (v.status in NEEDS_ADVICE and v.id in advice)
        assert (f"![synchronization region]({figure})" in text) == (v.id == "sync-region" and figure is not None)
    assert markdown.count("![synchronization region]") == (figure is not None and any(v.id == "sync-region" for v in checks))
    assert markdown.count("*What to change:*") == sum(v.status in NEEDS_ADVICE and v.id in advice for v in checks)


def test_evidence_becomes_tables_and_values_are_rendered_compactly() -> None:
    evidence: dict[str, Any] = {
        "c": 0.123456789,
        "ratio": 2,
        "note": "a | b",
        "lambda": complex(0.5, -0.25),
        "P1": [[1.0, 0.5], [0.5, 2.0]],
        "eigenvalues": list(range(20)),
        "modes": [{"lambda": complex(0.5, 0), "certified": True, "detail": {"prec": 53}},
                  {"lambda": complex(1.5, 0.5), "certified": False, "detail": {"prec": 53}}],
    }
    v = Verdict(Status.PROVED, "consensus", "check", "Every mode is Schur.", evidence=evidence, tolerance={"schur_margin": 1e-12})
    _, text = _sections(render_certificate("d.toml", [v], None))["consensus"]
    scalars, records = text.split("**modes**")
    rows = {cells[0]: cells[1] for cells in map(_cells, _table_lines(scalars))}
    assert rows["c"] == "0.123457"  # six significant digits
    assert rows["ratio"] == "2"
    assert rows["note"] == "a | b"  # escaped in the table, whole in the cell
    assert rows["lambda"] == "0.5-0.25j"
    assert rows["P1"] == "[1, 0.5; 0.5, 2]"  # a small matrix row by row
    assert rows["eigenvalues"] == "(20 entries, see the JSON)"
    assert "modes" not in rows  # a list of records is its own table
    table = [_cells(line) for line in _table_lines(records)]
    assert table[0] == ["lambda", "certified"]  # a nested record (detail) is left to the JSON
    assert table[2:] == [["0.5+0j", "True"], ["1.5+0.5j", "False"]]
    assert "Tolerance: schur_margin = 1e-12" in text


def test_a_carriage_return_in_a_summary_does_not_split_its_row() -> None:
    checks = [Verdict(Status.HOLDS, "hinf", "check", "gain 2\r\nbelow 3"), Verdict(Status.PROVED, "dare", "check", "ok")]
    markdown = render_certificate("d.toml", checks, None)
    rows = re.split(r"\r\n|\r|\n", markdown.split("|---|---|---|")[1].strip())
    assert rows[:2] == ["| `hinf` | **holds** | gain 2 below 3 |", "| `dare` | **proved** | ok |"]


@pytest.mark.parametrize(("out", "figure"), [("out/cert.md", "out/cert-region.png"), ("a.b.md", "a.b-region.png"),
                                             ("cert", "cert-region.png")])
def test_the_region_figure_goes_beside_the_certificate(out: str, figure: str) -> None:
    assert figure_path(Path(out)) == Path(figure)


@given(checks=verdict_lists())
def test_each_section_is_the_markdown_of_its_verdict(checks: list[Verdict]) -> None:
    markdown = render_certificate("d.toml", checks, None)
    for v in checks:
        assert "\n" + v.to_markdown() + "\n" in markdown  # the one renderer of a verdict, in Jupyter too


def test_jupyter_shows_the_certificate_of_a_design() -> None:
    case = case_from_statespace(([[1, 1], [0, 1]], [[0], [1]]), graph="cycle:3", c=0.5, Q="identity", R="identity")
    cert = Certificate.from_case(case, "double integrator")
    expected = certify(case, PAPER.design_checks)
    assert cert.checks == tuple(expected) and cert.source == "double integrator"
    assert [v.id for v in cert.checks] == ["dare", "consensus", "sync-region", "hinf"]
    assert cert._repr_markdown_().startswith("# Certificate: `double integrator`\n")
    text = Certificate("double integrator", expected)._repr_markdown_()  # no case: the text alone
    assert text == render_certificate("double integrator", expected, None)


def test_jupyter_shows_a_certificates_region_figure_in_its_markdown_and_beside_it(tmp_path: Path) -> None:
    import base64

    from reports.cli import main
    from sim import case_to_toml

    case = case_from_statespace(([[1, 1], [0, 1]], [[0], [1]]), graph="cycle:3", c=0.5, Q="identity", R="identity")
    cert = Certificate.from_case(case, "design.toml")
    bundle = cert._repr_mimebundle_()
    png = bundle["image/png"]
    assert isinstance(png, bytes) and png.startswith(b"\x89PNG\r\n\x1a\n")
    uri = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    assert bundle["text/markdown"] == cert._repr_markdown_() == render_certificate("design.toml", list(cert.checks), uri)
    sync = cert._repr_markdown_().split("## `sync-region`")[1]
    assert f"![synchronization region]({uri})" in sync
    design = tmp_path / "design.toml"
    design.write_text(case_to_toml(case.spec))
    assert main(["certify", str(design), "--out", str(tmp_path / "cert.md")]) == 0
    assert (tmp_path / "cert-region.png").read_bytes() == png  # the figure certify --out writes beside the file


def test_a_certificate_without_its_case_or_the_modes_has_no_figure() -> None:
    checks = [Verdict(Status.PROVED, "dare", "check", "ok"), Verdict(Status.HOLDS, "sync-region", "check", "no modes")]
    assert Certificate("d.toml", checks)._repr_mimebundle_() == {"text/markdown": render_certificate("d.toml", checks, None)}
    case = case_from_statespace(([[1, 1], [0, 1]], [[0], [1]]), graph="cycle:3", c=0.5, Q="identity", R="identity")
    assert Certificate("d.toml", checks, case).region_png() is None  # a sync-region without c_lambda


def test_a_certificate_has_the_default_papers_check_and_advice_and_another_papers_on_request() -> None:
    """With a compensator and a K given directly, theorem-5-conditions is vacuous: its advice is the paper's."""
    case = Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[1]], "c": 1}, "compensator": {"theta": 0.5}})
    cert = Certificate.from_case(case, "integrators")
    assert [v.id for v in cert.checks] == ["consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"]
    assert f"*What to change:* {PAPER.check_advice['theorem-5-conditions']}" in cert._repr_markdown_()
    bare = Certificate.from_case(case, "integrators", Paper("bare", "bare", (), dict))
    assert [v.id for v in bare.checks] == ["consensus", "sync-region", "compensator", "hinf"]
    assert "Theorem 5" not in bare._repr_markdown_()


def test_a_certificate_is_frozen_and_keeps_its_checks_as_a_tuple() -> None:
    checks = [Verdict(Status.PROVED, "dare", "check", "ok")]
    cert = Certificate("d.toml", checks)
    checks.append(Verdict(Status.HOLDS, "hinf", "check", "later"))
    assert cert.checks == (Verdict(Status.PROVED, "dare", "check", "ok"),)
    with pytest.raises(AttributeError):
        cert.source = "other"  # type: ignore[misc]


def test_a_region_adds_its_section_and_nothing_else_changes() -> None:
    from fractions import Fraction

    from reports.certificate import parameter_figure_path, render_region
    from sim import Case
    from verify.interval_region import certify_region

    case = Case.from_dict({"agents": {"A": [[Fraction(1, 2)]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[1]], "c": 1}})
    checks = [Verdict(Status.PROVED, "dare", "check", "ok")]
    report = certify_region(case, (Fraction(-4), Fraction(4)))
    plain = render_certificate("d.toml", checks, None)
    with_region = render_certificate("d.toml", checks, None, report, "d-parameters.png")
    assert with_region.startswith(plain.rstrip("\n"))
    section = "\n".join(render_region(report, "d-parameters.png"))
    assert with_region.endswith(section + "\n")
    assert "region consensus: c in (-1, 3)" in section and "![certified region](d-parameters.png)" in section
    rows = [r for r in section.splitlines() if r.startswith("| **")]
    assert [r.split("|")[1].strip() for r in rows] == ["**refuted**", "**refuted**", "**refuted**", "**proved**",
                                                       "**refuted**", "**refuted**", "**refuted**"]
    assert parameter_figure_path(Path("out/cert.md")) == Path("out/cert-parameters.png")
