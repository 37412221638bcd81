"""One step of the classical fourth-order Runge–Kutta method (RK4), the one the integrators share.

:func:`rk4_step` is written over whatever supports ``+`` and ``*`` by a step: CasADi SX/MX
expressions (the simulate stage's ``rk4`` method and the preflex-design study's unrolled
simulation, whose gradients are then exact derivatives of the discrete map) and NumPy arrays (the
delayed RK4 of :mod:`nmsgen.delayed`, whose rate takes the stored history at each stage).
"""
from __future__ import annotations

from typing import Callable, TypeVar

#: A state: a CasADi expression or a NumPy array.
State = TypeVar("State")

#: The rate ``(c, x) -> ẋ`` at the stage a fraction ``c`` (0, 1/2, 1/2, 1) of the step in.
StageRate = Callable[[float, State], State]


def rk4_step(rate: StageRate, x: State, h, k1: State | None = None) -> State:
    """``x`` one classical RK4 step ``h`` (s; a number or a CasADi symbol) later:
    ``x + h/6 (k1 + 2 k2 + 2 k3 + k4)`` with ``k1 = rate(0, x)``, ``k2 = rate(1/2, x + h/2 k1)``,
    ``k3 = rate(1/2, x + h/2 k2)``, ``k4 = rate(1, x + h k3)``. ``k1`` may be given when the caller
    has already evaluated the rate at the step's start."""
    if k1 is None:
        k1 = rate(0.0, x)
    k2 = rate(0.5, x + h / 2 * k1)
    k3 = rate(0.5, x + h / 2 * k2)
    k4 = rate(1.0, x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
