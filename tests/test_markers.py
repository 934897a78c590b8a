"""The fast subset: the ``slow`` marker is registered, README names both commands, and every source
module's test module keeps tests outside it (``pytest -m "not slow"`` still tests every module)."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "verify", "theorems", "reports", "benchmarks")


def _is_slow_mark(node: ast.expr) -> bool:
    """``pytest.mark.slow`` itself (a parameter's ``marks=`` does not make the whole test slow)."""
    return isinstance(node, ast.Attribute) and node.attr == "slow" and ast.unparse(node) == "pytest.mark.slow"


def _tests(path: Path) -> tuple[list[str], list[str]]:
    """The module's test functions: (all, those marked slow as a whole, by decorator or ``pytestmark``)."""
    tree = ast.parse(path.read_text())
    whole = any(isinstance(n, ast.Assign) and any(getattr(t, "id", None) == "pytestmark" for t in n.targets)
                and "pytest.mark.slow" in ast.unparse(n.value) for n in tree.body)
    tests = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name.startswith("test_")]
    slow = [n.name for n in tests if whole or any(_is_slow_mark(d) for d in n.decorator_list)]
    return [n.name for n in tests], slow


def test_the_slow_marker_is_registered_and_readme_gives_both_commands() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert "--strict-markers" in config["addopts"]  # an unregistered or misspelt marker is an error
    assert any(m.startswith("slow:") for m in config["markers"])
    readme = (ROOT / "README.md").read_text()
    assert 'python -m pytest -m "not slow"' in readme
    assert 'python -m pip install -e ".[test]" && python -m pytest\n' in readme  # the full suite stays the test command


def test_the_marker_is_used_and_every_source_modules_tests_keep_a_fast_one() -> None:
    marked = 0
    for path in sorted((ROOT / "tests").rglob("test_*.py")):
        tests, slow = _tests(path)
        marked += len(slow)
        module = path.relative_to(ROOT / "tests").with_name(path.stem.removeprefix("test_") + ".py")
        if module.parts[0] in PACKAGES and (ROOT / module).is_file() and tests:
            assert len(slow) < len(tests), f"{path.relative_to(ROOT)}: every test is slow; {module} is not in the fast subset"
    assert marked >= 10


def test_no_two_test_modules_share_a_file_name() -> None:
    """The test folders are rootdir-less (no ``__init__.py``): two ``test_x.py`` in different folders stop the whole
    collection with an import file mismatch, so a source module whose name another package already uses gets a
    test module of its own name."""
    names: dict[str, Path] = {}
    for path in sorted((ROOT / "tests").rglob("test_*.py")):
        assert path.name not in names, f"{path.relative_to(ROOT)} and {names[path.name].relative_to(ROOT)}"
        names[path.name] = path
