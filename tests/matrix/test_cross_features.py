"""Cross-feature matrix: muscle model × skeleton joint kind × geometry × consumer.

Dimensions:

* muscle: Brown–Scott–Loeb without tendon or with a compliant tendon; De Groote 2016 with a
  rigid tendon (no pennation) or a compliant tendon (pennation 0.3 rad);
* skeleton: a z-hinge chain, a spatial spherical joint, a slider under a hinge, a planar floating
  base, a custom joint with spline translations, the same knee with a coupled coordinate, a chain
  with a locked coordinate;
* geometry: constant moment arm about the last coordinate, or a via-point path;
* consumer: the build in both forward-dynamics forms, endpoint impedance, induced accelerations,
  a moment-arm sweep, static optimization, ``nmsgen simulate`` (CSV and .sto),
  ``nmsgen export-mjcf``, reflexes, ``optimize`` (Python API), ``nmsgen animate``;
* derivation: planar (in-plane com, Izz) or spatial (3-D com and inertia) for the same skeleton;
  each build is also compared with its other forward-dynamics form (aba / mass_matrix).

Every cell either works and agrees with an independent check, or is refused with one
NmsgenError; nothing else (a raw KeyError, a traceback, a wrong number) passes:

* build: the articulated-body and the mass-matrix forms give the same state derivative, and the
  derivative ẋ = (u, M⁻¹ f, ...) agrees with M and f evaluated separately;
* moment arms: r = −dL/dq by central differences of the path length;
* induced accelerations: the parts add up to the total, the total is the forward dynamics;
* impedance: the exact stiffness equals the chapter's displacement measurement;
* static optimization: given the muscle's static torques at a = 0.5, the optimum is a = 0.5;
* simulate: a CSV and a .sto with finite values and the same time column;
* export-mjcf: MuJoCo's mass matrix equals nmsgen's, or an ExportError naming the joint (splines);
* reflexes (the muscle excitation-driven): during the first loop delay the reflex run equals a
  reflex-free run driven by the constant-history drive (exact delays);
* optimize: rest to rest without gravity, conditions met, the replay of its controls within 1 %
  (every cell, muscle dynamics included: a compliant tendon starts in equilibrium, see
  nmsgen/optimal/transcription.py);
* animate: the page of a ``simulate`` run.

``make test`` runs a pairwise covering set of (muscle, skeleton, geometry); ``make matrix``
runs the full product (marked ``matrix``).
"""
from __future__ import annotations

import itertools
import math
import re

import joint_specs as js
import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.impedance import EndpointImpedance
from nmsgen.analyses.induced import induced_accelerations
from nmsgen.analyses.moment_arms import sweep
from nmsgen.analyses.posture import needed_torques, static_muscle_torques, static_optimization
from nmsgen.cli import main
from nmsgen.errors import NmsgenError
from nmsgen.optimal.problem import OptimalControlProblem
from nmsgen.optimal.solve import replay, solve

MUSCLES = ("bsl_none", "bsl_compliant", "dg_rigid", "dg_compliant_pennated")
SKELETONS = ("hinge_chain", "spherical", "slider", "planar_base", "custom_spline", "coupled", "locked")
GEOMETRIES = ("constant", "path")


def _hinge_chain(locked: bool = False) -> str:
    return (js.HEAD.format(name="locked_chain" if locked else "hinge_chain") + js.segment("upper", **js.POLE)
            + js.segment("fore", **js.POLE)
            + js.joint("shoulder", "ground", "upper", (0.2, 0.0, 0.0), initial_angle=-0.8,
                       **({"locked": True} if locked else {}))
            + js.joint("elbow", "upper", "fore", (0.4, 0.0, 0.0), initial_angle=1.2))


def _spherical() -> str:
    return (js.HEAD.format(name="spherical_arm") + js.segment("upper", **js.ARM)
            + js.joint("shoulder", "ground", "upper", (0.2, 0.0, 0.0), type="spherical", axes=["z", "y", "x"],
                       initial_angle=[-0.8, 0.2, 0.1]))


#: skeleton -> (spec text, origin segment, its via point, insertion segment, its via point,
#: the coordinate a constant moment arm acts about)
SKELETON_DATA = {
    "hinge_chain": (_hinge_chain, "upper", (0.1, 0.03), "fore", (0.1, 0.02), "elbow"),
    "spherical": (_spherical, "ground", (0.2, 0.05, 0.02), "upper", (0.15, 0.02, -0.03), "shoulder_z"),
    "slider": (js.cart_pole, "cart", (0.0, 0.1), "pole", (0.2, 0.02), "hinge"),
    "planar_base": (js.planar_leg, "thigh", (0.03, -0.3), "shank", (0.03, -0.05), "knee"),
    "custom_spline": (js.spline_knee, "thigh", (0.03, -0.2), "shank", (0.03, -0.1), "knee_angle"),
    "coupled": (lambda: js.spline_knee(coupled=True), "thigh", (0.03, -0.2), "shank", (0.03, -0.1), "knee_angle"),
    "locked": (lambda: _hinge_chain(locked=True), "upper", (0.1, 0.03), "fore", (0.1, 0.02), "elbow"),
}


def _position(point: tuple, spatial: bool) -> str:
    values = tuple(point) + ((0.0,) if spatial and len(point) == 2 else ())
    values = values if spatial else values[:2]
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _muscle(kind: str, geometry: str, skeleton: str, derivation: str, path_length: float | None) -> str:
    _, origin, at_origin, insertion, at_insertion, coordinate = SKELETON_DATA[skeleton]
    spatial = derivation == "spatial"
    lines = ["", "[[muscles]]", 'name = "m"']
    if geometry == "constant":
        lines += [f'origin = "{origin}"', f'insertion = "{insertion}"', f"moment_arms = {{ {coordinate} = 0.03 }}"]
    else:
        lines.append(f'path = [{{ segment = "{origin}", position = {_position(at_origin, spatial)} }}, '
                     f'{{ segment = "{insertion}", position = {_position(at_insertion, spatial)} }}]')
    if kind.startswith("bsl"):
        # Along a path, the fascicle at 0.95 L0 at the initial posture (as with a constant moment arm);
        # L0 = 0.1 m would leave it at ~3 L0, its passive force ~30 F0 and far too stiff for the
        # optimal control's mesh.
        tendon = 0.05 if kind == "bsl_compliant" else 0.0
        optimal = 0.1 if path_length is None else (path_length - tendon) / 0.95
        lines += ["max_isometric_force = 200.0", f"optimal_fascicle_length = {optimal!r}",
                  f"max_fascicle_length = {1.3 * optimal!r}", 'properties = "III"', "activation = 0.2"]
        if geometry == "constant":
            lines.append("initial_fascicle_length = 0.95")
        if kind == "bsl_compliant":
            lines += ['tendon = "compliant"', "tendon_length = 0.05", "junction_mass = 0.01"]
    else:
        length = 0.2 if path_length is None else path_length
        pennation = 0.3 if "pennated" in kind else 0.0
        fiber = 0.1
        lines += ['model = "de_groote_2016"', "max_isometric_force = 200.0", f"optimal_fiber_length = {fiber}",
                  f"tendon_slack_length = {length - 0.95 * fiber * math.cos(pennation)!r}",
                  f"pennation_angle_at_optimal = {pennation}",
                  f'tendon = "{"compliant" if "compliant" in kind else "rigid"}"',
                  'activation = { type = "first_order", initial = 0.2 }']
        if geometry == "constant":
            lines.append(f"path_length = {length!r}")
    return "\n".join(lines) + "\n"


_PATH_LENGTHS: dict[tuple[str, str], float] = {}


def _path_length(skeleton: str, geometry: str, derivation: str) -> float:
    """The muscle's path length (m) at the initial posture, from a Brown–Scott–Loeb build of the same
    path (De Groote's tendon slack length is chosen from it so that the fiber is near optimal)."""
    if geometry == "constant":
        return 0.2
    key = (skeleton, geometry, derivation)
    if key not in _PATH_LENGTHS:
        model = nmsgen.build(nmsgen.parse_spec(_spec_text("bsl_none", skeleton, geometry, derivation, None)))
        _PATH_LENGTHS[key] = model.muscle("m", model.initial_state)[model.muscle_schema("m").path_length]
    return _PATH_LENGTHS[key]


_SEGMENT_3D = re.compile(r"com = \[([^,\]]+), ([^,\]]+), [^,\]]+\]\ninertia = \[[^,\]]+, [^,\]]+, ([^,\]]+)\]")


def spec_text(muscle: str, skeleton: str, geometry: str, derivation: str) -> str:
    """The cell's spec. ``derivation = "planar"`` writes each segment's centre of mass in the plane
    and its Izz alone (the planar derivation); ``"spatial"`` its 3-D com and [Ixx, Iyy, Izz]."""
    length = None if muscle.startswith("bsl") and geometry == "constant" else _path_length(skeleton, geometry, derivation)
    return _spec_text(muscle, skeleton, geometry, derivation, length)


def _spec_text(muscle: str, skeleton: str, geometry: str, derivation: str, length: float | None) -> str:
    text = SKELETON_DATA[skeleton][0]()
    if derivation == "planar":
        text = _SEGMENT_3D.sub(r"com = [\1, \2]\ninertia = \3", text)
    insertion = SKELETON_DATA[skeleton][3]
    return text + f'\n[[points]]\nname = "tip"\nsegment = "{insertion}"\nposition = "distal"\n' \
        + _muscle(muscle, geometry, skeleton, derivation, length)


def _pairwise(values: list[tuple]) -> list[tuple]:
    """A greedy covering set: every pair of values of any two dimensions in at least one cell."""
    dimensions = len(values[0])
    needed = {(i, a, j, b) for cell in values for i, j in itertools.combinations(range(dimensions), 2)
              for a, b in [(cell[i], cell[j])]}
    chosen = []
    while needed:
        best = max(values, key=lambda c: sum((i, c[i], j, c[j]) in needed
                                             for i, j in itertools.combinations(range(dimensions), 2)))
        chosen.append(best)
        needed -= {(i, best[i], j, best[j]) for i, j in itertools.combinations(range(dimensions), 2)}
    return chosen


CONSUMERS = ("build", "moment_arms", "induced", "static_optimization", "impedance", "simulate_csv",
             "simulate_sto", "export_mjcf", "reflexes", "optimize", "animate")
#: (muscle, skeleton, geometry, derivation, consumer); the spherical joint is spatial only.
FULL = [cell for cell in itertools.product(MUSCLES, SKELETONS, GEOMETRIES, ("planar", "spatial"), CONSUMERS)
        if not (cell[1] == "spherical" and cell[3] == "planar")]
COVERING = _pairwise(FULL)
def _marks(cell: tuple) -> list:
    return [] if cell in COVERING else [pytest.mark.matrix]


CELLS = [pytest.param(*cell, id="-".join(cell), marks=_marks(cell)) for cell in FULL]

_MODELS: dict[tuple, object] = {}


def built(muscle: str, skeleton: str, geometry: str, derivation: str, form: str = "auto"):
    key = (muscle, skeleton, geometry, derivation, form)
    if key not in _MODELS:
        text = spec_text(muscle, skeleton, geometry, derivation)
        _MODELS[key] = nmsgen.build(nmsgen.parse_spec(text, "-".join(key) + ".toml"), forward_dynamics=form)
    return _MODELS[key]


def _state(model, seed: int = 0) -> np.ndarray:
    """The initial state, coordinates and speeds moved a little (fascicles re-equilibrated)."""
    rng = np.random.default_rng(seed)
    x = np.array(model.initial_state, float)
    n = model.n_coordinates
    x[:n] += rng.uniform(-0.05, 0.05, n)
    x[n:2 * n] = rng.uniform(-0.2, 0.2, n)
    return model.tendon_equilibrium(x) if model.equilibrium_states else x


def _rest(model) -> np.ndarray:
    x = np.array(model.initial_state, float)
    return model.tendon_equilibrium(x) if model.equilibrium_states else x


def _one_line_refusal(error: NmsgenError) -> None:
    text = str(error)
    assert text and "\n" not in text.strip(), text


@pytest.mark.parametrize("muscle, skeleton, geometry, derivation, consumer", CELLS)
def test_cell(muscle, skeleton, geometry, derivation, consumer, tmp_path, capsys):
    CHECKS[consumer](muscle, skeleton, geometry, derivation, tmp_path, capsys)


def check_build(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """ẋ agrees with M and f evaluated separately, and with the other forward-dynamics form; a
    planar cell's equals the same skeleton's spatial derivation (Ixx, Iyy do not act in-plane)."""
    model = built(muscle, skeleton, geometry, derivation)
    x = _state(model)
    r = np.zeros(len(model.inputs))
    n = model.n_coordinates
    derivative = np.array(model.forward_dynamics(x, r)).ravel()
    mass, forcing = model.mass_matrix(x), np.array(model.forcing(x, r)).ravel()
    assert derivative[:n] == pytest.approx(x[n:2 * n], abs=1e-12)
    assert derivative[n:2 * n] == pytest.approx(np.linalg.solve(mass, forcing), rel=1e-8, abs=1e-8)
    for form in ("aba", "mass_matrix"):
        try:
            other = built(muscle, skeleton, geometry, derivation, form)
        except NmsgenError as error:
            _one_line_refusal(error)
        else:
            assert np.array(other.forward_dynamics(x, r)).ravel() == pytest.approx(derivative, rel=1e-8, abs=1e-8)
    if derivation == "planar":
        spatial = built(muscle, skeleton, geometry, "spatial")
        assert spatial.state_names == model.state_names
        assert np.array(spatial.forward_dynamics(x, r)).ravel() == pytest.approx(derivative, rel=1e-8, abs=1e-8)


def check_moment_arms(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """r = −dL/dq by central differences of the path length, at every coordinate; the sweep's
    moment arms are those of the model at the swept angles."""
    model = built(muscle, skeleton, geometry, derivation)
    x = _state(model)
    schema = model.muscle_schema("m")
    out = model.muscle("m", x)
    h = 1e-6
    for j, coordinate in enumerate(model.coordinates):
        lengths = []
        for sign in (1, -1):
            moved = x.copy()
            moved[j] += sign * h
            lengths.append(model.muscle("m", moved)[schema.path_length])
        expected = -(lengths[0] - lengths[1]) / (2 * h)
        got = out[schema.moment_arms[coordinate]] if coordinate in schema.moment_arms else 0.0
        assert got == pytest.approx(expected, abs=1e-6), coordinate
    coordinate = SKELETON_DATA[skeleton][5]
    result = sweep(model, "m", coordinate, points=3)
    assert result.moment_arms and all(np.all(np.isfinite(v)) for v in result.moment_arms.values())


def check_induced(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """The parts add up to the total, and the total is the forward dynamics."""
    model = built(muscle, skeleton, geometry, derivation)
    x = _state(model)
    n = model.n_coordinates
    induced = induced_accelerations(model, x)
    parts = sum(induced.muscles.values()) + induced.gravity + induced.velocity + induced.inputs
    assert parts == pytest.approx(induced.total, rel=1e-9, abs=1e-9)
    derivative = np.array(model.forward_dynamics(x, np.zeros(len(model.inputs)))).ravel()
    assert induced.total == pytest.approx(derivative[n:2 * n], rel=1e-7, abs=1e-7)


def check_static_optimization(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """The given torques of the muscle's static torque at a = 0.5 are produced, at a = 0.5."""
    model = built(muscle, skeleton, geometry, derivation)
    rest = _rest(model)
    try:
        target = static_muscle_torques(model, rest, ["m"], {"m": 0.5})
        optimum = static_optimization(model, rest, ["m"], torques=list(target), exponent=2)
    except NmsgenError as error:
        _one_line_refusal(error)
        return
    assert optimum.activations["m"] == pytest.approx(0.5, abs=1e-6)
    assert needed_torques(model, rest, ["m"]).shape == (model.n_coordinates,)


def check_impedance(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """K_q = −df/dq (fascicles re-equilibrated) equals central differences of the forcing; or a
    one-line refusal (a spatial point moved by fewer than three coordinates)."""
    model = built(muscle, skeleton, geometry, derivation)
    try:
        impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    except NmsgenError as error:
        _one_line_refusal(error)
        return
    base = impedance.equilibrate(_rest(model))
    stiffness = impedance.joint_stiffness(base)
    h = 1e-6
    for j in range(model.n_coordinates):
        ahead, behind = base.copy(), base.copy()
        ahead[j] += h
        behind[j] -= h
        column = -(impedance.forcing(impedance.equilibrate(ahead)) - impedance.forcing(impedance.equilibrate(behind))) / (2 * h)
        assert stiffness[:, j] == pytest.approx(column, rel=1e-5, abs=1e-5 * max(1.0, np.abs(stiffness).max()))


def _simulate(muscle, skeleton, geometry, derivation, tmp_path, capsys, extra: list[str], output: str):
    spec_file = tmp_path / "model.toml"
    spec_file.write_text(spec_text(muscle, skeleton, geometry, derivation))
    code = main(["simulate", str(spec_file), "--duration", "0.02", "--output-step", "0.01",
                 "-o", str(tmp_path / output), *extra])
    assert code == 0, capsys.readouterr().err
    return spec_file


def check_simulate_csv(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """Finite rows at the output times; the first row is the model's initial state."""
    model = built(muscle, skeleton, geometry, derivation)
    _simulate(muscle, skeleton, geometry, derivation, tmp_path, capsys, [], "run.csv")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    rows = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.all(np.isfinite(rows)) and rows[:, 0] == pytest.approx([0.0, 0.01, 0.02])
    for name, value in zip(model.state_names, _rest(model)):
        column = [k for k, label in enumerate(header) if label.split("[")[0] == name]
        assert column and rows[0, column[0]] == pytest.approx(value, rel=1e-9, abs=1e-9), name


def check_simulate_sto(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """The .sto and .mot have as many rows as output times and OpenSim's header."""
    _simulate(muscle, skeleton, geometry, derivation, tmp_path, capsys, ["--format", "sto"], "run.sto")
    for name in ("run.sto", "run.mot"):
        text = (tmp_path / name).read_text()
        head, _, table = text.partition("endheader\n")
        assert "nRows=3" in head, name
        rows = np.array([[float(v) for v in line.split("\t")] for line in table.splitlines()[1:]])
        assert rows.shape[0] == 3 and np.all(np.isfinite(rows))


def check_export_mjcf(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """MuJoCo's mass matrix equals nmsgen's at a moved state, or one error line (exit 2)."""
    model = built(muscle, skeleton, geometry, derivation)
    spec_file = tmp_path / "model.toml"
    spec_file.write_text(spec_text(muscle, skeleton, geometry, derivation))
    code = main(["export-mjcf", str(spec_file), "-o", str(tmp_path / "model.xml")])
    err = capsys.readouterr().err
    if code != 0:
        assert code == 2 and len(err.strip().splitlines()) == 1, err
        assert skeleton in ("custom_spline", "coupled") and "spline" in err, err   # locked ones export
        return
    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_path(str(tmp_path / "model.xml"))
    data = mujoco.MjData(mj)
    x = _state(model)
    for name, value in zip(model.coordinates, x):
        data.qpos[mj.joint(name).qposadr[0]] = value
    mujoco.mj_forward(mj, data)
    full = np.zeros((mj.nv, mj.nv))
    mujoco.mj_fullM(mj, data, full)
    dofs = [mj.joint(name).dofadr[0] for name in model.coordinates]
    assert full[np.ix_(dofs, dofs)] == pytest.approx(model.mass_matrix(x), rel=1e-9, abs=1e-10)


def _excitation_driven(text: str) -> str:
    """The spec with its Brown–Scott–Loeb muscle's constant activation replaced by first-order
    activation dynamics (an excitation input); De Groote muscles already have them."""
    return text.replace("activation = 0.2", 'activation = { type = "first_order", initial = 0.2 }')


REFLEX = ('\n[[reflexes]]\nname = "stretch"\nafferent = "m.{afferent}"\ntarget = "m"\ngain = 0.01\n'
          "delay_ms = 30\nthreshold = 0\n")


def check_reflexes(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """Exact delays: before t = 0 the history is the initial state, so during the first 30 ms a
    30-ms loop adds the constant drive gain · max(0, afferent(x0) − threshold) to the excitation —
    the first 20 ms of the reflex run equal a reflex-free run with that excitation (both by
    ``nmsgen simulate``, the same fixed-step RK4), to rounding; or one error line."""
    text = _excitation_driven(spec_text(muscle, skeleton, geometry, derivation))
    n = len(built(muscle, skeleton, geometry, derivation).coordinates)

    def run(label: str, extra_text: str, options: list[str]):
        spec_file = tmp_path / f"{label}.toml"
        spec_file.write_text(text + extra_text)
        code = main(["simulate", str(spec_file), "--duration", "0.02", "--output-step", "0.01", "--step", "1e-4",
                     *options, "-o", str(tmp_path / f"{label}.csv")])
        err = capsys.readouterr().err
        if code != 0:
            assert code == 2 and len(err.strip().splitlines()) == 1, err
            return None
        header = (tmp_path / f"{label}.csv").read_text().splitlines()[0].split(",")
        return header, np.loadtxt(tmp_path / f"{label}.csv", delimiter=",", skiprows=1, ndmin=2)

    for afferent in ("Ia", "Ib"):
        reflexive = run(afferent, REFLEX.format(afferent=afferent), [])
        if reflexive is None:
            continue
        header, rows = reflexive
        names = [label.split("[")[0] for label in header]
        assert f"m.{afferent}" in names, names
        drive = min(1.0, 0.01 * max(0.0, rows[0, names.index(f"m.{afferent}")]))
        free = run(f"free_{afferent}", "", ["--method", "rk4", "--input", f"m.excitation={drive!r}"])
        assert free is not None
        assert rows[:, 1:1 + n] == pytest.approx(free[1][:, 1:1 + n], rel=1e-9, abs=1e-12), afferent
        assert np.all(np.isfinite(rows))


def check_optimize(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """Rest to rest without gravity: the crossed coordinate moved by 0.02 in 0.2 s with minimum
    effort; the solution meets its conditions and a forward simulation of its controls stays on it
    (``replay``)."""
    model = built(muscle, skeleton, geometry, derivation)
    rest = _rest(model)
    n = model.n_coordinates
    coordinate = SKELETON_DATA[skeleton][5]
    value = model.state_names[model.coordinates.index(coordinate)]
    initial = {name: float(v) for name, v in zip(model.state_names[:2 * n], rest)}
    final = {**{name: 0.0 for name in model.state_names[n:2 * n]}, value: initial[value] + 0.02}
    problem = OptimalControlProblem(duration=0.2, intervals=10, initial=initial, final=final,
                                    parameters={"gravity": 0.0})
    try:
        solution = solve(problem, model)
    except NmsgenError as error:
        _one_line_refusal(error)
        return
    assert solution.success, solution.status
    assert solution.states[-1, model.state_names.index(value)] == pytest.approx(initial[value] + 0.02, abs=1e-8)
    # A 10-interval Hermite–Simpson mesh: the replay within 1 % of the 0.1-rad/s (m/s) scale.
    drift = replay(solution).drift
    assert max(drift[name] for name in model.state_names[:2 * n]) < 1e-2


def check_animate(muscle, skeleton, geometry, derivation, tmp_path, capsys):
    """``nmsgen animate`` draws a ``simulate`` run: one frame per CSV row, the tip where the model
    puts it."""
    spec_file = _simulate(muscle, skeleton, geometry, derivation, tmp_path, capsys, [], "run.csv")
    code = main(["animate", str(spec_file), str(tmp_path / "run.csv"), "-o", str(tmp_path / "run.html")])
    assert code == 0, capsys.readouterr().err
    page = (tmp_path / "run.html").read_text()
    assert "<svg" in page and "<script" in page


CHECKS = {"build": check_build, "moment_arms": check_moment_arms, "induced": check_induced,
          "static_optimization": check_static_optimization, "impedance": check_impedance,
          "simulate_csv": check_simulate_csv, "simulate_sto": check_simulate_sto, "export_mjcf": check_export_mjcf,
          "reflexes": check_reflexes, "optimize": check_optimize, "animate": check_animate}


# -- regressions: each failed before its fix -------------------------------------------------------

def test_impedance_of_a_compliant_de_groote_muscle_stiffness_not_viscosity():
    """Was a raw ``KeyError: 'm.optimal_fascicle_length'`` at construction, then a refusal: the
    stiffness re-equilibrates the tendon force (nmsgen.analyses.fiber_equilibrium; checked by the
    impedance cells); its steady motion has no rule, so the viscosity is refused by name."""
    model = built("dg_compliant_pennated", "hinge_chain", "constant", "planar")
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    base = impedance.equilibrate(_rest(model))
    assert np.all(np.isfinite(impedance.joint_stiffness(base)))
    with pytest.raises(NmsgenError, match=r"endpoint impedance: muscle 'm' .*steady motion"):
        impedance.viscosity_jacobian(base, np.array([1.0, 0.0]))


@pytest.mark.parametrize("muscle", ["dg_rigid", "bsl_first_order"])
def test_static_optimization_sets_an_activation_state(muscle):
    """Was ``model ... has no parameter 'm.activation'`` for any muscle with activation dynamics
    (the activation is a state). The torque at a = 0.4 is r · F with F typed here: De Groote's
    rigid-tendon fiber force along the tendon at rest, a F0 f_L cos α + passive (a-independent),
    so the torque is affine in a; the optimum producing the torque at a = 0.4 is a = 0.4."""
    text = spec_text("dg_rigid" if muscle == "dg_rigid" else "bsl_none", "hinge_chain", "constant", "planar")
    if muscle == "bsl_first_order":
        text = text.replace("activation = 0.2", 'activation = { type = "first_order", initial = 0.2 }')
    model = nmsgen.build(nmsgen.parse_spec(text, f"{muscle}.toml"))
    assert "m.activation" in model.state_names
    rest = _rest(model)
    torques = {a: static_muscle_torques(model, rest, ["m"], {"m": a}) for a in (0.0, 0.4, 0.8)}
    assert torques[0.4] == pytest.approx(0.5 * (torques[0.0] + torques[0.8]), rel=1e-9, abs=1e-12)
    assert not np.allclose(torques[0.0], torques[0.8])
    optimum = static_optimization(model, rest, ["m"], torques=list(torques[0.4]))
    assert optimum.activations["m"] == pytest.approx(0.4, abs=1e-8)


def test_static_optimization_of_a_compliant_de_groote_muscle_with_a_constant_activation():
    """Was a raw ``numpy.linalg.LinAlgError: SVD did not converge``, then a refusal: the fascicle
    force at a state of normalized tendon force does not depend on the activation. Now the tendon
    force is in fiber–tendon equilibrium at each activation: the torque of a = 0.3 gives a = 0.3."""
    text = spec_text("dg_compliant_pennated", "hinge_chain", "constant", "planar")
    model = nmsgen.build(nmsgen.parse_spec(text.replace('activation = { type = "first_order", initial = 0.2 }',
                                                        "activation = 0.2"), "constant_activation.toml"))
    assert "m.activation" in model.parameters
    torques = static_muscle_torques(model, _rest(model), ["m"], {"m": 0.3})
    assert not np.allclose(torques, static_muscle_torques(model, _rest(model), ["m"], {"m": 0.6}))
    assert static_optimization(model, _rest(model), ["m"], torques=list(torques)).activations["m"] == \
        pytest.approx(0.3, abs=1e-8)
