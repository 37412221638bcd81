"""Spec texts shared by several test modules, read from tests/specs/; not a test module.

``DOUBLE``: a 3-D double pendulum (a hinge, then a universal joint). ``SPHERICAL``: a
spherical-joint pendulum with a full inertia tensor (products of inertia).
Used by the spatial tests (tests/symbolic/test_spatial.py) and the MuJoCo cross-check
(tests/crosscheck/test_mujoco_crosscheck.py).
"""
from __future__ import annotations

from pathlib import Path

SPECS = Path(__file__).resolve().parents[1] / "specs"

DOUBLE = (SPECS / "double.toml").read_text(encoding="utf-8")
SPHERICAL = (SPECS / "spherical.toml").read_text(encoding="utf-8")
