"""A second muscle model for the tests: a linear Hill-type muscle with a rigid tendon.

Shows that adding a muscle model is one module and one registry entry (the last line). With the
fascicle's normalised length L = ℓ/L0 and velocity V = ℓ̇/L0 (L0/s, lengthening positive):

    F = a F0 FL(L) FV(V) + F_PE,   FL = max(1 − |L − 1|/w, 0),   FV = 1 + V/Vmax,
    F_PE = F0 k max(L − 1, 0),

ℓ = L_path − L0T (rigid tendon; L0T = 0 without one). Parameters: ``linear_vmax`` Vmax (L0/s),
``linear_width`` w (L0), ``passive_stiffness`` k (F0 per L0), with the defaults below.
"""
from __future__ import annotations

from typing import Mapping

import sympy

from nmsgen.errors import ModelError
from nmsgen.muscle.activation import FiberState, build_activation
from nmsgen.muscle.model import Context, ForceTerm, MuscleDynamics
from nmsgen.muscle.outputs import Output
from nmsgen.muscle.pathways import build_pathway
from nmsgen.muscle.registry import register
from nmsgen.spec import Muscle

VMAX = 8.0      # L0/s
WIDTH = 0.6     # L0
STIFFNESS = 2.0  # F0 per L0


class LinearHill:
    """The linear Hill model of the module doc; registered as ``linear_hill``."""

    name = "linear_hill"

    def build(self, muscle: Muscle, context: Context) -> MuscleDynamics:
        if muscle.tendon == "compliant" or len(muscle.fibers) != 1:
            raise ModelError("linear_hill: one fiber population and a rigid (or no) tendon only")
        name = muscle.name
        F0 = context.parameter(name, "max_isometric_force", "F_0", muscle.max_isometric_force)
        L0 = context.parameter(name, "optimal_fascicle_length", "L_0", muscle.optimal_fascicle_length)
        vmax = context.parameter(name, "linear_vmax", r"V_{\mathrm{max}}", VMAX)
        width = context.parameter(name, "linear_width", "w", WIDTH)
        stiffness = context.parameter(name, "passive_stiffness", "k", STIFFNESS)
        tendon = muscle.tendon_length if muscle.tendon == "rigid" else 0.0

        def initial_path_length(geometric: float | None) -> float:
            return geometric if geometric is not None else muscle.initial_fascicle_length * muscle.optimal_fascicle_length + tendon

        pathway = build_pathway(muscle, context, initial_path_length)
        tendon_length = context.parameter(name, "tendon_length", "L_{0T}", tendon) if muscle.tendon == "rigid" \
            else sympy.S.Zero
        fascicle, fascicle_rate = pathway.length - tendon_length, pathway.rate
        L, V = fascicle / L0, fascicle_rate / L0
        fiber = muscle.fibers[0]
        activation = build_activation(FiberState(fiber, name, {}, L, V, 1.0), context)
        fl = sympy.Max(1 - sympy.Abs(L - 1) / width, 0)
        fv = 1 + V / vmax
        passive = F0 * stiffness * sympy.Max(L - 1, 0)
        force = activation.activation * F0 * fl * fv + passive
        outputs = ((Output("activation", "", "activation"), activation.activation),
                   (Output("force_length", "", "linear force-length factor"), fl),
                   (Output("force_velocity", "", "linear force-velocity factor"), fv),
                   (Output("passive_force", "N", "linear parallel spring"), passive))
        return MuscleDynamics(pathway=pathway, fascicle_length=fascicle, fascicle_velocity=fascicle_rate,
                              fascicle_force=force, tendon_force=None, static_force=None,
                              fascicle_length_state=None, states=activation.states, rates=activation.rates,
                              initial=activation.initial, inputs=activation.inputs, outputs=outputs)

    def force_terms(self) -> tuple[ForceTerm, ...]:
        return (ForceTerm(("activation", "max_isometric_force"), ("force_length", "force_velocity")),
                ForceTerm((), ("passive_force",)))

    def tendon_length(self, force: float, parameters: Mapping[str, float]) -> float:
        return parameters.get("tendon_length", 0.0)  # rigid


register(LinearHill())
