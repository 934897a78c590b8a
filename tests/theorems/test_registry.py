"""The registry of papers: bare and namespaced claim ids, unknown ids, loading a paper from a module or a file."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import theorems
from theorems import (
    CATALOGUE_IDS,
    DEFAULT_PAPER,
    Paper,
    PaperError,
    PaperFigure,
    UnknownClaim,
    executable_claims,
    get_claim,
    get_paper,
    load_paper,
    register,
)
from theorems import registry

USER_PAPER = '''
from hypothesis import strategies as st

from theorems import Claim, Instance, Outcome, Paper
from verify import Status

TRACE = Claim(
    id="trace", where="textbook", statement="a nonnegative number is nonnegative", hypotheses=(),
    check=lambda n: Outcome(Status.HOLDS if n >= 0 else Status.REFUTED, f"n = {n}", margin=n),
    paper_instances=lambda: [Instance("n = 1", {"n": 1})], strategy=lambda: st.integers(0, 9).map(lambda n: {"n": n}),
    method="comparison", prepare=lambda c: int(c["n"]), to_case=lambda n: {"n": n},
)
PAPER = Paper(id="{id}", title="A user's paper", catalogue=("trace", "later"), claims=lambda: {"trace": TRACE})
'''


def _write(folder: Path, name: str, paper_id: str) -> Path:
    path = folder / f"{name}.py"
    path.write_text(USER_PAPER.replace("{id}", paper_id))
    return path


def test_bare_and_namespaced_ids_are_the_same_claim() -> None:
    bare = get_claim("theorem-4")
    assert get_claim("mustafa-modares/theorem-4") is bare
    assert get_claim("theorem-4", DEFAULT_PAPER) is bare and get_claim("theorem-4", get_paper(DEFAULT_PAPER)) is bare
    assert list(executable_claims()) == list(CATALOGUE_IDS) == list(get_paper(DEFAULT_PAPER).catalogue)


def test_unknown_ids_name_the_known_ones() -> None:
    with pytest.raises(UnknownClaim, match="expected one of: laplacian-spectrum, lemma-1"):
        get_claim("theorem-9")
    with pytest.raises(UnknownClaim, match="unknown claim id 'theorem-9'; expected one of: laplacian-spectrum"):
        get_claim("mustafa-modares/theorem-9")
    with pytest.raises(UnknownClaim, match=r"unknown paper 'nobody' in claim id 'nobody/theorem-4'; expected one of: "
                                           "mustafa-modares"):
        get_claim("nobody/theorem-4")
    with pytest.raises(PaperError, match="unknown paper 'nobody'; expected one of: mustafa-modares"):
        get_paper("nobody")
    assert issubclass(UnknownClaim, LookupError) and issubclass(PaperError, LookupError)


def test_mistyped_ids_and_papers_get_the_closest_names() -> None:
    with pytest.raises(UnknownClaim, match=r"unknown claim id 'theorem-44'; expected one of: .*; did you mean 'theorem-4'"):
        get_claim("theorem-44")
    with pytest.raises(UnknownClaim, match=r"in claim id 'mustafa-modars/lemma-1'; .*; did you mean 'mustafa-modares'\?$"):
        get_claim("mustafa-modars/lemma-1")
    with pytest.raises(PaperError, match=r"did you mean 'mustafa-modares'\?$"):
        get_paper("mustafa_modares")
    with pytest.raises(PaperError, match=r"found none of these; did you mean 'mustafa-modares'\?$"):
        load_paper("mustafa-modars")
    assert registry.did_you_mean("zzz", ["lemma-1"]) == ""
    assert registry.did_you_mean("lema-1", ["lemma-1", "lemma-2", "theorem-1"]) == "; did you mean 'lemma-1' or 'lemma-2'?"


def test_a_paper_is_the_users_when_it_comes_from_a_file_or_a_module_outside_the_suite(tmp_path: Path) -> None:
    assert not registry.from_user(None) and not registry.from_user(DEFAULT_PAPER)
    assert not registry.from_user("theorems.papers.mustafa_modares")
    assert not registry.from_user(str(Path(registry.__file__).parent / "papers" / "mustafa_modares" / "__init__.py"))
    assert registry.from_user(str(_write(tmp_path, "claims", "users"))) and registry.from_user("my_lab.papers.claims")
    examples = Path(registry.__file__).resolve().parents[1] / "examples" / "claims" / "consensus_claims.py"
    assert registry.from_user(str(examples))  # in the repository, but not in the suite's packages


def test_an_exception_in_a_papers_claims_loader_is_the_papers() -> None:
    from theorems.paper_code import PaperCodeError

    def loader() -> dict:
        raise ImportError("no module named 'numpyy'")

    broken = Paper(id="broken", title="broken", catalogue=("a",), claims=loader)
    for lookup in (lambda: executable_claims(broken), lambda: get_claim("a", broken)):
        with pytest.raises(PaperCodeError, match=r"^claims\(\) loader: ImportError: no module named 'numpyy'$"):
            lookup()


def test_importing_theorems_does_not_import_a_paper() -> None:
    """``CATALOGUE_IDS`` and the registry reach the paper's package on first use only."""
    import subprocess

    code = ("import sys, theorems; assert 'theorems.papers.mustafa_modares' not in sys.modules; "
            "theorems.CATALOGUE_IDS; assert 'theorems.papers.mustafa_modares' in sys.modules; "
            "assert 'theorems.papers.mustafa_modares.theorem_5' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)
    with pytest.raises(AttributeError, match="has no attribute 'NO_SUCH'"):
        theorems.NO_SUCH  # noqa: B018


def test_load_paper_by_id_module_and_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert load_paper(DEFAULT_PAPER) is get_paper(DEFAULT_PAPER)
    assert load_paper("theorems.papers.mustafa_modares") is get_paper(DEFAULT_PAPER)
    monkeypatch.syspath_prepend(str(tmp_path))
    module_paper = load_paper(_write(tmp_path, "users_module_paper", "from-a-module").stem)
    assert module_paper.id == "from-a-module" and module_paper.title == "A user's paper"
    path = _write(tmp_path, "claims", "from-a-file")
    paper = load_paper(str(path))
    assert paper.id == "from-a-file" and load_paper(str(path)) is paper  # imported once per path
    # bare ids of the given paper, namespaced ids of it or of a registered one
    trace = get_claim("trace", paper)
    assert get_claim("from-a-file/trace", paper) is trace and get_claim("mustafa-modares/lemma-1", paper).id == "lemma-1"
    with pytest.raises(UnknownClaim, match="'later' is in the catalogue but not executable yet; executable: trace"):
        get_claim("later", paper)
    assert "from-a-file" not in registry.papers()  # loading does not register


@pytest.mark.parametrize(
    ("spec", "found"),
    [
        ("no/such/claims.py", "expected a .py file that defines PAPER; found no such file"),
        ("no_such_module_anywhere", "expected a registered paper id (mustafa-modares), an importable module or a .py "
                                    "file that defines PAPER; found none of these"),
        ("json", "expected a module that defines PAPER, a theorems.Paper; found no PAPER"),
    ],
)
def test_load_paper_errors_are_one_line(spec: str, found: str) -> None:
    with pytest.raises(PaperError) as info:
        load_paper(spec)
    assert str(info.value) == f"paper {spec!r}: {found}"


def test_load_paper_errors_in_a_users_file(tmp_path: Path) -> None:
    wrong = tmp_path / "wrong.py"
    wrong.write_text("PAPER = 3\n")
    with pytest.raises(PaperError, match=r"\.py file that defines PAPER, a theorems.Paper; found PAPER of type int$"):
        load_paper(str(wrong))
    broken = tmp_path / "broken.py"
    broken.write_text("raise RuntimeError('no\\nsecond line')\n")
    with pytest.raises(PaperError) as info:
        load_paper(str(broken))
    assert str(info.value) == f"paper {str(broken)!r}: expected a .py file that imports; found RuntimeError: no"


def test_register_keeps_ids_apart() -> None:
    paper = Paper("planted-registry", "planted", (), dict, figures=(PaperFigure("f1", "x.toml", "c", "x", None),))
    try:
        assert register(paper) is paper and register(paper) is paper
        assert get_paper("planted-registry") is paper
        with pytest.raises(ValueError, match="paper id 'planted-registry' is registered already"):
            register(Paper("planted-registry", "another", (), dict))
    finally:
        registry._REGISTERED.pop("planted-registry")


def test_a_papers_schema_defaults_to_the_case_schema_and_may_admit_any_digraph() -> None:
    import functools

    from sim import CaseError
    from sim.case import validate_spec

    no_tree = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2], [3, 4]]}, "gain": {"K": [[1]], "c": 1}}
    default = get_paper(DEFAULT_PAPER)
    assert default.validate is validate_spec
    with pytest.raises(CaseError, match=r"^graph: expected a digraph with a spanning tree"):
        default.validate(no_tree, "case.toml")
    admitting = Paper("any-digraph", "t", (), dict, validate=functools.partial(validate_spec, spanning_tree=False))
    assert admitting.validate(no_tree, "case.toml").graph.n == 4
    with pytest.raises(CaseError, match=r"^gain: missing"):
        admitting.validate({k: v for k, v in no_tree.items() if k != "gain"}, "case.toml")
