"""Activation Fact of one fiber population: the link from neural input to the contractile element.

Kinds (the spec's ``activation``):

* ``constant`` — a parameter, held for the whole simulation (the chapter's reflex-free study);
* ``input`` — a piecewise-constant model input, applied directly;
* ``first_order`` — excitation e (an input) filtered to activation a:
  ``da/dt = (e − a)/T`` with ``T = rise_time`` while e > a and ``fall_time`` otherwise
  (the usual simplification; Virtual Muscle 4 uses about 30 ms and 150 ms);
* ``virtual_muscle`` — the Virtual Muscle activation dynamics (Song et al. 2008; Brown & Loeb
  2000 section 2) driven by the firing rate f_env (an input, in units of f0.5):
  rise/fall ``d f_int/dt = (f_env − f_int)/T_f``, ``d f_eff/dt = (f_int − f_eff)/T_f`` with
  ``T_f = Tf1 L² + Tf2 f_env`` while f_eff rises and ``(Tf3 + Tf4 Af)/L`` while it falls; length
  lag ``d L_eff/dt = (L − L_eff)³ / ((1 − Af) T_L)``; frequency–force relation
  ``Af = 1 − exp(−(Y S f_eff/(a_f n_f))^{n_f})``, ``n_f = nf0 + nf1 (1/L_eff − 1)``; yield in slow
  fibers ``dY/dt = (1 − cY (1 − exp(−|V|/VY)) − Y)/TY``; sag in fast fibers
  ``dS/dt = (a_S − S)/TS`` with ``a_S = aS2`` if f_eff > 0.1 else ``aS1``.

Each function returns the activation expression and the states it adds, as SymPy expressions.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import sympy

from .components import Parameters, nonnegative_power


@dataclass(frozen=True)
class ActivationDynamics:
    """Activation of one population: ``activation`` in terms of ``states`` (with their rates
    ``rates`` and initial values ``initial``)."""

    activation: sympy.Expr
    states: tuple[sympy.Symbol, ...]
    rates: tuple[sympy.Expr, ...]
    initial: tuple[float, ...]


def first_order(excitation: sympy.Expr, state: sympy.Symbol, rise_time: sympy.Expr,
                fall_time: sympy.Expr, initial: float = 0.0) -> ActivationDynamics:
    """``da/dt = (e − a)/T``, T the rise time while e > a, the fall time otherwise."""
    time_constant = sympy.Piecewise((rise_time, excitation > state), (fall_time, True))
    return ActivationDynamics(state, (state,), ((excitation - state) / time_constant,), (initial,))


def virtual_muscle(firing_rate: sympy.Expr, L: sympy.Expr, V: sympy.Expr, parameters: Parameters,
                   new_state: Callable[[str], sympy.Symbol], initial_length: float,
                   slow: bool) -> ActivationDynamics:
    """The Virtual Muscle activation dynamics; ``new_state(name)`` makes a state symbol.

    ``L``, ``V`` are the fascicle's normalised length and velocity. Slow fibers have yield (Y),
    fast fibers sag (S); the other factor is 1.
    """
    p = parameters
    f_int, f_eff, length_lag = new_state("f_int"), new_state("f_eff"), new_state("L_eff")
    states = [f_int, f_eff, length_lag]
    initial = [0.0, 0.0, initial_length]
    if slow:
        yield_state = new_state("Y")
        states.append(yield_state)
        initial.append(1.0)
        sag_state = sympy.S.One
        yield_rate = (1 - p["cY"] * (1 - sympy.exp(-sympy.Abs(V) / p["VY"])) - yield_state) / p["TY"]
    else:
        sag_state = new_state("S")
        states.append(sag_state)
        initial.append(1.0)
        yield_state = sympy.S.One
        target = sympy.Piecewise((p["aS2"], f_eff > sympy.Rational(1, 10)), (p["aS1"], True))
        sag_rate = (target - sag_state) / p["TS"]
    exponent = p["nf0"] + p["nf1"] * (1 / length_lag - 1)
    activation = 1 - sympy.exp(-nonnegative_power(yield_state * sag_state * f_eff / (p["af"] * exponent), exponent))
    rising = p["Tf1"] * L**2 + p["Tf2"] * firing_rate
    falling = (p["Tf3"] + p["Tf4"] * activation) / L
    time_constant = sympy.Piecewise((rising, f_int > f_eff), (falling, True))
    rates = [(firing_rate - f_int) / time_constant, (f_int - f_eff) / time_constant,
             (L - length_lag) ** 3 / ((1 - activation) * p["TL"])]
    rates.append(yield_rate if slow else sag_rate)
    return ActivationDynamics(activation, tuple(states), tuple(rates), tuple(initial))
