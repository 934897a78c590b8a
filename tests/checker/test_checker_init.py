"""The checker package: its public API, and its size and imports (standard library and flint only,
never the engine), read from the source with ast."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import checker

SOURCE = Path(checker.__file__).parent
#: Most non-blank lines of checker/*.py together.
MAX_LINES = 1000


def _imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
        elif isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) in (
                "__import__", "import_module"):
            found.add("<dynamic import>")
    return found


def test_the_checker_imports_only_the_standard_library_and_flint() -> None:
    modules = sorted(SOURCE.glob("*.py"))
    assert len(modules) >= 5
    for path in modules:
        outside = {m for m in _imports(path) if m not in sys.stdlib_module_names and m != "flint" and m != "__future__"}
        assert not outside, f"{path.name} imports {sorted(outside)}"


def test_the_engines_packages_are_caught() -> None:
    tree = "import numpy\nfrom verify import kernel\nfrom sim.values import matrix\n"
    found = {node.names[0].name.split(".")[0] if isinstance(node, ast.Import) else str(node.module).split(".")[0]
             for node in ast.parse(tree).body if isinstance(node, (ast.Import, ast.ImportFrom))}
    assert found - set(sys.stdlib_module_names) == {"numpy", "verify", "sim"}


def test_the_checker_is_at_most_a_thousand_lines() -> None:
    lines = sum(1 for path in SOURCE.glob("*.py") for line in path.read_text().splitlines() if line.strip())
    assert 0 < lines <= MAX_LINES, f"checker/*.py: {lines} non-blank lines; at most {MAX_LINES}"


def test_the_public_api() -> None:
    assert set(checker.__all__) == {"FORMAT", "VERSION", "Result", "Unreadable", "check", "check_file"}
    assert (checker.FORMAT, checker.VERSION) == ("dmas-verify certificate", 1)
    assert checker.Result.__dataclass_params__.frozen  # type: ignore[attr-defined]
    assert [f for f in checker.Result.__dataclass_fields__][:7] == [
        "ok", "kind", "verdict", "failed_step", "reason", "complete", "values_rederived"]
    assert (SOURCE / "schema.json").is_file() and (SOURCE / "py.typed").is_file()
