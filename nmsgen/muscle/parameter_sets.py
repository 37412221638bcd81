"""Parameter tables of the Brown–Scott–Loeb muscle model, selectable by name.

Sources: Brown, Scott & Loeb (1996), J Muscle Res Cell Motil 17:219–232 (the component
equations); Brown, Cheng & Loeb (1999), J Muscle Res Cell Motil 20:627–643 (feline fiber-type
sets); Virtual Muscle 3.1.5 defaults (Cheng, Brown & Loeb 2000, J Neurosci Methods
101:117–130) and Virtual Muscle 4 (Song, Raphael, Lan & Loeb 2008, Comput Methods Programs
Biomed 92:160–170) for the human-scaled sets, as used by Tsianos et al. (2012).

Units: lengths in L0 (fascicle) or L0T (tendon), velocities in L0/s with **shortening
negative** (all Vmax < 0), forces in F0, times in s. Names are those of Virtual Muscle's
equations (``c1, k1, Lr1`` for the passive stretch element, ``c2, k2, Lr2`` for the
thick-filament compression element — VM calls these PE1 and PE2, the chapter the reverse).
"""
from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

#: Parameters shared by all fiber types ("generic"), per species scaling.
_FELINE_GENERIC = {
    "c1": 23.0, "k1": 0.046, "Lr1": 1.17,     # passive stretch (normalised to Lmax)
    "eta": 0.01,                               # parallel viscosity, F0 per (L0/s)
    "c2": -0.02, "k2": -18.7, "Lr2": 0.79,     # thick-filament compression
    "cT": 27.8, "kT": 0.0047, "LrT": 0.964,    # series elasticity (tendon + aponeurosis)
}
_HUMAN_GENERIC = dict(_FELINE_GENERIC, k2=-21.0, Lr2=0.70)

_FELINE_SLOW = {
    "beta": 2.30, "omega": 1.26, "rho": 1.62,
    "Vmax": -4.06, "cV0": 5.88, "cV1": 0.0,
    "aV0": -4.70, "aV1": 8.41, "aV2": -5.34, "bV": 0.18,
    "af": 0.56, "nf0": 2.11, "nf1": 5.0, "TL": 0.088,
    "cY": 0.35, "VY": 0.1, "TY": 0.2,
}
_FELINE_FAST = {
    "beta": 1.55, "omega": 0.81, "rho": 2.12,
    "Vmax": -7.39, "cV0": -3.21, "cV1": 4.17,
    "aV0": -1.53, "aV1": 0.0, "aV2": 0.0, "bV": 1.05,
    "af": 0.56, "nf0": 2.11, "nf1": 3.31, "TL": 0.088,
}
#: Virtual Muscle 4 human-scaled sets; rise/fall time constants in s.
_HUMAN_SLOW = {
    "beta": 2.30, "omega": 1.12, "rho": 1.62,
    "Vmax": -7.88, "cV0": 5.88, "cV1": 0.0,
    "aV0": -4.70, "aV1": 8.41, "aV2": -5.34, "bV": 0.35,
    "af": 0.56, "nf0": 2.1, "nf1": 5.0, "TL": 0.088,
    "Tf1": 0.0343, "Tf2": 0.0227, "Tf3": 0.0470, "Tf4": 0.0252,
    "cY": 0.35, "VY": 0.1, "TY": 0.2,
}
_HUMAN_FAST = {
    "beta": 1.55, "omega": 0.75, "rho": 2.12,
    "Vmax": -9.15, "cV0": -5.70, "cV1": 9.18,
    "aV0": -1.53, "aV1": 0.0, "aV2": 0.0, "bV": 0.69,
    "af": 0.56, "nf0": 2.1, "nf1": 3.3, "TL": 0.088,
    "Tf1": 0.0206, "Tf2": 0.0136, "Tf3": 0.0282, "Tf4": 0.0151,
    "aS1": 1.76, "aS2": 0.96, "TS": 0.043,
}

#: Fiber-type parameter sets by name; each includes its species' generic parameters.
FIBER_SETS: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "feline_slow": MappingProxyType({**_FELINE_GENERIC, **_FELINE_SLOW}),
    "feline_fast": MappingProxyType({**_FELINE_GENERIC, **_FELINE_FAST}),
    "human_slow": MappingProxyType({**_HUMAN_GENERIC, **_HUMAN_SLOW}),
    "human_fast": MappingProxyType({**_HUMAN_GENERIC, **_HUMAN_FAST}),
})

#: The bundled default: feline slow twitch (the chapter's soleus is 100 % slow).
DEFAULT_SET = "feline_slow"

#: Keys shared by all fiber populations of one muscle (tendon, passive elements).
GENERIC_KEYS = tuple(_FELINE_GENERIC)

#: Feline muscle-level constants: specific tension (N/m²) and density (kg/m³).
SPECIFIC_TENSION = 31.8e4
DENSITY = 1060.0
