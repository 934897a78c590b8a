"""A small TOML writer for cases (the schema's tables, arrays of tables and inline values).

Numbers are written so that reading the text back gives the same values: a float as
its shortest round-trip decimal (``repr``), a :class:`decimal.Decimal` as its exact
digits. A case read from a file with :func:`sim.read_spec` and written again keeps
every value as the user wrote it.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal
from typing import Any

import numpy as np


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, Decimal):
        if not v.is_finite():
            raise ValueError(f"cannot write the non-finite number {v} as a case value")
        if v and abs(v.adjusted()) > 15:  # an exponent keeps 1E+300 short (and within the digit limit)
            return format(v, "e")  # every digit as written, e.g. 1.50e+20
        text = format(v, "f")  # the exact decimal
        return text if "." in text else text + ".0"
    if isinstance(v, np.floating):
        v = float(v)
    if isinstance(v, float):
        if math.isnan(v) or math.isinf(v):
            raise ValueError(f"cannot write the non-finite number {v} as a case value")
        return repr(v)
    if isinstance(v, str):
        # a JSON string with non-ASCII characters kept as they are (not as surrogate pairs) is a
        # valid TOML basic string: JSON escapes the control characters TOML forbids, but DEL
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")  # DEL: a control character TOML forbids
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def case_to_toml(case: dict[str, Any]) -> str:
    """TOML text of a case dict: top-level tables, ``[[attack]]`` arrays of tables."""
    lines: list[str] = []
    for key, value in case.items():
        if isinstance(value, dict):
            lines.append(f"[{key}]")
            lines += [f"{k} = {_value(v)}" for k, v in value.items()]
            lines.append("")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for table in value:
                lines.append(f"[[{key}]]")
                lines += [f"{k} = {_value(v)}" for k, v in table.items()]
                lines.append("")
        else:
            lines.insert(0, f"{key} = {_value(value)}")
    return "\n".join(lines).rstrip() + "\n"
