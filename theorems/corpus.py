"""The committed corpus of minimal counterexamples, replayed before every search.

A paper keeps its corpus in the folder its record names (:attr:`theorems.registry.Paper.corpus`),
one subfolder per claim id, one case file (TOML, the case schema) per counterexample,
named by a hash of its text. Every run decides the corpus
entries of a claim before its search, so a refutation once found is never lost to a
smaller budget or another seed; ``dmas-verify check --save`` adds the minimal
counterexamples a search finds.

A counterexample is kept as the text the suite prints: :func:`canonical` writes a case
dict as TOML and reads it back with every decimal exact, and a counterexample is only
reported after it is re-checked on that form, so the printed case refutes again.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim import case_to_toml, parse_spec, read_spec

@dataclass(frozen=True)
class CorpusEntry:
    """One stored counterexample: its file and its case dict (decimals exact)."""

    path: Path
    case: dict[str, Any]

    @property
    def label(self) -> str:
        """``corpus: theorem-5/0123abcd.toml``."""
        return f"corpus: {self.path.parent.name}/{self.path.name}"


def canonical(case: dict[str, Any]) -> dict[str, Any]:
    """The case as printed and read back: TOML text, then every decimal as written."""
    return parse_spec(case_to_toml(case), "counterexample")


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]


def default_root() -> Path | None:
    """The corpus folder of the default paper (:data:`theorems.registry.DEFAULT_PAPER`)."""
    from .registry import DEFAULT_PAPER, get_paper

    return get_paper(DEFAULT_PAPER).corpus


def entries(claim_id: str, root: Path | None = None) -> list[CorpusEntry]:
    """The stored counterexamples of a claim, in file-name order.

    ``root``: the paper's corpus folder, default :func:`default_root`.
    """
    root = root or default_root()
    folder = None if root is None else root / claim_id
    if folder is None or not folder.is_dir():
        return []
    return [CorpusEntry(p, read_spec(p)) for p in sorted(folder.glob("*.toml"))]


def save(claim_id: str, case: dict[str, Any], comment: str, root: Path | None = None) -> Path | None:
    """Store a counterexample unless the same case text is stored already.

    ``root``: the paper's corpus folder, default :func:`default_root`.

    Returns
    -------
    pathlib.Path or None
        The new file, or None when it was there already.

    Raises
    ------
    ValueError
        When no corpus folder is given and the default paper keeps none.
    """
    root = root or default_root()
    if root is None:
        raise ValueError("corpus folder: expected a folder to save into; found none (the default paper keeps no corpus)")
    text = case_to_toml(case)
    folder = root / claim_id
    known = {_digest(case_to_toml(e.case)) for e in entries(claim_id, root)}
    digest = _digest(text)
    if digest in known:
        return None
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{digest}.toml"
    header = "".join(f"# {line}\n" for line in comment.splitlines())
    tmp = path.with_suffix(".tmp")
    tmp.write_text(header + text, encoding="utf-8")
    tmp.replace(path)
    return path
