"""Every symbol's LaTeX is valid math and distinct symbols render distinctly.

The parser is KaTeX (pinned in tests/katex/package.json, installed by `make katex`, which
`make test` runs), called strictly (``throwOnError``, ``strict: "error"``) through Node by
tests/katex/render.js. MathJax and KaTeX reject the same double subscripts; KaTeX's HTML output
contains no trace of the TeX source, so two symbols whose HTML is equal look the same.
"""
from __future__ import annotations

import functools
import glob
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import nmsgen
from nmsgen.parameters import key_letter, subscripted

from conftest import symbolic_bundled

KATEX = Path(__file__).parents[1] / "katex"
MODELS = sorted(Path(p).stem for p in glob.glob(str(Path(nmsgen.__file__).parent / "models" / "*.toml")))

# Planar: underscores and digits in every kind of name, two fiber populations (constant and
# first-order), a via-point path with a compliant tendon and Virtual Muscle activation, polynomial
# moment arms with a frozen force-length and Virtual Muscle + input fibers, an ergometer muscle.
AWKWARD_PLANAR = """
[model]
name = "awkward_2d"

[[segments]]
name = "base_0"
fixed = true
length = 0.3

[[segments]]
name = "upper_arm_1"
length = 0.3
mass = 2.0
width = 0.05
com = [0.15, 0.01]

[[segments]]
name = "fore_arm2"
length = 0.25
mass = 1.5
inertia = 0.01

[[joints]]
name = "shoulder_1"
parent = "base_0"
child = "upper_arm_1"
location = [0.3, 0.0]
initial_angle_deg = 45.0
range_deg = [0.0, 150.0]
limit_stiffness = 20.0
limit_damping = 0.5

[[joints]]
name = "elbow_2"
parent = "upper_arm_1"
child = "fore_arm2"
initial_angle_deg = 60.0

[[point_masses]]
name = "load_3"
segment = "fore_arm2"
mass = 0.5
position = 0.2

[[points]]
name = "hand_tip"
segment = "fore_arm2"
position = "distal"

[[forces]]
name = "push_4"
point = "hand_tip"

[[muscles]]
name = "two_pop_1"
origin = "base_0"
insertion = "fore_arm2"
max_isometric_force = 500.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
initial_fascicle_length = 0.95
moment_arms = { shoulder_1 = 0.02, elbow_2 = 0.015 }

[[muscles.fibers]]
name = "slow_1"
fraction = 0.6
activation = 0.1

[[muscles.fibers]]
name = "fast_2"
parameter_set = "feline_fast"
fraction = 0.4
activation = { type = "first_order" }

[[muscles]]
name = "via_path_2"
max_isometric_force = 300.0
optimal_fascicle_length = 0.05
max_fascicle_length = 0.065
tendon = "compliant"
tendon_length = 0.2
junction_mass = 0.01
parameter_set = "human_slow"
activation = { type = "virtual_muscle" }
path = [
  { segment = "upper_arm_1", position = [0.05, 0.02] },
  { segment = "upper_arm_1", position = [0.25, 0.03] },
  { segment = "fore_arm2", position = [0.04, 0.01] },
]

[[muscles]]
name = "poly_3"
origin = "upper_arm_1"
insertion = "fore_arm2"
max_isometric_force = 200.0
optimal_fascicle_length = 0.08
max_fascicle_length = 0.1
tendon = "rigid"
tendon_length = 0.1
force_length = "frozen"
initial_fascicle_length = 1.0
moment_arm_polynomials = { elbow_2 = [0.02, 0.004, -0.001] }

[[muscles.fibers]]
name = "fast_vm"
parameter_set = "human_fast"
fraction = 0.5
activation = { type = "virtual_muscle" }

[[muscles.fibers]]
name = "in_put9"
fraction = 0.5
activation = { type = "input" }
overrides = { omega = 1.2 }

[[muscles]]
name = "ergo_4"
prescribed = true
max_isometric_force = 20.0
optimal_fascicle_length = 0.04
max_fascicle_length = 0.05
initial_fascicle_length = 1.0
activation = { type = "input" }
"""

# Spatial: a universal joint with default coordinate names (<joint>_<axis>), a hinge, an inertia
# tensor, a three-dimensional via-point path and a spatial point force.
AWKWARD_SPATIAL = """
[model]
name = "awkward_3d"

[[segments]]
name = "shank_0"
fixed = true
length = 0.3
angle_deg = -90.0

[[segments]]
name = "foot_1"
length = 0.12
mass = 0.1
inertia = [0.00003, 0.00012, 0.00012]

[[segments]]
name = "toe_2"
length = 0.04
mass = 0.02
inertia = [0.000001, 0.000002, 0.000002]

[[joints]]
name = "ankle_j"
type = "universal"
axes = ["z", "x"]
parent = "shank_0"
child = "foot_1"
initial_angle_deg = [90.0, 0.0]
range_deg = [[60.0, 130.0], [-30.0, 30.0]]
limit_stiffness = 50.0
limit_damping = 0.5

[[joints]]
name = "mtp_1"
parent = "foot_1"
child = "toe_2"

[[points]]
name = "toe_tip"
segment = "toe_2"
position = "distal"

[[forces]]
name = "ground_5"
point = "toe_tip"

[[muscles]]
name = "long_flexor_1"
max_isometric_force = 10.0
optimal_fascicle_length = 0.03
max_fascicle_length = 0.04
tendon = "rigid"
tendon_length = 0.4
activation = { type = "input" }
path = [
  { segment = "shank_0", position = [0.05, -0.01, 0.02] },
  { segment = "shank_0", position = [0.29, -0.035, 0.03] },
  { segment = "foot_1", position = [0.06, -0.02, 0.03] },
  { segment = "toe_2", position = [0.02, -0.005, 0.0] },
]
"""

AWKWARD = {"awkward_2d": AWKWARD_PLANAR, "awkward_3d": AWKWARD_SPATIAL}


@functools.lru_cache(maxsize=None)
def model(name: str) -> nmsgen.SymbolicModel:
    if name in AWKWARD:
        return nmsgen.derive(nmsgen.parse_spec(AWKWARD[name], f"{name}.toml"))
    return symbolic_bundled(name)


def katex(latex: list[str], display: bool = False) -> list[dict]:
    """KaTeX's strict rendering of each string: ``{"html": ...}`` or ``{"error": ...}``."""
    node = shutil.which("node")
    if node is None or not (KATEX / "node_modules" / "katex" / "package.json").is_file():
        pytest.fail("KaTeX is not installed: run `make katex` (needs node and npm)")
    result = subprocess.run([node, str(KATEX / "render.js")] + (["--display"] if display else []),
                            input=json.dumps(latex), capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def visible_text(html: str) -> str:
    """The characters KaTeX's HTML shows (tags and zero-width spaces removed)."""
    return re.sub(r"<[^>]*>", "", html).replace("\u200b", "")


def owner(name: str) -> str:
    """The spec name a symbol belongs to: ``m.slow.activation`` -> ``m.slow``, ``q_elbow`` -> ``elbow``."""
    if "." in name:
        return name.rsplit(".", 1)[0]
    return name[2:] if name.startswith(("q_", "u_")) else ""


def symbols(m: nmsgen.SymbolicModel) -> dict:
    every = ([p.symbol for p in m.parameters] + list(m.coordinates) + list(m.speeds) + list(m.inputs)
             + list(m.muscle_states) + list(m.muscle_forces))
    return {s.name: m.latex(s) for s in every}


@pytest.mark.parametrize("name", MODELS + list(AWKWARD))
def test_every_symbol_is_valid_distinct_latex_naming_its_owner(name):
    latex = symbols(model(name))
    assert len(latex) > 5
    rendered = dict(zip(latex, katex(list(latex.values()))))
    errors = {n: (latex[n], r["error"]) for n, r in rendered.items() if "error" in r}
    html = {n: r["html"] for n, r in rendered.items() if "html" in r}
    by_html: dict[str, list[str]] = {}
    for n, h in html.items():
        by_html.setdefault(h, []).append(n)
    same = [names for names in by_html.values() if len(names) > 1]
    unnamed = {n: visible_text(h) for n, h in html.items() if owner(n) not in visible_text(h)}
    assert not (errors or same or unnamed), (
        f"{len(errors)} symbols are not valid LaTeX, e.g. {list(errors.items())[:3]}; "
        f"{len(same)} groups of distinct symbols render the same, e.g. {same[:3]}; "
        f"{len(unnamed)} renderings do not show their owner's name, e.g. {list(unnamed.items())[:3]}")


@pytest.mark.parametrize("name", MODELS + list(AWKWARD))
def test_equations_and_muscle_expressions_render(name):
    m = model(name)
    latex = [m.equations_latex()] + [m.latex(force) for force in m.muscle_forces.values()]
    failures = [(text[:80], r["error"]) for text, r in zip(latex, katex(latex, display=True)) if "error" in r]
    assert not failures


def test_the_parser_rejects_what_mathjax_rejects():
    """The check has teeth: the old forms fail, an unescaped underscore shows no name."""
    old = [r"F_0_{\mathrm{rigid}}", r"L_{0T}_{\mathrm{soleus}}", r"I_{xx}_{\mathrm{foot}}", r"\mathrm{x"]
    assert all("error" in r for r in katex(old))
    unescaped, escaped = katex([r"x_{\mathrm{upper_arm}}", r"x_{\mathrm{upper\_arm}}"])
    assert "upper_arm" not in visible_text(unescaped["html"]) and "upper_arm" in visible_text(escaped["html"])


@pytest.mark.parametrize("letter, owner_name, extra, expected", [
    ("F_0", "rigid", "", r"F_{0,\mathrm{rigid}}"),
    ("L_{0T}", "soleus", "", r"L_{0T,\mathrm{soleus}}"),
    ("I_{xx}", "foot", "", r"I_{xx,\mathrm{foot}}"),
    ("F", "push_4", "x", r"F_{\mathrm{push\_4},x}"),
    (r"\dot{\ell}", "m.slow", "", r"\dot{\ell}_{\mathrm{m.slow}}"),
    ("g", "", "", "g"),
])
def test_one_subscript_group(letter, owner_name, extra, expected):
    assert subscripted(letter, owner_name, extra) == expected


@pytest.mark.parametrize("key, expected", [
    ("eta", r"\eta"), ("cV0", "c_{V0}"), ("Lr1", "L_{r1}"), ("Vmax", r"V_{\mathrm{max}}"), ("f_int", r"f_{\mathrm{int}}"),
    ("Y", "Y"),
])
def test_parameter_keys_in_brown_and_loeb_notation(key, expected):
    assert key_letter(key) == expected
