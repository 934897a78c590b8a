"""The certificate checker: re-verifies a dmas-verify certificate (format version 1) without the
engine, with the standard library and python-flint only.

``check(document)`` and ``check_file(path)`` give a :class:`Result`; ``python -m checker
CERT...`` prints one line per certificate. The format is docs/certificates.md; its JSON
Schema is ``checker/schema.json``.
"""

from .document import FORMAT, VERSION, Result, Unreadable, check, check_file

__all__ = ["FORMAT", "VERSION", "Result", "Unreadable", "check", "check_file"]
