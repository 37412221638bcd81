"""Reflex pathways of a spec (``[[reflexes]]``): an afferent of one muscle driving the excitation
of another after a delay (the Regulator of Brown & Loeb 2000; see :mod:`nmsgen.reflexes`).

A pathway adds ``gain · max(0, afferent(t − delay) − threshold)`` to its target's excitation
(its descending command, an input). ``afferent = "<muscle>.Ia" | ".II" | ".Ib"`` (imp/s);
``gain`` in excitation per imp/s (negative for inhibition), ``delay_ms`` the whole loop delay
(conduction and synapses, ms), ``threshold`` in imp/s. ``kind`` says what the pathway is and is
checked against its muscles: ``homonymous`` (target = the sensed muscle, gain ≥ 0),
``heteronymous`` (another muscle, gain ≥ 0), ``reciprocal`` (inhibition of another muscle, the
antagonist: gain ≤ 0).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

from ..errors import SpecError
from ..reflexes.afferents import AFFERENTS
from .checks import Checker, shown, subfield
from .records import Activation, Muscle, Spec

#: Activation kinds whose input a reflex can drive: the excitation (first-order) or firing rate.
DRIVEN_ACTIVATIONS = {"first_order": "excitation", "virtual_muscle": "firing_rate"}
KINDS = ("homonymous", "heteronymous", "reciprocal")
MAX_REFLEXES = 1000
MAX_DELAY_MS = 1000.0     # a loop longer than 1 s is not a reflex
MAX_GAIN = 1e3            # excitation per imp/s
MAX_THRESHOLD = 1e4       # imp/s


@dataclass(frozen=True, kw_only=True)
class Reflex:
    """One reflex pathway: ``muscle``'s ``afferent`` (``"Ia"``, ``"II"``, ``"Ib"``) drives
    ``target``'s excitation with ``gain`` (per imp/s) above ``threshold`` (imp/s) after
    ``delay`` (s)."""

    name: str
    muscle: str
    afferent: Literal["Ia", "II", "Ib"]
    target: str
    gain: float
    delay: float
    threshold: float
    kind: Literal["homonymous", "heteronymous", "reciprocal"]
    source: str

    @property
    def signal(self) -> str:
        """The afferent's name, ``<muscle>.<afferent>``."""
        return f"{self.muscle}.{self.afferent}"


def validate_reflexes(v: Checker, entries: list[tuple[str, Any]], muscles: tuple[Muscle, ...]) -> tuple[Reflex, ...]:
    """The reflex pathways of ``entries`` ((field, table) pairs), checked against ``muscles``."""
    v.count(entries, "reflexes", MAX_REFLEXES, "reflexes")
    by_name = {m.name: m for m in muscles}
    reflexes, seen = [], set()
    for index, (field, item) in enumerate(entries):
        field = v.labelled(item, field)
        reflex = _reflex(v, item, field, index, by_name)
        if reflex.name in seen:
            raise v.fail(subfield(field, "name"), f"name '{reflex.name}' is already used by another reflex")
        seen.add(reflex.name)
        reflexes.append(reflex)
    return tuple(reflexes)


def _reflex(v: Checker, item: Any, field: str, index: int, muscles: dict[str, Muscle]) -> Reflex:
    entry = v.table(item, field, {"afferent", "target", "gain", "delay_ms"},
                    {"name", "threshold", "kind", "source"})
    afferent = v.string(entry["afferent"], subfield(field, "afferent"))
    muscle, _, kind_of_afferent = afferent.rpartition(".")
    if kind_of_afferent not in AFFERENTS or not muscle:
        choices = _either([f"'<muscle>.{name}'" for name in AFFERENTS])
        raise v.fail(subfield(field, "afferent"), f"must be {choices}, "
                                                  f"got {shown(afferent)}")
    for role, name in (("afferent", muscle), ("target", entry["target"])):
        name = v.identifier(name, subfield(field, role))
        if name not in muscles:
            raise v.fail(subfield(field, role), f"unknown muscle '{name}'; muscles: "
                                                f"{', '.join(muscles) or 'none'}")
    target = muscles[entry["target"]]
    sensed = muscles[muscle]
    if len(sensed.fibers) != 1:
        raise v.fail(subfield(field, "afferent"), f"muscle '{muscle}' has {len(sensed.fibers)} fiber populations; "
                                                  "its afferents need one activation (a single population)")
    if AFFERENTS[kind_of_afferent].reads_tendon and sensed.tendon == "none":
        spindle = [name for name, a in AFFERENTS.items() if not a.reads_tendon]
        raise v.fail(subfield(field, "afferent"), f"muscle '{muscle}' has no tendon (tendon = \"none\"), so no "
                                                  f"Golgi tendon organ: give it a tendon or use {_either(spindle)}")
    if len(target.fibers) != 1 or target.fibers[0].activation.kind not in DRIVEN_ACTIVATIONS:
        kinds = ", ".join(sorted({f.activation.kind for f in target.fibers}))
        raise v.fail(subfield(field, "target"), f"muscle '{target.name}' has {kinds} activation; a reflex drives "
                                                "an excitation: give it activation = { type = \"first_order\" } "
                                                "or \"virtual_muscle\" (one fiber population)")
    gain = v.number(entry["gain"], subfield(field, "gain"))
    if abs(gain) > MAX_GAIN:
        raise v.fail(subfield(field, "gain"), f"|gain| must be at most {MAX_GAIN:g} per imp/s, got {gain:g}")
    delay_ms = v.number(entry["delay_ms"], subfield(field, "delay_ms"))
    if not 0.0 < delay_ms <= MAX_DELAY_MS:
        raise v.fail(subfield(field, "delay_ms"), f"the loop delay must be positive and at most {MAX_DELAY_MS:g} ms, "
                                                  f"got {delay_ms:g}")
    threshold = v.number(entry.get("threshold", 0.0), subfield(field, "threshold"))
    if not 0.0 <= threshold <= MAX_THRESHOLD:
        raise v.fail(subfield(field, "threshold"), f"must be between 0 and {MAX_THRESHOLD:g} imp/s, got {threshold:g}")
    homonymous = target.name == muscle
    kind = v.string(entry.get("kind", "homonymous" if homonymous else ("reciprocal" if gain < 0 else "heteronymous")),
                    subfield(field, "kind"))
    if kind not in KINDS:
        raise v.fail(subfield(field, "kind"), f"must be one of {', '.join(KINDS)}, got {shown(kind)}")
    problem = None
    if (kind == "homonymous") != homonymous:
        problem = ("a homonymous reflex targets the muscle it senses" if kind == "homonymous"
                   else f"a {kind} reflex targets another muscle than the one it senses")
    elif kind in ("homonymous", "heteronymous") and gain < 0:
        problem = f"a {kind} reflex excites: its gain must be >= 0 (use kind = \"reciprocal\" for inhibition)"
    elif kind == "reciprocal" and gain > 0:
        problem = "reciprocal inhibition inhibits: its gain must be <= 0"
    if problem:
        raise v.fail(subfield(field, "kind"), f"{problem}, got target '{target.name}' and gain {gain:g}")
    name = v.identifier(entry.get("name", f"reflex_{index}"), subfield(field, "name"))
    return Reflex(name=name, muscle=muscle, afferent=kind_of_afferent, target=target.name, gain=gain,
                  delay=delay_ms / 1000.0, threshold=threshold, kind=kind,
                  source=v.string(entry.get("source", ""), subfield(field, "source")))


def _either(names: list[str]) -> str:
    """``a, b or c``."""
    return ", ".join(names[:-1]) + " or " + names[-1] if len(names) > 1 else names[0]


def with_reflexes(spec: Spec, reflexes: tuple[Reflex, ...]) -> Spec:
    """``spec`` with ``reflexes`` (replacing its own) and every target muscle's constant or input
    activation turned into first-order dynamics starting at the same level (its descending
    command then holds it there), so that the pathways have an excitation to drive."""
    targets = {r.target for r in reflexes}
    known = {m.name for m in spec.muscles}
    for reflex in reflexes:
        for name in (reflex.muscle, reflex.target):
            if name not in known:
                raise SpecError(spec.file, f"reflexes ({reflex.name})", f"unknown muscle '{name}'")

    def excitable(muscle: Muscle) -> Muscle:
        if muscle.name not in targets:
            return muscle
        fibers = tuple(dataclasses.replace(f, activation=Activation(kind="first_order", level=f.activation.level))
                       if f.activation.kind in ("constant", "input") else f for f in muscle.fibers)
        return dataclasses.replace(muscle, fibers=fibers)

    return dataclasses.replace(spec, muscles=tuple(excitable(m) for m in spec.muscles), reflexes=tuple(reflexes))
