"""The afferents a muscle's sensors provide, by name: the one table of them, which the spec's reflex
pathways (:mod:`nmsgen.spec.reflexes`) accept and the sensor models (:mod:`nmsgen.reflexes.sensors`)
implement. Imports nothing of nmsgen, so that the spec stage may ask it.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping


@dataclass(frozen=True, kw_only=True)
class Afferent:
    """An afferent: its ``name`` (``"<muscle>.<name>"`` in a reflex pathway, and the muscle output
    holding its firing rate, imp/s), what that rate reports (``meaning``), the name of its sensor
    model (a function of :mod:`nmsgen.reflexes.sensors`) and whether it reads the tendon's force
    (a muscle without a tendon has none; the others are the spindle's, with its fusimotor input)."""

    name: str
    meaning: str
    model: str
    reads_tendon: bool = False


#: The afferents by name.
AFFERENTS: Mapping[str, Afferent] = MappingProxyType({afferent.name: afferent for afferent in (
    Afferent(name="Ia", meaning="spindle primary (group Ia) firing rate, Prochazka's power law",
             model="spindle_primary"),
    Afferent(name="II", meaning="spindle secondary (group II) firing rate, Prochazka's linear model",
             model="spindle_secondary"),
    Afferent(name="Ib", meaning="Golgi tendon organ (group Ib) firing rate, Lin & Crago's log model",
             model="tendon_organ", reads_tendon=True),
)})
