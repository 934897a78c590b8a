"""The one error class of the simulator layer: bad input, named precisely."""

from __future__ import annotations


class CaseError(ValueError):
    """Raised when an input object (graph, model, attack, case) is invalid.

    The message is one line that names the field, what was expected and what was
    found, e.g. ``"agents.B: has 3 rows; expected 2 (the rows of A)"``.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``"attack[2].agent"``.
    message : str
        What was expected and what was found.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)

    def __reduce__(self) -> tuple[type[CaseError], tuple[str, str]]:
        """Pickle (and copy) by the two arguments, so the error crosses process boundaries."""
        return (type(self), (self.field, self.message))

    def within(self, prefix: str) -> CaseError:
        """Return the same error with ``prefix`` prepended to its field path."""
        if not prefix:
            return self
        field = f"{prefix}.{self.field}" if self.field else prefix
        if self.field.startswith("["):
            field = f"{prefix}{self.field}"
        return CaseError(field, self.message)
