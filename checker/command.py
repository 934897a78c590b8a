"""``python -m checker CERT...``: one line per certificate; exit 0 iff all verified, 1 if any was
rejected, 2 if any could not be read (or no file was named)."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from .document import Unreadable, check_file


def main(argv: Sequence[str] | None = None) -> int:
    """Check each certificate named in ``argv`` (default ``sys.argv[1:]``) and print its line."""
    paths = list(sys.argv[1:] if argv is None else argv)
    if not paths or any(p.startswith("-") for p in paths):
        print("usage: python -m checker CERT.json [CERT.json ...]", file=sys.stderr)
        return 2
    status = 0
    for path in paths:
        try:
            result = check_file(path)
        except Unreadable as exc:
            print(f"{path}: UNREADABLE: {exc}")
            status = 2
            continue
        print(result.line(path))
        if not result.ok:
            status = max(status, 1)
    return status
