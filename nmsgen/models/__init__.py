"""The bundled spec files, and a generator of N-link pendulum specs for tests and benchmarks."""
from __future__ import annotations

from pathlib import Path

_DIRECTORY = Path(__file__).parent


def bundled_names() -> tuple[str, ...]:
    """Names of the bundled models (the spec files' stems), sorted."""
    return tuple(sorted(p.stem for p in _DIRECTORY.glob("*.toml")))


def bundled_spec(name: str) -> Path:
    """Path of bundled spec ``name`` (see :func:`bundled_names`)."""
    path = _DIRECTORY / f"{name}.toml"
    if not path.is_file():
        from ..errors import ModelError

        raise ModelError(f"no bundled model '{name}'; bundled: {', '.join(bundled_names())}")
    return path


def pendulum_chain_spec(links: int, length: float = 0.4, mass: float = 1.0, width: float = 0.04,
                        initial_angle_deg: float = 30.0) -> str:
    """TOML text of a planar chain of ``links`` identical uniform links hanging from a fixed base.

    The base is horizontal along +x; the first joint sits at its distal end (the origin of the
    world frame is the base's proximal end). Every joint starts at ``initial_angle_deg`` so the
    chain is bent and moves under gravity. Each link has a named point ``tip_<i>`` at its end and
    the last link carries an external force ``tip_force``.
    """
    if links < 1:
        raise ValueError("a chain needs at least one link")
    lines = [
        "[model]",
        f'name = "chain_{links}"',
        f'description = "planar {links}-link pendulum chain (generated)"',
        "",
        "[[segments]]",
        'name = "base"',
        "length = 0.1",
        "fixed = true",
    ]
    for i in range(1, links + 1):
        lines += ["", "[[segments]]", f'name = "link_{i}"', f"length = {length!r}",
                  f"mass = {mass!r}", f"width = {width!r}"]
    for i in range(1, links + 1):
        parent = "base" if i == 1 else f"link_{i - 1}"
        first = -90.0 + initial_angle_deg if i == 1 else initial_angle_deg
        lines += ["", "[[joints]]", f'name = "joint_{i}"', f'parent = "{parent}"',
                  f'child = "link_{i}"', f"initial_angle_deg = {first!r}"]
    for i in range(1, links + 1):
        lines += ["", "[[points]]", f'name = "tip_{i}"', f'segment = "link_{i}"', 'position = "distal"']
    lines += ["", "[[forces]]", 'name = "tip_force"', f'point = "tip_{links}"', ""]
    return "\n".join(lines)
