"""Packaging: the wheel ships every package and the code-generation template.

The end-to-end check (build the wheel, install it into a fresh environment, use it from outside
the repository) is `make wheel-check` (tests/wheel_check.sh), run by CI.
"""
from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _setuptools_config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]


def test_every_subpackage_of_nmsgen_is_listed_in_pyproject():
    """The package list is explicit (templates/ is mapped in); a new subpackage must be added."""
    on_disk = {".".join(init.parent.relative_to(ROOT).parts) for init in (ROOT / "nmsgen").rglob("__init__.py")}
    assert set(_setuptools_config()["packages"]) == on_disk | {"nmsgen.templates"}


def test_the_top_level_templates_directory_is_the_package_nmsgen_templates():
    config = _setuptools_config()
    assert config["package-dir"]["nmsgen.templates"] == "templates"
    assert "*.tmpl" in config["package-data"]["nmsgen.templates"]
    shipped = resources.files("nmsgen.templates").joinpath("model_module.py.tmpl")
    assert shipped.read_bytes() == (ROOT / "templates" / "model_module.py.tmpl").read_bytes()
