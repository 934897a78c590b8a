"""Every certificate of the committed report (reports/paper/certificates/) verifies."""

from __future__ import annotations

from pathlib import Path

import pytest

from checker import check_file

FOLDER = Path(__file__).resolve().parents[2] / "reports" / "paper" / "certificates"


@pytest.mark.skipif(not FOLDER.is_dir(), reason="reports/paper/certificates/ is not committed yet")
def test_every_committed_certificate_verifies() -> None:
    paths = sorted(FOLDER.glob("*.json"))
    assert paths, f"{FOLDER} holds no certificate"
    rejected = [line for line in (check_file(p).line(p.name) for p in paths) if "REJECTED" in line]
    assert not rejected, f"{len(rejected)} of {len(paths)} rejected; first: {rejected[0]}"
