"""The progress of long runs (``report``, ``check``, ``sweep``): a :mod:`tqdm` bar on a terminal.

On a terminal the bar counts the parts as they finish (in whatever order the workers end
them), and its clock is redrawn every :data:`REFRESH_S` seconds even while no part
finishes. Off a terminal (pipes, CI logs) there is no bar: a run that reports finished
claims (:meth:`Progress.finished`) prints one plain line per claim instead, and nothing
else. ``--quiet`` writes nothing at all.
"""

from __future__ import annotations

import threading
from typing import TextIO

from tqdm import tqdm

#: Seconds between two redraws of the bar's clock.
REFRESH_S = 1.0


def _is_terminal(stream: TextIO) -> bool:
    """Whether ``stream`` is a terminal (a closed or unusual stream is not)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """A progress bar on ``stream``, shown only when it is a terminal and not ``quiet``.

    Parameters
    ----------
    stream : text stream
        Where the bar is drawn (stderr).
    quiet : bool
        No bar and no lines at all.
    total : int
        How many units the run has.
    unit : str
        What one unit is ("part", "point", "figure").
    refresh_s : float
        Seconds between redraws of an idle bar (its clock keeps running).
    """

    def __init__(self, stream: TextIO, quiet: bool, total: int, unit: str, refresh_s: float = REFRESH_S) -> None:
        self.stream, self.quiet = stream, quiet
        self.terminal = not quiet and _is_terminal(stream)
        self.bar = tqdm(total=total, unit=unit, file=stream, disable=quiet or not self.terminal,
                        dynamic_ncols=True, leave=False)
        self._stop = threading.Event()
        self._ticker: threading.Thread | None = None
        if not self.bar.disable:
            self._ticker = threading.Thread(target=self._tick, args=(refresh_s,), name="progress-clock", daemon=True)
            self._ticker.start()

    def _tick(self, every: float) -> None:
        while not self._stop.wait(every):
            self.bar.refresh()

    def done(self, note: str, count: int = 1) -> None:
        """``count`` more units done; ``note`` is shown beside the bar. Safe from another thread."""
        self.bar.set_postfix_str(note, refresh=False)
        self.bar.update(count)

    def finished(self, line: str) -> None:
        """Report one finished item (a claim): above the bar on a terminal, a plain line elsewhere."""
        if self.quiet:
            return
        if self.terminal:
            tqdm.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """Stop the clock and remove the bar."""
        self._stop.set()
        if self._ticker is not None:
            self._ticker.join()
        self.bar.close()
