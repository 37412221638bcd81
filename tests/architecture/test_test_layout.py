"""The test suite's own layout: test modules grouped by stage, and no test module importing another.

Every test module under tests/ is parsed with ``ast`` (nothing is imported). Shared code lives in
non-test modules (tests/conftest.py, tests/support/), which any test module may import.
"""
from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
STAGES = {"spec", "symbolic", "codegen", "compiled", "simulate", "analyses", "optimal", "studies", "cli", "crosscheck",
          "matrix", "architecture", "osim", "exporters", "sweeps", "comparison"}   # osim: the .osim importer (spec stage)
TEST_MODULES = sorted(path for path in TESTS.rglob("test_*.py") if "node_modules" not in path.parts)


def imported_modules(path: Path) -> set[str]:
    """Every module name an ``import`` or ``from ... import`` statement of the file names."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module is not None:
            names.add(node.module)
    return names


def test_the_suite_is_found():
    assert len(TEST_MODULES) > 30


def test_no_test_module_imports_another():
    offenders = {f"{path.relative_to(TESTS)} imports {name}"
                 for path in TEST_MODULES for name in imported_modules(path)
                 if any(part.startswith("test_") for part in name.split("."))}
    assert not offenders, "shared test code belongs in tests/support/, not in a test module: " + "; ".join(
        sorted(offenders))


def test_every_test_module_is_in_a_stage_directory():
    misplaced = [str(path.relative_to(TESTS)) for path in TEST_MODULES
                 if len(path.relative_to(TESTS).parts) != 2 or path.parent.name not in STAGES]
    assert not misplaced, f"test modules belong in tests/<stage>/ ({', '.join(sorted(STAGES))}): {misplaced}"


def test_test_module_names_are_unique():
    # The stage directories are not packages: pytest imports each test module by its file name.
    names = [path.name for path in TEST_MODULES]
    assert len(names) == len(set(names)), sorted({name for name in names if names.count(name) > 1})
