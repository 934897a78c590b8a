"""Atomic file output: a failed or interrupted write leaves the previous file whole.

Files are written to a temporary file and renamed over the destination
(:func:`write_atomic`). Folders (the paper report) are built in a staging folder and
swapped in by a recoverable protocol (:func:`swap_folder`, :func:`recover_folder`).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO


def write_atomic(path: str | Path, write: Callable[[IO[bytes]], None]) -> None:
    """Call ``write`` on a temporary file beside ``path``, then rename it over ``path``.

    Parameters
    ----------
    path : str or Path
        The destination; its folder must exist.
    write : callable
        Receives the open binary temporary file.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def publish_together(items: list[tuple[str | Path, Callable[[IO[bytes]], None]]]) -> None:
    """Write every ``(path, write)`` to a temporary file beside its path, then rename them all.

    Nothing is renamed until every file is written; if a write fails, the temporary files are
    removed and no destination is touched. If a later rename fails, the files already renamed
    are removed again, so the set is published together or not at all.
    """
    staged: list[tuple[Path, str]] = []
    try:
        for path, write in items:
            path = Path(path)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            staged.append((path, tmp))
            with os.fdopen(fd, "wb") as handle:
                write(handle)
                handle.flush()
                os.fsync(handle.fileno())
    except BaseException:
        for _, tmp in staged:
            Path(tmp).unlink(missing_ok=True)
        raise
    done: list[Path] = []
    try:
        for path, tmp in staged:
            os.replace(tmp, path)
            done.append(path)
    except BaseException:
        for path in done:
            path.unlink(missing_ok=True)
        for _, tmp in staged:
            Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_atomic(path, lambda handle: handle.write(text.encode("utf-8")))


# ---------------------------------------------------------------- folder swap (reports)
#: Staging folders are named ``.NAME.staging-PID-XXXX`` beside the folder ``NAME`` they replace.
STAGING_TAG = "staging"


def old_copy(out: Path) -> Path:
    """Where the previous folder waits during a swap: ``.NAME.old`` beside ``out``."""
    return out.with_name(f".{out.name}.old")


def make_staging(out: Path) -> Path:
    """A fresh staging folder beside ``out`` whose name carries this process id."""
    return Path(tempfile.mkdtemp(prefix=f".{out.name}.{STAGING_TAG}-{os.getpid()}-", dir=out.parent))


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _stale_staging(out: Path) -> list[Path]:
    """Staging folders of ``out`` left by a run that no longer runs.

    ``.NAME.staging-PID-*`` of a dead process, and the ``.NAME.XXXXXXXX`` folders of the
    former naming (no process id; those are only ever left by a killed run).
    """
    stale = []
    prefix = f".{out.name}."
    for path in out.parent.glob(f".{out.name}.*"):
        rest = path.name[len(prefix):]
        if not path.is_dir() or path.is_symlink() or rest == "old":
            continue
        if rest.startswith(f"{STAGING_TAG}-"):
            pid = rest[len(STAGING_TAG) + 1:].split("-", 1)[0]
            if pid.isascii() and pid.isdigit() and not _alive(int(pid)):
                stale.append(path)
        elif len(rest) == 8 and rest.isascii() and rest.replace("_", "a").isalnum():
            stale.append(path)
    return sorted(stale)


def recover_folder(out: str | Path) -> None:
    """Finish or undo an interrupted :func:`swap_folder` of ``out`` and remove stale staging.

    - ``out`` missing and ``.NAME.old`` present (killed between the two renames): the old
      folder is renamed back, so the previous report is whole again;
    - both present (killed before the old copy was removed): the old copy is removed;
    - staging folders of dead runs are removed.
    """
    import shutil

    out = Path(out)
    if not out.parent.is_dir():
        return
    old = old_copy(out)
    if old.is_dir():
        if out.exists():
            shutil.rmtree(old, ignore_errors=True)
        else:
            old.rename(out)
    for path in _stale_staging(out):
        shutil.rmtree(path, ignore_errors=True)


def swap_folder(new: str | Path, out: str | Path) -> None:
    """Put the finished folder ``new`` in place of ``out`` (which may not exist).

    Protocol: ``out -> .NAME.old``, ``new -> out``, remove ``.NAME.old``. A kill at any
    point leaves either ``out`` whole (old or new) or ``.NAME.old`` whole with ``out``
    missing, which :func:`recover_folder` (run by the next swap) renames back.
    """
    import shutil

    new, out = Path(new), Path(out)
    recover_folder(out)
    if out.exists():
        old = old_copy(out)
        out.rename(old)
        try:
            new.rename(out)
        except BaseException:
            old.rename(out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        new.rename(out)
