"""The report folder swap: every intermediate state a kill can leave is recovered."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from reports.files import (
    make_staging,
    old_copy,
    recover_folder,
    swap_folder,
    write_text_atomic,
)


def _report(folder: Path, text: str) -> Path:
    folder.mkdir()
    (folder / "paper-verification.md").write_text(text)
    (folder / "figures").mkdir()
    (folder / "figures" / "a.png").write_text(text)
    return folder


def _whole(folder: Path) -> str:
    text = (folder / "paper-verification.md").read_text()
    assert (folder / "figures" / "a.png").read_text() == text
    return text


def _dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True)
    return int(proc.stdout)


def test_swap_replaces_the_folder_and_leaves_nothing_beside_it(tmp_path: Path) -> None:
    out = _report(tmp_path / "paper", "old")
    new = make_staging(out)
    (new / "paper-verification.md").write_text("new")
    (new / "figures").mkdir()
    (new / "figures" / "a.png").write_text("new")
    swap_folder(new, out)
    assert _whole(out) == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]


def test_kill_between_the_renames_restores_the_old_report(tmp_path: Path) -> None:
    # the state after "paper -> .paper.old", before ".paper.staging-PID-x -> paper"
    _report(old_copy(tmp_path / "paper"), "old")
    _report(tmp_path / f".paper.staging-{_dead_pid()}-abc", "new")
    recover_folder(tmp_path / "paper")
    assert _whole(tmp_path / "paper") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]


def test_kill_before_the_old_copy_is_removed_keeps_the_new_report(tmp_path: Path) -> None:
    _report(tmp_path / "paper", "new")
    _report(old_copy(tmp_path / "paper"), "old")
    recover_folder(tmp_path / "paper")
    assert _whole(tmp_path / "paper") == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]


def test_stale_staging_folders_are_cleaned_and_live_ones_kept(tmp_path: Path) -> None:
    _report(tmp_path / "paper", "current")
    _report(tmp_path / f".paper.staging-{_dead_pid()}-k1ll3d", "partial")
    _report(tmp_path / ".paper.a1b2_c3d", "partial, former naming")
    live = _report(tmp_path / f".paper.staging-{os.getpid()}-live", "being written")
    (tmp_path / ".paper.notes").write_text("a file, not ours")
    recover_folder(tmp_path / "paper")
    assert _whole(tmp_path / "paper") == "current"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".paper.notes", live.name, "paper"]


@pytest.mark.parametrize("step", ["before-swap", "after-first-rename", "after-second-rename", "done"])
def test_every_step_of_the_swap_leaves_the_old_or_the_new_report_whole(tmp_path: Path, step: str) -> None:
    """Reproduce the disk after a kill at each step of :func:`swap_folder`, then the next run."""
    out = tmp_path / "paper"
    _report(out, "old")
    staging = tmp_path / f".paper.staging-{_dead_pid()}-step"
    _report(staging, "new")
    if step != "before-swap":
        out.rename(old_copy(out))
    if step in ("after-second-rename", "done"):
        staging.rename(out)
    if step == "done":
        import shutil

        shutil.rmtree(old_copy(out))
    recover_folder(out)
    assert _whole(out) == ("old" if step in ("before-swap", "after-first-rename") else "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]
    # and the next swap works from there
    fresh = make_staging(out)
    (fresh / "paper-verification.md").write_text("next")
    (fresh / "figures").mkdir()
    (fresh / "figures" / "a.png").write_text("next")
    swap_folder(fresh, out)
    assert _whole(out) == "next" and sorted(p.name for p in tmp_path.iterdir()) == ["paper"]


def test_a_failed_second_rename_puts_the_old_report_back(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = _report(tmp_path / "paper", "old")
    new = make_staging(out)
    real = Path.rename

    def failing(self: Path, target: Path) -> Path:
        if self == new:
            raise OSError("disk gone")
        return real(self, target)

    monkeypatch.setattr(Path, "rename", failing)
    with pytest.raises(OSError, match="disk gone"):
        swap_folder(new, out)
    assert _whole(out) == "old"


def test_write_text_atomic_replaces_a_file(tmp_path: Path) -> None:
    f = tmp_path / "a.md"
    f.write_text("old")
    write_text_atomic(f, "new")
    assert f.read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["a.md"]
