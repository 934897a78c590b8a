"""The Markdown certificate of ``dmas-verify certify --out FILE.md``.

It renders stored Verdicts; it decides nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from verify import Status, Verdict

ADVICE = {
    "dare": "Check that (A, B) is stabilizable and that Q1, R1 are symmetric positive definite; a closed loop on the unit circle means the weights are degenerate (e.g. Q1 = 0).",
    "consensus": "Choose c inside the admissible interval of the sync-region check, or redesign K (e.g. another Q1, R1) so that every c lambda_i lies in the Schur region of A - sBK.",
    "sync-region": "The guaranteed disk is only sufficient: if consensus is proved, the design is fine; otherwise move c so that every c lambda_i lies within |1 - s| < r of the DARE disk.",
    "compensator": "The loop on (x - xhat, d) must be Schur: without a leader, a marginally stable A keeps its eigenvalues on the consensus direction, which the compensator cannot act on; pin the network to a leader or accept a bounded drift.",
    "theorem-5-conditions": "Theorem 5's ranges are sufficient conditions; if they cannot hold together with the Schur condition, the theorem gives no guarantee for this model and graph, whatever theta is.",
    "hinf": "A gain without a certificate usually comes from a loop that is not certified Schur; the frequency-sweep lower bound in the evidence still shows the size of the gain.",
}


def _value(v: Any) -> str:
    """A compact, Markdown-safe rendering of an evidence value."""
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict) and set(v) == {"re", "im"}:
        return f"{v['re']:.6g}{v['im']:+.6g}j"
    if isinstance(v, list) and len(v) <= 8 and all(isinstance(x, list) and len(x) <= 8 for x in v):
        return "[" + "; ".join(", ".join(_value(y) for y in x) for x in v) + "]"
    if isinstance(v, list) and len(v) <= 12 and all(not isinstance(x, (list, dict)) for x in v):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict) and len(v) <= 10 and all(not isinstance(x, (list, dict)) for x in v.values()):
        return ", ".join(f"{k} = {_value(x)}" for k, x in v.items())
    if isinstance(v, (list, dict)):
        return f"({len(v)} entries, see the JSON)"
    return str(v)


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\r\n", " ").replace("\r", " ").replace("\n", " ")


def _rows(items: list[dict[str, Any]]) -> list[str]:
    keys = [k for k in items[0] if not isinstance(items[0][k], (dict,)) or set(items[0][k]) == {"re", "im"}]
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for item in items:
        lines.append("| " + " | ".join(_cell(_value(item.get(k))) for k in keys) + " |")
    return lines


def render_certificate(source: str, checks: list[Verdict], figure: str | None) -> str:
    """Markdown for the checks of one design; ``figure`` is the region figure's relative path."""
    lines = [f"# Certificate: `{source}`", "", "| check | status | summary |", "|---|---|---|"]
    for v in checks:
        lines.append(f"| `{v.id}` | **{v.status.value}** | {_cell(v.summary)} |")
    lines.append("")
    lines.append("Statuses: **proved** = rigorous certificate (exact or ball arithmetic); **holds** = numeric checks "
                 "passed, not a proof; **refuted** = counterexample re-checked; **vacuous** = the check's hypotheses "
                 "cannot hold; **inconclusive** = not decided.")
    for v in checks:
        lines += ["", f"## `{v.id}`: {v.status.value}", "", v.summary, ""]
        scalars = {k: x for k, x in v.evidence.items() if not isinstance(x, list) or not x or not isinstance(x[0], dict)}
        tables = {k: x for k, x in v.evidence.items() if k not in scalars}
        if scalars:
            lines += ["| evidence | value |", "|---|---|"]
            lines += [f"| {k} | {_cell(_value(x))} |" for k, x in scalars.items()]
        for k, items in tables.items():
            lines += ["", f"**{k}**", ""] + _rows(items)
        if v.tolerance:
            lines += ["", "Tolerance: " + ", ".join(f"{k} = {_value(x)}" for k, x in v.tolerance.items())]
        if v.id == "sync-region" and figure:
            lines += ["", f"![synchronization region]({figure})"]
        if v.status in (Status.REFUTED, Status.INCONCLUSIVE, Status.VACUOUS) and v.id in ADVICE:
            lines += ["", f"*What to change:* {ADVICE[v.id]}"]
    return "\n".join(lines) + "\n"


def figure_path(out: Path) -> Path:
    """Where the region figure of a certificate at ``out`` goes (beside it)."""
    return out.with_name(out.stem + "-region.png")
