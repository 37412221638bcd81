"""Property-based tests (hypothesis): any spec text, any mutation of a valid spec and any ``--set``
either builds or raises an NmsgenError that names the file (or option) and the field, on one line
— never another exception.

Most examples stop at validation (fast); only small valid models are derived.
"""
from __future__ import annotations

import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nmsgen
from nmsgen.cli.options import state_and_parameters
from nmsgen.errors import NmsgenError, SpecError
from nmsgen.models import bundled_spec
from nmsgen.parameters import parameter_rule

FAST = settings(max_examples=150, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=12, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])


# --------------------------------------------------------------------------- a small TOML writer


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml_document(document: dict) -> str:
    """``document``: top-level tables, and arrays of tables (lists of dicts) written as [[key]]."""
    lines = []
    for key, value in document.items():
        if isinstance(value, dict):
            lines.append(f"[{json.dumps(key)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()]
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for item in value:
                lines.append(f"[[{json.dumps(key)}]]")
                lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in item.items()]
        else:
            lines.insert(0, f"{json.dumps(key)} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def valid_document() -> dict:
    return {
        "model": {"name": "prop"},
        "segments": [
            {"name": "base", "length": 0.2, "fixed": True},
            {"name": "upper", "length": 0.4, "mass": 1.5, "width": 0.05},
            {"name": "lower", "length": 0.3, "mass": 1.0, "inertia": 0.01},
        ],
        "joints": [
            {"name": "hip", "parent": "base", "child": "upper", "initial_angle_deg": 10, "range_deg": [-90, 90]},
            {"name": "knee", "parent": "upper", "child": "lower"},
        ],
        "points": [{"name": "foot", "segment": "lower", "position": "distal"}],
        "muscles": [{"name": "flexor", "origin": "base", "insertion": "upper", "max_isometric_force": 1000.0,
                     "optimal_fascicle_length": 0.1, "max_fascicle_length": 0.13, "initial_fascicle_length": 0.9,
                     "activation": 0.1, "moment_arms": {"hip": 0.02}}],
    }


def assert_clean(error: NmsgenError, file: str) -> None:
    message = str(error)
    assert message.startswith(f"{file}: ")
    assert "\n" not in message and "\r" not in message
    assert len(message) < 2000


# --------------------------------------------------------------------------- strategies

hostile_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-10**400, max_value=10**400),
    st.sampled_from([0, -0.0, 1e308, -1e308, 1e-300, 5e-324, 2**63, -1]),
)
hostile_text = st.one_of(st.text(max_size=30), st.sampled_from(["arm\n", "x\nnmsgen: ok", "_arm", "a__b", "numpy",
                                                                 "class", "a" * 100, "\x1b[2J", "distal", ""]))
scalars = st.one_of(hostile_numbers, st.booleans(), hostile_text)
values = st.one_of(hostile_numbers, hostile_text, st.recursive(
    scalars, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(hostile_text, inner, max_size=3)),
    max_leaves=8))


def leaves(document, path=()):
    """Every (path, value) of the document, tables and lists included."""
    yield path, document
    if isinstance(document, dict):
        for key, value in document.items():
            yield from leaves(value, path + (key,))
    elif isinstance(document, list):
        for index, value in enumerate(document):
            yield from leaves(value, path + (index,))


@st.composite
def mutated_documents(draw):
    document = valid_document()
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, value in leaves(document) if p]
        scalar_paths = [p for p, value in leaves(document) if p and not isinstance(value, (dict, list))]
        path = draw(st.sampled_from(scalar_paths if scalar_paths and draw(st.booleans()) else paths))
        container = document
        for key in path[:-1]:
            container = container[key]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            container[path[-1]] = draw(values)
        elif action == "delete":
            del container[path[-1]]
        elif isinstance(container, dict):
            container[draw(hostile_text.filter(bool))] = draw(values)
        else:
            container.append(draw(values))
    return document


# --------------------------------------------------------------------------- properties


@FAST
@given(st.text(max_size=300))
def test_any_text_is_a_spec_or_a_clean_spec_error(text):
    try:
        nmsgen.parse_spec(text, "random.toml")
    except SpecError as error:
        assert error.file == "random.toml"
        assert_clean(error, "random.toml")


@settings(max_examples=400, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_documents())
def test_a_mutated_spec_is_valid_or_a_clean_spec_error_naming_the_field(document):
    try:
        nmsgen.parse_spec(toml_document(document), "mutated.toml")
    except SpecError as error:
        assert_clean(error, "mutated.toml")
        assert error.field or error.problem.startswith(("not valid TOML", "arrays or tables", "not a spec"))


@st.composite
def valid_chains(draw):
    """Planar chains of 1-3 moving segments with values anywhere inside the rules."""
    count = draw(st.integers(1, 3))
    document = {"model": {"name": "chain", "gravity": draw(st.floats(0.0, 100.0))},
                "segments": [{"name": "base", "length": 0.1, "fixed": True}], "joints": []}
    for k in range(count):
        document["segments"].append({"name": f"s{k}", "length": draw(st.floats(1e-3, 10.0)),
                                     "mass": draw(st.floats(1e-3, 1e3)), "width": draw(st.floats(0.0, 1.0))})
        document["joints"].append({"name": f"j{k}", "parent": "base" if k == 0 else f"s{k - 1}", "child": f"s{k}",
                                   "initial_angle": draw(st.floats(-3.0, 3.0))})
    return document


@SLOW
@given(valid_chains())
def test_valid_small_models_derive(document):
    model = nmsgen.derive(nmsgen.parse_spec(toml_document(document), "chain.toml"))
    assert len(model.coordinates) == len(document["joints"])


@pytest.fixture(scope="module")
def arm():
    return nmsgen.build(nmsgen.load_spec(bundled_spec("chapter_arm")))


@FAST
@given(name=st.sampled_from(["upper_arm.mass", "forearm.length", "gravity", "upper_arm.width", "gun.mass",
                             "elbow.angle", "elbow.speed", "nobody.mass"]),
       value=st.one_of(hostile_numbers.filter(lambda v: not isinstance(v, int) or abs(v) < 10**300),
                       st.floats(-10.0, 10.0)))
def test_set_values_are_accepted_exactly_when_the_rule_allows_them(arm, name, value):
    text = f"{name}={value!r}"
    try:
        state, parameters = state_and_parameters(arm, [text])
    except NmsgenError as error:
        message = str(error)
        assert "\n" not in message
        assert name in message
        if name in arm.parameters:
            assert message.startswith(f"--set {name}=")
            assert parameter_rule(name).problem(float(value)) is not None
        return
    if name in arm.parameters:
        assert parameter_rule(name).problem(float(value)) is None
        assert arm.parameter_vector(parameters)[arm.parameters.index(name)] == float(value)
    else:
        assert math.isfinite(float(value))
        assert state[arm.state_names.index(name)] == float(value)


@FAST
@given(st.text(max_size=40))
def test_any_set_text_is_accepted_or_one_clean_line(arm, text):
    try:
        state_and_parameters(arm, [text])
    except NmsgenError as error:
        assert "\n" not in str(error) and "\r" not in str(error)
