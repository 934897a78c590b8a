"""docs/: the project documents itself, and the documents keep up with the code.

- No source file cites the founding brief that lives outside the repository; citations
  point into ``docs/`` instead.
- Every relative link of README.md and docs/*.md reaches a file (and a heading, when it
  names one); every ``docs/<file>.md, "Section"`` citation in the sources names an existing
  file and one of its headings.
- docs/contracts.md names every Status value, every ``certify`` check id, every claim id of
  the default paper, every table of the case schema, every recordable field, every signal
  kind, every subcommand and every exit status, and its TOML examples are valid cases.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONTRACTS = DOCS / "contracts.md"

#: The brief's file name, spelt so that this file does not cite it.
BRIEF = "DESIGN" + ".md"

#: ``docs/contracts.md, "Case schema"`` (with or without backticks around it).
CITATION = re.compile(r'docs/([\w.-]+\.md), "([^"]+)"')
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)
CODE_SPAN = re.compile(r"`[^`\n]*`")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def _tracked() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return out.splitlines()


def _sources() -> list[Path]:
    """Tracked *.py, *.toml, README.md and docs/*.md (docs/ also before it is committed)."""
    names = {n for n in _tracked()
             if n.endswith((".py", ".toml")) or n == "README.md" or (n.startswith("docs/") and n.endswith(".md"))}
    names |= {str(p.relative_to(ROOT)) for p in DOCS.glob("*.md")}
    return [ROOT / n for n in sorted(names) if (ROOT / n).is_file()]


def _headings(path: Path) -> set[str]:
    text = FENCE.sub("", path.read_text(encoding="utf-8"))
    found = set()
    for h in HEADING.findall(text):
        found |= {h, h.replace("`", "")}
    return found


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.replace("`", "").strip().lower()).replace(" ", "-")


def _prose(path: Path) -> str:
    """Markdown without code blocks and code spans (where brackets are not links)."""
    return CODE_SPAN.sub("", FENCE.sub("", path.read_text(encoding="utf-8")))


def test_the_docs_exist() -> None:
    assert (DOCS / "architecture.md").is_file() and CONTRACTS.is_file()


def test_no_source_cites_the_brief_outside_the_repository() -> None:
    citing = [str(p.relative_to(ROOT)) for p in _sources() if BRIEF in p.read_text(encoding="utf-8", errors="replace")]
    assert not citing, f"cite docs/contracts.md or docs/architecture.md instead of {BRIEF}: {citing}"


def test_every_docs_citation_names_a_file_and_a_heading() -> None:
    broken = []
    for path in _sources():
        for doc, section in CITATION.findall(path.read_text(encoding="utf-8", errors="replace")):
            target = DOCS / doc
            if not target.is_file():
                broken.append(f"{path.relative_to(ROOT)}: docs/{doc} does not exist")
            elif section not in _headings(target):
                broken.append(f"{path.relative_to(ROOT)}: docs/{doc} has no heading {section!r}")
    assert not broken, "\n".join(broken)


def test_there_are_citations_to_check() -> None:
    cited = [p for p in _sources() if p.suffix == ".py" and CITATION.search(p.read_text(encoding="utf-8"))]
    assert len(cited) >= 5


@pytest.mark.parametrize("name", ["README.md", "docs/architecture.md", "docs/contracts.md"])
def test_every_relative_link_reaches_a_file_and_a_heading(name: str) -> None:
    page = ROOT / name
    broken = []
    for target in LINK.findall(_prose(page)):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        dest = (page.parent / file_part).resolve() if file_part else page
        if not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in {_slug(h) for h in _headings(dest)}:
            broken.append(f"{target}: no heading with the anchor #{anchor}")
    assert not broken, f"{name}: " + "; ".join(broken)


def _named(text: str, word: str) -> bool:
    return f"`{word}`" in text


def test_contracts_name_every_status() -> None:
    from verify import Status

    text = CONTRACTS.read_text(encoding="utf-8")
    assert [s.value for s in Status if not _named(text, s.value)] == []


def test_contracts_name_every_certify_check_id() -> None:
    from theorems.papers.mustafa_modares.theorem5_conditions import CHECK_ID
    from verify.certify import CHECK_IDS

    text = CONTRACTS.read_text(encoding="utf-8")
    assert [c for c in (*CHECK_IDS, CHECK_ID) if not _named(text, c)] == []


def test_contracts_name_every_paper_hook() -> None:
    """The fields of Paper that reach into certify and sweep are documented for paper authors."""
    text = CONTRACTS.read_text(encoding="utf-8")
    assert [h for h in ("design_checks", "check_advice", "stated_ranges", "CheckedDesign", "StatedRanges")
            if not _named(text, h)] == []


def test_contracts_name_every_claim_id_of_the_default_paper() -> None:
    from theorems import DEFAULT_PAPER, get_paper

    paper = get_paper(DEFAULT_PAPER)
    text = CONTRACTS.read_text(encoding="utf-8")
    assert paper.catalogue and [i for i in paper.catalogue if not _named(text, i)] == []
    assert set(paper.claims()) <= set(paper.catalogue)


def test_contracts_cover_the_case_schema() -> None:
    from sim.attack import CHANNELS, SIGNAL_KEYS, SIGNALS
    from sim.case import RECORDABLE, TOP_KEYS
    from sim.model import NAMED_MODELS

    text = CONTRACTS.read_text(encoding="utf-8")
    headings = _headings(CONTRACTS)
    assert [k for k in TOP_KEYS if f"[{k}]" not in headings and f"[[{k}]]" not in headings] == []
    words = (*RECORDABLE, *SIGNALS, *SIGNAL_KEYS, *NAMED_MODELS)
    assert [w for w in words if not _named(text, w) and f'"{w}"' not in text] == []
    assert [c for c in CHANNELS if f'"{c}"' not in text] == []


def test_contracts_name_every_subcommand_and_exit_status() -> None:
    from reports import cli

    text = CONTRACTS.read_text(encoding="utf-8")
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    assert [c for c in sub.choices if f"dmas-verify {c}" not in text] == []
    statuses = (0, cli.EXIT_BAD_INPUT, cli.EXIT_INTERNAL, cli.EXIT_INTERRUPTED, cli.EXIT_CLOSED_PIPE)
    assert [s for s in statuses if f"| {s} |" not in text] == []


def test_the_toml_examples_of_the_contracts_are_valid_cases() -> None:
    from sim.case import validate_spec

    blocks = re.findall(r"^```toml\n(.*?)^```", CONTRACTS.read_text(encoding="utf-8"), re.S | re.M)
    assert blocks
    for block in blocks:
        validate_spec(tomllib.loads(block), "docs/contracts.md")
