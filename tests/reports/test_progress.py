"""The progress bar: silent off a terminal but for finished claims, a clock that keeps running on one."""

from __future__ import annotations

import io
import time

from reports.progress import Progress


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_off_a_terminal_only_finished_claims_are_written_one_plain_line_each() -> None:
    stream = io.StringIO()
    progress = Progress(stream, False, 3, "part")
    progress.done("theorem-1: known cases")
    progress.finished("theorem-1: holds")
    progress.finished("theorem-2.2: refuted")
    progress.close()
    assert stream.getvalue() == "theorem-1: holds\ntheorem-2.2: refuted\n"


def test_quiet_writes_nothing_even_on_a_terminal() -> None:
    stream = Terminal()
    progress = Progress(stream, True, 3, "part")
    progress.done("x")
    progress.finished("theorem-1: holds")
    progress.close()
    assert stream.getvalue() == ""


def test_on_a_terminal_the_clock_is_redrawn_while_nothing_finishes_and_stops_on_close() -> None:
    stream = Terminal()
    progress = Progress(stream, False, 2, "part", refresh_s=0.02)
    start = stream.getvalue().count("\r")
    deadline = time.monotonic() + 5
    while stream.getvalue().count("\r") < start + 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert stream.getvalue().count("\r") >= start + 3  # redrawn with no done() at all
    progress.finished("theorem-1: holds")
    progress.close()
    assert progress._ticker is not None and not progress._ticker.is_alive()
    assert "theorem-1: holds\n" in stream.getvalue()


def test_a_quiet_bar_never_touches_its_stream_even_a_closed_one() -> None:
    stream = io.StringIO()
    stream.close()
    progress = Progress(stream, True, 3, "part")
    progress.done("x")
    progress.finished("theorem-1: holds")
    progress.close()  # no ValueError: I/O operation on closed file
    assert Progress(stream, False, 1, "part").terminal is False
