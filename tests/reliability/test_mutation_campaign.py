"""The hostile-input campaign of issue 9: mutated case files through ``simulate`` and ``certify``.

Every file is run in a child process forked from a clean server process (``multiprocessing``'s
forkserver, with the CLI preloaded: the imports are paid once, and no solver or BLAS thread
of this process, which may have run checks already, is inherited half-held), with
a time limit (:data:`TIME_LIMIT_S`) and its peak memory measured, and each outcome is classified:

- ``error``: exit 2 and exactly one ``dmas-verify: error:`` line, nothing written;
- ``accepted``: exit 0 (or 1, certify's "a check refuted"), nothing written;
- ``traceback``, ``internal`` (exit 3), ``hang`` (past the time limit), ``memory`` (a peak
  above :data:`sim.case.MEMORY_BUDGET_BYTES` over what the child started with), ``wrote`` (a file appeared),
  ``other`` (any other status or stderr): each a failure.

A mutation whose result is invalid by construction (an unknown key, a bad encoding, NaN, an
out-of-range number, a contradictory or ignored field, an unknown agent, a missing spanning
tree, a size past a documented limit, a special file) is marked ``must_reject`` for the
commands that read that part; accepting it is a *silent acceptance*, a failure. The other
mutations (truncations, byte flips, small numbers in place of a value) may leave a valid
case, and their acceptances are counted by class.

``--campaign`` runs the full campaign (3,000 files, each through both commands, with two
children at a time); CI runs a 60-file sample of the same generator and harness.
"""

from __future__ import annotations

import copy
import json
import multiprocessing
import multiprocessing.connection
import os
import random
import resource
import signal
import sys
import tomllib
import traceback
from collections import Counter
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import pytest

from case_files import CASE_FILES
from reports.cli import main

pytestmark = pytest.mark.slow  # a sample of the campaign through the whole CLI: a minute
from sim import case_to_toml
from sim.case import MEMORY_BUDGET_BYTES

EXAMPLES = CASE_FILES
COMMANDS = ("simulate", "certify")
BOTH = frozenset(COMMANDS)
#: Values that are invalid in every field of the schema (no field takes a free string or a boolean).
ALWAYS_BAD = ["[]", "{}", '"x"', "true", "1e400", "-1e999999999", "1e-999999999", "nan", "inf", "-inf",
              "9" * 5000, "[" * 200 + "]" * 200]
#: Values that some fields accept.
SOMETIMES_BAD = ["0", "-1", "1.5", "[[1.0, 2.0]]"]
#: Wall-clock limit of one run, past which it counts as a hang (generous: a loaded machine).
TIME_LIMIT_S = 180


@dataclass(frozen=True)
class Mutation:
    """One hostile document: its bytes (or a special path), format, class and which commands must reject it."""

    name: str
    kind: str
    fmt: str
    raw: bytes | None
    special: str | None
    must_reject: frozenset[str]


def _spec(text: str) -> dict:
    return tomllib.loads(text, parse_float=Decimal)


def _dump(spec: dict, fmt: str) -> bytes:
    return (json.dumps(spec, default=float) if fmt == "json" else case_to_toml(spec)).encode()


def _contradictions(spec: dict, rng: random.Random) -> list[tuple[str, dict, frozenset[str]]]:
    """Edits that make ``spec`` invalid by construction, each with the commands that must reject it."""
    out: list[tuple[str, dict, frozenset[str]]] = []

    def edit(label: str, fn, who: frozenset[str] = BOTH) -> None:
        new = copy.deepcopy(spec)
        fn(new)
        out.append((label, new, who))

    n = _agents(spec)
    graph = spec["graph"]
    edit("graph.seed beside edges or a fixed name", lambda s: s["graph"].update(seed=3))
    if "name" in graph:
        edit("graph.agents beside name", lambda s: s["graph"].update(agents=7))
    edit("graph: two names", lambda s: s["graph"].update(adjacency=[[0, 1], [1, 0]]))
    edit("graph: an edge to an unknown agent", lambda s: s["graph"].update(edges=[[1, n + 5]], agents=n) or s["graph"].pop("name", None))
    edit("graph: a self-loop", lambda s: s["graph"].update(edges=[[1, 1], [1, 2]]) or s["graph"].pop("name", None))
    edit("graph: a negative weight", lambda s: s["graph"].update(edges=[[1, 2, -1]]) or s["graph"].pop("name", None))
    if "leader" not in spec:
        edit("graph: no spanning tree", lambda s: s["graph"].clear() or s["graph"].update(edges=[[1, 2], [3, 2]], agents=3))
    else:
        edit("leader.listeners twice", lambda s: s["leader"].update(listeners=[2, 2]))
        edit("leader.sign = true", lambda s: s["leader"].update(sign=True))
        edit("leader.listeners: unknown agent", lambda s: s["leader"].update(listeners=[n + 1]))
        edit("leader.weights: wrong length", lambda s: s["leader"].update(weights=[1, 2, 3]))
    edit("agents: model beside A", lambda s: s["agents"].update(A=[[1]]))
    edit("agents: unknown model", lambda s: s["agents"].clear() or s["agents"].update(model="quadrotor"))
    edit("agents.B: wrong rows", lambda s: s["agents"].clear() or s["agents"].update(A=[[1, 0], [0, 1]], B=[[1], [0], [0]]))
    edit("gain: K beside Q and R", lambda s: s["gain"].update(K=[[1, 1]], Q="identity", R="identity"))
    edit("gain.K: wrong shape", lambda s: [s["gain"].pop(k, None) for k in ("Q", "R")] and s["gain"].update(K=[[1, 2, 3, 4, 5]]))
    edit("gain.c: a string", lambda s: s["gain"].update(c="1"))
    edit("unknown key in a section", lambda s: s["gain"].update(theta=Decimal("0.3")))
    edit("unknown top-level table", lambda s: s.update(simulation={"steps": 5}))
    edit("compensator: unknown key", lambda s: s.update(compensator={"theta": Decimal("0.3"), "theta_max": 1}))
    for i, attack in enumerate(spec.get("attack", [])):
        kind = attack.get("signal")
        stray = "seed" if kind in ("sin", "const", "imp") else "frequency"
        edit(f"attack.{stray} beside signal = {kind!r}",
             lambda s, i=i, stray=stray: s["attack"][i].update({stray: 4}))
        edit("attack.agent: unknown agent", lambda s, i=i: s["attack"][i].update(agent=n + 1))
        edit("attack.agent: zero", lambda s, i=i: s["attack"][i].update(agent=0))
        edit("attack.channel: unknown", lambda s, i=i: s["attack"][i].update(channel="both"))
        edit("attack.vector: wrong length", lambda s, i=i: s["attack"][i].update(vector=[1] * 7))
    edit("run.x0: wrong shape", lambda s: s.setdefault("run", {}).update(x0=[[1.0]]), frozenset({"simulate"}))
    edit("run.record: unknown field", lambda s: s.setdefault("run", {}).update(record=["x", "y"]), frozenset({"simulate"}))
    edit("run.steps: past the work limit", lambda s: s.setdefault("run", {}).update(steps=10**9), frozenset({"simulate"}))
    edit("run.steps: past the memory budget", lambda s: s.setdefault("run", {}).update(steps=4 * 10**6, record_every=1)
         or s["graph"].clear() or s["graph"].update(name="path:200"), frozenset({"simulate"}) if "leader" not in spec else BOTH)
    edit("graph.name: past the agent limit", lambda s: s["graph"].clear() or s["graph"].update(name="path:10000000"))
    edit("graph.name: random:1e22", lambda s: s["graph"].clear() or s["graph"].update(name="random:1e22"))
    edit("graph.name: complete:100000", lambda s: s["graph"].clear() or s["graph"].update(name="complete:100000"))
    edit("graph.name: path:²", lambda s: s["graph"].clear() or s["graph"].update(name="path:²"))
    rng.shuffle(out)
    return out


def _agents(spec: dict) -> int:
    from sim import Case

    return Case.from_dict(spec).graph.n


def mutations(count: int, seed: int = 0) -> list[Mutation]:
    """``count`` hostile documents, the same for the same ``seed``, over every class of issue 9."""
    rng = random.Random(seed)
    texts = [p.read_text() for p in EXAMPLES]
    specs = [_spec(t) for t in texts]
    contradictions = [_contradictions(s, random.Random(seed + i)) for i, s in enumerate(specs)]
    out: list[Mutation] = []
    specials = ["fifo", "directory", "dev-zero", "missing", "empty", "oversize", "json-list", "json-nan-seed"]
    kinds = ["truncate", "flip", "value-bad", "value-maybe", "unknown", "nest", "encoding", "contradiction"]
    for j in range(count):
        name = f"m{j:05d}"
        if j % 100 < len(specials) and j < 100 * len(specials):
            kind = specials[j // 100]
            out.append(_special(name, kind))
            continue
        which = rng.randrange(len(texts))
        fmt = rng.choice(["toml", "json"])
        doc = texts[which].encode() if fmt == "toml" else _dump(specs[which], "json")
        kind = kinds[j % len(kinds)]
        must: frozenset[str] = frozenset()
        if kind == "truncate":
            raw = doc[: rng.randrange(len(doc))]
        elif kind == "flip":
            raw = bytearray(doc)
            for _ in range(rng.randint(1, 4)):
                raw[rng.randrange(len(raw))] = rng.randrange(256)
            raw = bytes(raw)
        elif kind in ("value-bad", "value-maybe"):
            bad = rng.choice(ALWAYS_BAD if kind == "value-bad" else SOMETIMES_BAD)
            raw, path = _replace_value(specs[which], fmt, bad, rng)
            kind = f"{kind} {path} = {bad if len(bad) < 20 else bad[:8] + '...'}"
            must = BOTH if kind.startswith("value-bad") else frozenset()
        elif kind == "unknown":
            raw = doc + b"\n[bogus]\nx = 1\n" if fmt == "toml" else json.dumps({**json.loads(doc), "bogus": 1}).encode()
            must = BOTH
        elif kind == "nest":
            depth = rng.choice([40, 5000])
            raw = (doc + f"\n[zz]\nv = {'[' * depth}{']' * depth}\n".encode()) if fmt == "toml" \
                else b"[" * depth + doc + b"]" * depth
            must = BOTH
        elif kind == "encoding":
            raw = rng.choice([b"\xff", b"\xff\xfe", "# \xe9\n".encode("latin-1")]) + doc
            if rng.random() < 0.3:
                raw = doc.decode().encode("utf-16")
            must = BOTH
        else:
            label, spec, must = contradictions[which][j % len(contradictions[which])]
            raw, kind = _dump(spec, fmt), f"contradiction: {label}"
        out.append(Mutation(name, kind, fmt, raw, None, must))
    return out


def _replace_value(spec: dict, fmt: str, bad: str, rng: random.Random) -> tuple[bytes, str]:
    """``spec`` with one leaf value (at any depth) replaced by the literal ``bad``; and that leaf's path."""
    leaves: list[tuple[str, ...]] = []

    def walk(node: object, path: tuple[str, ...]) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + (k,))
        elif isinstance(node, list) and node and all(isinstance(v, dict) for v in node):
            for i, v in enumerate(node):
                walk(v, path + (str(i),))
        else:
            leaves.append(path)

    walk(spec, ())
    path = rng.choice(leaves)
    new = copy.deepcopy(spec)
    node: object = new
    for p in path[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    node[path[-1]] = "__BAD__"
    literal = {"nan": "NaN", "inf": "Infinity", "-inf": "-Infinity"}.get(bad, bad) if fmt == "json" else bad
    text = _dump(new, fmt).decode().replace('"__BAD__"', literal)
    return text.encode(), ".".join(p for p in path if not p.isdigit())


def _special(name: str, kind: str) -> Mutation:
    spec = _spec(EXAMPLES[0].read_text())
    spec["run"] = {**spec.get("run", {}), "seed": "__NAN__"}
    raw = {"empty": b"", "oversize": b"#" * (11 * 2**20) + b"\n", "json-list": b"[1, 2, 3]",
           "json-nan-seed": _dump(spec, "json").replace(b'"__NAN__"', b"NaN")}.get(kind)
    fmt = "json" if kind.startswith("json") else "toml"
    return Mutation(name, f"special: {kind}", fmt, raw, kind, BOTH)


@dataclass(frozen=True)
class Outcome:
    """What one command did with one mutation."""

    mutation: Mutation
    command: str
    status: str
    exit_code: int | None
    peak_bytes: int
    stderr: str


def _prepare(m: Mutation, folder: Path) -> Path:
    folder.mkdir()
    path = folder / f"case.{m.fmt}"
    if m.special == "fifo":
        os.mkfifo(path)
    elif m.special == "directory":
        path.mkdir()
    elif m.special == "dev-zero":
        path.symlink_to("/dev/zero")
    elif m.special == "missing":
        pass
    else:
        path.write_bytes(m.raw or b"")
    return path


_CONTEXT = multiprocessing.get_context("forkserver")
_CONTEXT.set_forkserver_preload(["reports.cli"])


def _child(argv: list[str], folder: Path) -> None:
    """Run the CLI in this (forked) process and exit with its status; never returns.

    Writes its peak memory at the start and the end (``.rss``) beside its output.
    """
    code = 97
    start = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    try:
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.alarm(TIME_LIMIT_S)
        os.chdir(folder)
        for fd, name in ((1, "stdout"), (2, "stderr")):
            out = os.open(folder.parent / f"{folder.name}.{name}", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(out, fd)
        # pytest's capture replaces sys.stdout and sys.stderr: write to the real descriptors
        sys.stdout, sys.stderr = os.fdopen(1, "w", closefd=False), os.fdopen(2, "w", closefd=False)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 98
        except BaseException:  # noqa: BLE001 - the campaign counts it
            traceback.print_exc()
            code = 99
        sys.stdout.flush()
        sys.stderr.flush()
        end = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        (folder.parent / f"{folder.name}.rss").write_text(f"{start} {end}")
    finally:
        os._exit(code)


def run_campaign(muts: list[Mutation], root: Path, workers: int = 2) -> list[Outcome]:
    """Run every mutation through both commands, ``workers`` children at a time."""
    jobs = [(m, c) for m in muts for c in COMMANDS]
    running: list[tuple[Any, Mutation, str, Path, set[str]]] = []
    outcomes: list[Outcome] = []
    for m, command in jobs:
        while len(running) >= workers:
            outcomes.append(_reap(running))
        folder = root / f"{m.name}-{command}"
        path = _prepare(m, folder)
        before = {p.name for p in folder.iterdir()} if folder.is_dir() else set()
        child = _CONTEXT.Process(target=_child, args=([command, str(path)], folder))
        child.start()
        running.append((child, m, command, folder, before))
    while running:
        outcomes.append(_reap(running))
    return outcomes


def _reap(running: list[tuple[Any, Mutation, str, Path, set[str]]]) -> Outcome:
    """Wait for the first child of ``running`` to end, remove it, and classify what it did."""
    while True:
        done = next((job for job in running if not job[0].is_alive()), None)
        if done is not None:
            break
        multiprocessing.connection.wait([job[0].sentinel for job in running], timeout=1.0)
    running.remove(done)
    child, m, command, folder, before = done
    child.join()
    rss = folder.parent / f"{folder.name}.rss"
    start, end = (int(v) for v in rss.read_text().split()) if rss.exists() else (0, 0)
    peak = max(0, end - start) * 1024
    err = (folder.parent / f"{folder.name}.stderr").read_text(errors="replace")
    code = child.exitcode
    after = {p.name for p in folder.iterdir()}
    lines = err.strip().splitlines()
    if code == -signal.SIGALRM:
        kind = "hang"
    elif "Traceback" in err or code in (97, 98, 99):
        kind = "traceback"
    elif peak > MEMORY_BUDGET_BYTES:
        kind = "memory"
    elif after != before:
        kind = "wrote"
    elif code == 3:
        kind = "internal"
    elif code == 2 and len(lines) == 1 and lines[0].startswith("dmas-verify: error:"):
        kind = "error"
    elif code in (0, 1) and not any(line.startswith("dmas-verify: error") for line in lines):
        kind = "accepted"
    else:
        kind = "other"
    return Outcome(m, command, kind, code, peak, err.strip()[-400:])


FAILURES = ("traceback", "internal", "hang", "memory", "wrote", "other")


def summarize(outcomes: list[Outcome]) -> tuple[Counter, list[Outcome], Counter]:
    """Counts by status, the silent acceptances, and the acceptances of maybe-valid mutations by class."""
    counts = Counter(o.status for o in outcomes)
    silent = [o for o in outcomes if o.status == "accepted" and o.command in o.mutation.must_reject]
    maybe = Counter(f"{o.command}: " + (o.mutation.kind.split(" ")[0] if o.mutation.kind.split(" ")[0] in ("flip", "truncate")
                                         else o.mutation.kind)
                    for o in outcomes if o.status == "accepted" and o.command not in o.mutation.must_reject)
    return counts, silent, maybe


def _report(outcomes: list[Outcome]) -> str:
    counts, silent, maybe = summarize(outcomes)
    files = len({o.mutation.name for o in outcomes})
    peak = max(o.peak_bytes for o in outcomes)
    lines = [f"{files} files, {len(outcomes)} runs: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())),
             f"silent acceptances: {len(silent)}; largest peak above a child's start: {peak / 2**20:.0f} MiB",
             "accepted maybe-valid mutations:"] + [f"  {k}: {v}" for k, v in sorted(maybe.items())]
    for o in [o for o in outcomes if o.status in FAILURES] + silent:
        lines.append(f"  {o.status}: {o.command} {o.mutation.name} ({o.mutation.kind}): exit {o.exit_code}: {o.stderr[-200:]}")
    return "\n".join(lines)


def _assert_clean(outcomes: list[Outcome]) -> None:
    counts, silent, _ = summarize(outcomes)
    report = _report(outcomes)
    print(report)
    assert not any(counts[k] for k in FAILURES), report
    assert not silent, report


def test_every_class_is_generated_and_marked() -> None:
    """The generator covers every class, deterministically, and marks the invalid-by-construction ones."""
    first, again = mutations(900, seed=3), mutations(900, seed=3)
    assert [m.raw for m in first] == [m.raw for m in again]
    kinds = {m.kind.split(":")[0].split(" ")[0] for m in first}
    assert {"truncate", "flip", "value-bad", "value-maybe", "unknown", "nest", "encoding", "contradiction", "special"} <= kinds
    assert all(m.must_reject for m in first if m.kind.split(" ")[0] in ("unknown", "nest", "encoding", "special:"))
    labels = {m.kind for m in first if m.kind.startswith("contradiction")}
    assert {"contradiction: graph.seed beside edges or a fixed name", "contradiction: leader.sign = true",
            "contradiction: leader.listeners twice", "contradiction: graph.name: random:1e22"} <= labels


def test_a_sample_of_the_campaign_is_clean(tmp_path: Path) -> None:
    """60 files of the campaign (specials included) through both commands: no failure, no silent acceptance."""
    muts = mutations(900, seed=1)
    sample = [m for m in muts if m.special][:8] + [m for m in muts if not m.special][:52]
    _assert_clean(run_campaign(sample, tmp_path))


@pytest.mark.campaign
def test_the_full_mutation_campaign_is_clean(tmp_path: Path) -> None:
    """Issue 9's measure: 3,000 mutated files through simulate and certify."""
    _assert_clean(run_campaign(mutations(3000, seed=0), tmp_path))
