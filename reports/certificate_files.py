"""Certificate files (docs/certificates.md): one JSON file per proved or refuted verdict.

``certify --certificates DIR`` (the ``consensus`` check, :func:`check_certificates`),
``check --certificates DIR`` and ``report`` (``<out>/certificates/``, the claims' documents,
:attr:`verify.Verdict.certificates`) write them through :func:`write_certificates`, each file
atomically (:func:`reports.files.write_atomic`). Names are
``<statement id>--<instance slug>.json`` (:func:`verify.certificates.file_name`), made unique in
order (``-2``, ``-3``, ...); the bytes are deterministic (:func:`verify.certificates.to_bytes`).
:func:`recheck` re-verifies files with the separate checker (``checker.check_file``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any, TextIO

from sim import Case
from verify import Status, Verdict
from verify.certificates import consensus_witness, document, file_name, is_complete, to_bytes

from .files import write_atomic

#: The subfolder of a report that holds its certificates.
REPORT_FOLDER = "certificates"

#: Exit statuses of :func:`recheck`: all verified, some rejected, unreadable input.
RECHECK_VERIFIED, RECHECK_REJECTED, RECHECK_UNREADABLE = 0, 1, 2


def check_certificates(case: Case, written: Mapping[str, Any], checks: Sequence[Verdict], instance: str) -> list[dict[str, Any]]:
    """The certificates of ``certify``'s checks: the ``consensus`` check when proved or refuted.

    The other checks get none in format version 1.

    Parameters
    ----------
    case : Case
        The design as loaded.
    written : mapping
        The case as written (:func:`sim.read_spec`: decimals exact), what a certificate carries.
    checks : sequence of Verdict
        :func:`verify.certify.certify`'s verdicts on it.
    instance : str
        The design file as given on the command line.
    """
    return [document(consensus_witness(case), v.id, v.status, written, instance)
            for v in checks if v.id == "consensus" and v.status in (Status.PROVED, Status.REFUTED)]


def named(docs: Iterable[Mapping[str, Any]]) -> list[tuple[str, Mapping[str, Any]]]:
    """Each document with its file name, unique in order (a repeated name gets ``-2``, ``-3``, ...)."""
    out: list[tuple[str, Mapping[str, Any]]] = []
    seen: set[str] = set()
    for doc in docs:
        base = file_name(doc).removesuffix(".json")
        name, k = f"{base}.json", 1
        while name in seen:
            k += 1
            name = f"{base}-{k}.json"
        seen.add(name)
        out.append((name, doc))
    return out


def verdict_certificates(verdicts: Sequence[Verdict]) -> list[tuple[str, Mapping[str, Any]]]:
    """Every certificate of the verdicts, in their order, named (:func:`named`)."""
    return named(doc for v in verdicts for doc in v.certificates)


def certificate_links(verdicts: Sequence[Verdict]) -> dict[tuple[str, str], str]:
    """``(claim id, instance label) -> file name`` for every certificate of the verdicts."""
    return {(doc["statement"]["id"], doc["statement"]["instance"]): name for name, doc in verdict_certificates(verdicts)}


def write_certificates(folder: str | Path, docs: Sequence[tuple[str, Mapping[str, Any]]]) -> list[Path]:
    """Write named documents into ``folder`` (made if missing; its parent must exist), each file atomically.

    Returns
    -------
    list of Path
        The files written, sorted by name.
    """
    folder = Path(folder)
    folder.mkdir(exist_ok=True)
    paths = []
    for name, doc in sorted(docs, key=lambda item: item[0]):
        write_atomic(folder / name, _writer(to_bytes(doc)))
        paths.append(folder / name)
    return paths


def _writer(data: bytes) -> Callable[[IO[bytes]], None]:
    def write(handle: IO[bytes]) -> None:
        handle.write(data)

    return write


def decided_instances(verdicts: Sequence[Verdict]) -> int:
    """How many paper instances and corpus entries of the claims' verdicts are proved or refuted."""
    decided = (Status.PROVED.value, Status.REFUTED.value)
    return sum(entry["status"] in decided for v in verdicts
               for key in ("paper_instances", "corpus") for entry in v.evidence.get(key, []))


def _taken_by_the_checker(doc: Mapping[str, Any]) -> bool:
    """Whether the checker takes some value of ``doc`` as given: of the values the engine derived (``derived_by``),
    a DARE gain (scipy's, its binary value), a random named graph or a leader's augmented graph (the checker
    re-derives written values, the named models and the other named graphs)."""
    derived, case = doc.get("derived_by") or {}, doc.get("case") or {}
    gain, graph = case.get("gain") or {}, case.get("graph") or {}
    dare = "BK" in derived and "K" not in gain
    name = graph.get("name")
    built = "edges" in derived and ("leader" in case or not (isinstance(name, str) and not name.startswith("random")))
    return dare or built


def count_line(verdicts: Sequence[Verdict]) -> str:
    """The report's sentence on its certificates: complete ones against all proved and refuted instances, and how
    many of those carry a value the checker takes as given (:func:`_taken_by_the_checker`)."""
    docs = [doc for v in verdicts for doc in v.certificates]
    complete = [doc for doc in docs if is_complete(doc)]
    taken = sum(_taken_by_the_checker(doc) for doc in complete)
    return (f"**Certificates:** {len(complete)} of {decided_instances(verdicts)} proved and refuted instances (paper "
            f"instances and corpus entries) have a complete certificate in `{REPORT_FOLDER}/`, which "
            f"`dmas-verify recheck` re-verifies without the engine; {taken} of them carry a value the checker takes "
            "as given (a DARE gain, scipy's, as its binary value; a random named graph), the rest it re-derives from "
            f"the case; {len(docs) - len(complete)} more have one that rests partly on the engine "
            "(docs/certificates.md).")


def result_line(path: str, result: Any) -> str:
    """One line of ``recheck`` from the checker's Result: its own ``line(path)`` where it has one (the
    words of ``python -m checker``), else from the fields ``ok``, ``kind``, ``verdict``, ``failed_step``
    (None: the document itself), ``reason``, ``complete``, ``values_rederived``."""
    line = getattr(result, "line", None)
    if callable(line):
        return str(line(path))
    if not result.ok:
        where = "(document)" if result.failed_step is None else f"at step {result.failed_step}"
        return f"{path}: REJECTED {where}: {result.reason}"
    notes = []
    if not result.values_rederived:
        notes.append("values: taken from the engine (named model / DARE gain)")
    if not result.complete:
        notes.append("not complete: rests partly on the engine")
    return f"{path}: verified ({result.kind}, {result.verdict})" + "".join(f"; {n}" for n in notes)


def recheck(paths: Sequence[str], out: TextIO, err: TextIO) -> int:
    """Re-verify certificate files with the separate checker (``checker.check_file``), one line each on ``out``.

    Returns
    -------
    int
        :data:`RECHECK_VERIFIED` when every file is verified, :data:`RECHECK_UNREADABLE` when one
        could not be read (its line on ``err``), else :data:`RECHECK_REJECTED` when one is rejected.
    """
    try:
        checker = importlib.import_module("checker")
    except ImportError:
        print("dmas-verify: error: recheck: expected the package 'checker' (checker/ of this repository) importable; "
              "found none", file=err)
        return RECHECK_UNREADABLE
    status = RECHECK_VERIFIED
    for path in paths:
        if not Path(path).is_file():
            print(f"dmas-verify: error: {path}: expected a certificate file; found none", file=err)
            status = RECHECK_UNREADABLE
            continue
        try:
            result = checker.check_file(path)
        except (OSError, ValueError) as exc:  # unreadable: not JSON, not UTF-8
            print(f"dmas-verify: error: {path}: expected a readable certificate (JSON); found {' '.join(str(exc).split())}",
                  file=err)
            status = RECHECK_UNREADABLE
            continue
        print(result_line(path, result), file=out)
        if not result.ok and status == RECHECK_VERIFIED:
            status = RECHECK_REJECTED
    return status
