"""Stage 3: render a symbolic model into a standalone Python module (text) from ``templates/``.

The module builds CasADi ``Function``s from SymPy's common-subexpression (CSE) output; see
``templates/model_module.py.tmpl`` for what it defines. The template is package data: the
top-level ``templates/`` directory is installed as ``nmsgen.templates`` (pyproject's
``package-dir``) and read with :mod:`importlib.resources`. Output is deterministic: the same spec
text gives byte-identical text whatever the current directory or hash seed (no time stamps,
absolute paths, file look-ups or hash-ordered containers).
"""
from __future__ import annotations

import re
import string
import textwrap
from importlib import resources
from pathlib import Path

import sympy
from sympy.printing.pycode import PythonCodePrinter

from .muscle.registry import DEFAULT_MODEL
from .symbolic.model import SymbolicModel
from .version import __version__

TEMPLATE_PACKAGE = "nmsgen.templates"
MODULE_TEMPLATE = "model_module.py.tmpl"


class _CasadiPrinter(PythonCodePrinter):
    """Prints SymPy expressions as Python on CasADi symbols; model symbols map to q[i], u[i], ..."""

    _kf = {
        "sin": "ca.sin", "cos": "ca.cos", "tan": "ca.tan", "exp": "ca.exp", "log": "ca.log",
        "Abs": "ca.fabs", "atan2": "ca.atan2", "atan": "ca.atan", "tanh": "ca.tanh",
    }

    def __init__(self, names: dict[sympy.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True, "standard": "python3", "order": "none"})
        self._names = names

    def doprint(self, expr, assign_to=None) -> str:
        """The code of ``expr``, as SymPy's ``CodePrinter.doprint`` prints it; an expression with
        nothing that method rewrites (``re`` of an unevaluated expression, constants to declare,
        unsupported functions) is printed without its rewriting pass over the whole tree."""
        if assign_to is None and isinstance(expr, sympy.Basic) and not expr.has(sympy.re, sympy.UnevaluatedExpr):
            self._not_supported, self._number_symbols = set(), set()
            text = self._print(expr)
            if not self._not_supported and not self._number_symbols:
                return "\n".join(self._format_code(text.splitlines()))
        return super().doprint(expr, assign_to)

    def _print_Symbol(self, expr: sympy.Symbol) -> str:  # noqa: N802 (SymPy's naming)
        return self._names.get(expr, expr.name)

    def _print_Float(self, expr: sympy.Float) -> str:  # noqa: N802
        return repr(float(expr))

    def _print_Pi(self, expr) -> str:  # noqa: N802
        return repr(float(sympy.pi))

    def _print_Piecewise(self, expr: sympy.Piecewise) -> str:  # noqa: N802
        *branches, (last, condition) = expr.args
        if condition != sympy.true:
            raise ValueError("a Piecewise without a final otherwise-branch cannot be generated")
        result = self._print(last)
        for value, condition in reversed(branches):
            result = f"ca.if_else({self._print(condition)}, {self._print(value)}, {result})"
        return result

    def _print_And(self, expr: sympy.And) -> str:  # noqa: N802 (a Piecewise's merged conditions)
        return self._nested("ca.logic_and", expr.args)

    def _print_Or(self, expr: sympy.Or) -> str:  # noqa: N802
        return self._nested("ca.logic_or", expr.args)

    def _print_Not(self, expr: sympy.Not) -> str:  # noqa: N802
        return f"ca.logic_not({self._print(expr.args[0])})"

    def _print_conjugate(self, expr) -> str:  # noqa: N802
        # Every model quantity is real; SymPy keeps conjugate() when it cannot prove that.
        return self._print(expr.args[0])

    def _print_Max(self, expr: sympy.Max) -> str:  # noqa: N802
        return self._nested("ca.fmax", expr.args)

    def _print_Min(self, expr: sympy.Min) -> str:  # noqa: N802
        return self._nested("ca.fmin", expr.args)

    def _nested(self, function: str, arguments) -> str:
        result = self._print(arguments[0])
        for argument in arguments[1:]:
            result = f"{function}({result}, {self._print(argument)})"
        return result

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:  # noqa: N802
        if expr.exp == sympy.S.Half:
            return f"ca.sqrt({self._print(expr.base)})"
        if expr.exp == -sympy.S.Half:
            return f"(1/ca.sqrt({self._print(expr.base)}))"
        return super()._print_Pow(expr, rational=rational)


def _evaluation_order(definitions: dict[sympy.Symbol, sympy.Expr]) -> list[sympy.Symbol]:
    """The defined symbols ordered so that each comes after everything it uses (deterministic:
    depth first, in the order of ``definitions``)."""
    order: list[sympy.Symbol] = []
    done: set[sympy.Symbol] = set()

    def visit(symbol: sympy.Symbol) -> None:
        stack = [(symbol, iter(sorted(definitions[symbol].free_symbols & definitions.keys(), key=str)))]
        while stack:
            current, pending = stack[-1]
            for dependency in pending:
                if dependency not in done:
                    stack.append((dependency, iter(sorted(definitions[dependency].free_symbols & definitions.keys(), key=str))))
                    break
            else:
                stack.pop()
                if current not in done:
                    done.add(current)
                    order.append(current)

    for symbol in definitions:
        if symbol not in done:
            visit(symbol)
    return order


#: Generated assignments longer than this many characters are wrapped (inside parentheses).
LINE_WIDTH = 110


def _assignment(name: str, expression: str) -> str:
    """``    name = expression`` as one line, or wrapped in parentheses at the spaces between tokens
    (printed expressions have spaces only between tokens, so the code means the same)."""
    line = f"    {name} = {expression}"
    if len(line) <= LINE_WIDTH:
        return line
    lines = textwrap.wrap(expression, LINE_WIDTH - 8, break_long_words=False, break_on_hyphens=False)
    return f"    {name} = (\n" + "\n".join(f"        {part}" for part in lines) + "\n    )"


def _wrapped(text: str, column: int, indent: int) -> str:
    """Printed code ``text`` (a bracketed value starting at ``column``) wrapped at the spaces between
    its tokens into lines of at most :data:`LINE_WIDTH`, continuation lines indented ``indent``.
    Only for text whose string literals hold no spaces (model names are identifiers)."""
    if column + len(text) <= LINE_WIDTH:
        return text
    lines = textwrap.wrap(text, LINE_WIDTH, initial_indent=" " * column, subsequent_indent=" " * indent,
                          break_long_words=False, break_on_hyphens=False)
    return "\n".join(lines)[column:]


def module_template() -> string.Template:
    """The generated module's template, read from the installed package data."""
    source = resources.files(TEMPLATE_PACKAGE).joinpath(MODULE_TEMPLATE)
    return string.Template(source.read_text(encoding="utf-8"))


def spec_digest(model: SymbolicModel) -> str:
    """SHA-256 (hex) of the spec's TOML text, recorded when it was parsed (no file is read)."""
    return model.spec.source_sha256


#: The forms of the forward dynamics a generated module can compute u̇ by: ``"aba"``, the
#: articulated-body algorithm (O(N), :mod:`nmsgen.symbolic.articulated`); ``"mass_matrix"``,
#: ``M⁻¹ f`` by an unrolled LDLᵀ factorisation of the mass matrix (O(N³)); ``"auto"``, the
#: articulated-body algorithm from :data:`nmsgen.codegen.ABA_FROM_COORDINATES` coordinates on.
FORWARD_DYNAMICS_FORMS = ("auto", "aba", "mass_matrix")

#: ``"auto"`` uses the articulated-body algorithm for models with at least this many
#: coordinates (planar chains, folded: 438 against 474 instructions at 6, 352 against 336 at 5;
#: tests/benchmarks/big_models.py).
ABA_FROM_COORDINATES = 6

_LDLT_SOLVE = 'ca.vertcat(*_solve_symmetric_positive_definite(out["mass_matrix"], out["forcing"]))'


def forward_dynamics_form(model: SymbolicModel, forward_dynamics: str = "auto") -> str:
    """The form (``"aba"`` or ``"mass_matrix"``) ``model``'s module computes u̇ by when asked for
    ``forward_dynamics`` (one of :data:`nmsgen.codegen.FORWARD_DYNAMICS_FORMS`); a model without an
    articulated-body program (or without coordinates) always takes the mass-matrix form."""
    if forward_dynamics not in FORWARD_DYNAMICS_FORMS:
        raise ValueError(f"forward_dynamics must be one of {', '.join(FORWARD_DYNAMICS_FORMS)}, "
                         f"not {forward_dynamics!r}")
    n = len(model.coordinates)
    if model.articulated is None or n == 0 or forward_dynamics == "mass_matrix":
        return "mass_matrix"
    if forward_dynamics == "aba" or n >= ABA_FROM_COORDINATES:
        return "aba"
    return "mass_matrix"


def generate_module(model: SymbolicModel, forward_dynamics: str = "auto") -> str:
    """The generated module's source text for ``model``; u̇ by the form
    :func:`nmsgen.codegen.forward_dynamics_form` picks for ``forward_dynamics``."""
    aba = forward_dynamics_form(model, forward_dynamics) == "aba"
    names: dict[sympy.Symbol, str] = {}
    for i, (q, u) in enumerate(zip(model.coordinates, model.speeds)):
        names[q] = f"q[{i}]"
        names[u] = f"u[{i}]"
    for i, symbol in enumerate(model.muscle_states):
        names[symbol] = f"z[{i}]"
    for i, symbol in enumerate(model.inputs):
        names[symbol] = f"r[{i}]"
    for i, parameter in enumerate(model.parameters):
        names[parameter.symbol] = f"p[{i}]"
    for i, symbol in enumerate(model.muscle_forces):
        names[symbol] = f"muscle_force_{i}"
    # Named intermediates of muscle paths (a wrapped path's length, moment arms, ...).
    path_definitions = [(i.symbol, i.expression) for m in model.muscles.values() for i in m.intermediates]
    for i, (symbol, _) in enumerate(path_definitions):
        names[symbol] = f"path_{i}"
    n = len(model.coordinates)
    # The evaluation program (planar models) computes M and f through intermediate assignments;
    # without one (spatial models) the readable M and f are emitted as they are.
    program = model.evaluation
    assignments = program.assignments if program is not None else ()
    mass_matrix_out = program.mass_matrix if program is not None else model.mass_matrix
    forcing_out = program.forcing if program is not None else model.forcing
    upper = [(i, j) for i in range(n) for j in range(i, n)]
    muscle_definitions = list(model.muscle_forces.items())
    sources = model.forces_by_source
    articulated = model.articulated.assignments if aba else ()
    # The named points by their recursive program where the derivation has one (planar trees, spatial
    # trees of rotations).
    point_program = model.point_program
    points_out = point_program.points if point_program is not None else model.points
    point_assignments = point_program.assignments if point_program is not None else ()
    # Each intermediate once (the forces by source may use some of the point program's).
    definitions_in = list(dict(path_definitions + muscle_definitions + list(assignments) + list(sources.assignments)
                               + list(articulated) + list(point_assignments)).items())
    outputs: list[sympy.Expr] = [expression for _, expression in definitions_in]
    outputs += [mass_matrix_out[i, j] for i, j in upper]
    outputs += list(forcing_out)
    for point in points_out.values():
        outputs += list(point.position) + list(point.velocity) + list(point.jacobian)
    outputs += ([point_program.kinetic_energy, point_program.potential_energy] if point_program is not None
                else [model.kinetic_energy, model.potential_energy])
    outputs += list(model.muscle_state_rates)
    muscles = list(model.muscles.values())
    for muscle in muscles:
        outputs += list(muscle.outputs.values())
    residuals = [m.equilibrium_residual for m in muscles if m.equilibrium_residual is not None]
    outputs += residuals
    muscle_columns = sources.muscles.shape[1]
    for vector in (sources.gravity, sources.velocity_products, sources.joint_limits, sources.inputs):
        outputs += list(vector)
    outputs += [sources.muscles[i, k] for k in range(muscle_columns) for i in range(n)]
    if aba:
        outputs += list(model.articulated.accelerations)
    replacements, reduced = sympy.cse(
        outputs, symbols=sympy.numbered_symbols("x"), optimizations=None, order="canonical"
    )
    definitions = dict(replacements)
    definitions.update((symbol, reduced[k]) for k, (symbol, _) in enumerate(definitions_in))
    printer = _CasadiPrinter(names)
    # The parameters are used as p[i]; a comment names each (nothing else in the module does).
    parameter_comments = [f"    # p[{i}]: {parameter.name}" for i, parameter in enumerate(model.parameters)]
    body = "\n".join(parameter_comments + [
        _assignment(printer.doprint(symbol), printer.doprint(definitions[symbol])) for symbol in _evaluation_order(definitions)
    ]) or "    pass"
    printed = [printer.doprint(e) for e in reduced[len(definitions_in):]]
    cursor = 0

    def take(count: int) -> list[str]:
        nonlocal cursor
        chunk = printed[cursor:cursor + count]
        cursor += count
        return chunk

    entries = dict(zip(upper, take(len(upper))))
    mass_matrix = "[" + ", ".join(
        "[" + ", ".join(entries[(min(i, j), max(i, j))] for j in range(n)) + "]" for i in range(n)
    ) + "]"
    forcing = "[" + ", ".join(take(n)) + "]"
    point_outputs = []
    for point in points_out.values():
        dimension = len(point.position)
        position, velocity, jacobian = take(dimension), take(dimension), take(dimension * n)
        rows = ["[" + ", ".join(jacobian[k * n:(k + 1) * n]) + "]" for k in range(dimension)]
        point_outputs.append(f"([{', '.join(position)}], [{', '.join(velocity)}], [{', '.join(rows)}])")
    kinetic, potential = take(2)
    state_rates = "[" + ", ".join(take(len(model.muscle_states))) + "]"
    muscle_values = "{" + ", ".join(
        f"{m.name!r}: {{" + ", ".join(f"{key!r}: {value}" for key, value in zip(m.outputs, take(len(m.outputs)))) + "}"
        for m in muscles
    ) + "}"
    equilibrium = "[" + ", ".join(take(len(residuals))) + "]"
    source_vectors = {key: "[" + ", ".join(take(n)) + "]"
                      for key in ("gravity", "velocity_products", "joint_limits", "inputs")}
    source_vectors["muscles"] = "[" + ", ".join("[" + ", ".join(take(n)) + "]" for _ in range(muscle_columns)) + "]"
    forces_by_source = "{" + ", ".join(f"{key!r}: {value}" for key, value in source_vectors.items()) + "}"
    accelerations = ("\n        # u' by the articulated-body algorithm (nmsgen.symbolic.articulated)"
                     f"\n        \"accelerations\": {_wrapped('[' + ', '.join(take(n)) + ']', 25, 12)},") if aba else ""
    state_names = [s.name for s in model.muscle_states]
    n_base = 2 * n
    equilibrium_states = tuple(n_base + state_names.index(m.fascicle_length_state.name)
                               for m in muscles if m.fascicle_length_state is not None)
    spec = model.spec
    return module_template().substitute(
        name=spec.name,
        name_repr=repr(spec.name),
        version=__version__,
        # The file name goes into a docstring: keep only harmless characters (it is not code).
        source_file=re.sub(r"[^A-Za-z0-9._-]", "_", Path(spec.file).name),
        spec_sha256=spec_digest(model),
        coordinates=_wrapped(repr(model.coordinate_names), 14, 4),
        # Only models with translational coordinates name them (other modules stay as they were).
        translations=_translations_line(model) + _clamped_line(model),
        inputs=_wrapped(repr(model.input_names), 9, 4),
        parameters=_wrapped(repr(model.parameter_names), 13, 4),
        parameter_defaults=_wrapped(repr(tuple(p.default for p in model.parameters)), 21, 4),
        initial_state=_wrapped(repr(model.initial_state()), 16, 4),
        joint_ranges=_wrapped(repr(tuple(c.range for c in spec.coordinates)), 15, 4),
        points=_wrapped(repr(tuple(points_out)), 9, 4),
        point_dimension="3" if model.spec.spatial else "2",  # a point's world coordinates
        body=body,
        mass_matrix=_wrapped(mass_matrix, 23, 12),
        forcing=_wrapped(forcing, 19, 12),
        point_outputs=_wrapped("[" + ", ".join(point_outputs) + "]", 18, 12),
        kinetic_energy=_wrapped(kinetic, 26, 12),
        potential_energy=_wrapped(potential, 28, 12),
        muscle_states=_wrapped(repr(tuple(state_names)), 16, 4),
        muscle_outputs=_wrapped(repr({m.name: m.schema.names for m in muscles}), 10, 4),
        muscle_models=_muscle_models(muscles),
        muscle_units=_unit_table(muscles),
        equilibrium_states=_wrapped(repr(equilibrium_states), 21, 4),
        state_rates=_wrapped(state_rates, 23, 12),
        muscle_values=_wrapped(muscle_values, 19, 12),
        equilibrium=_wrapped(equilibrium, 23, 12),
        forces_by_source=_wrapped(forces_by_source, 28, 12),
        accelerations=accelerations,
        acceleration='ca.vertcat(*out["accelerations"])' if aba else _LDLT_SOLVE,
    )


def _unit_table(muscles: list) -> str:
    """The ``MUSCLE_UNITS`` literal: each muscle's output units in schema order, one muscle per
    line, wrapped between the units (which may hold spaces, so :func:`_wrapped` cannot wrap them)."""
    if not muscles:
        return "{}"
    lines = ["{"]
    for muscle in muscles:
        lines.append(f"    {muscle.name!r}: (")
        current = "       "
        for unit in (repr(o.unit) + "," for o in muscle.schema.outputs):
            if len(current) + 1 + len(unit) > LINE_WIDTH:
                lines.append(current)
                current = "       "
            current += " " + unit
        lines += [current, "    ),"]
    return "\n".join(lines + ["}"])


def _muscle_models(muscles: list) -> str:
    """The ``MUSCLE_MODELS`` line of the muscles whose model is not the default (none: no line)."""
    models = {m.name: m.model for m in muscles if m.model != DEFAULT_MODEL}
    if not models:
        return ""
    return ("\n#: Muscle models other than the default (nmsgen.muscle.registry.DEFAULT_MODEL), by muscle."
            f"\nMUSCLE_MODELS = {models!r}")


def write_module(model: SymbolicModel, directory: str | Path, force: bool = False,
                 forward_dynamics: str = "auto") -> Path:
    """Write ``<directory>/<model name>.py`` atomically and return its path. An existing file is
    replaced only if nmsgen wrote it and it was not edited since (its manifest digest), or with
    ``force``; otherwise :class:`~nmsgen.errors.OutputError`. ``forward_dynamics`` as for
    :func:`nmsgen.codegen.generate_module`."""
    from .output_files import write_file

    return write_file(Path(directory) / f"{model.name}.py", generate_module(model, forward_dynamics), "-o", force)


def _clamped_line(model: SymbolicModel) -> str:
    """``\nCLAMPED = (...)``: the free coordinates whose values must stay in their ranges
    (OpenSim's ``clamped``; checked on initial states by ``simulate``), or nothing."""
    names = tuple(c.name for c in model.spec.coordinates if c.clamped and c.range is not None)
    return f"\nCLAMPED = {_wrapped(repr(names), 10, 4)}" if names else ""


def _translations_line(model: SymbolicModel) -> str:
    """``\nTRANSLATIONS = (...)``: the coordinates that are distances (m), or nothing."""
    names = tuple(c.name for c in model.spec.coordinates if c.kind == "translation")
    return f"\nTRANSLATIONS = {_wrapped(repr(names), 15, 4)}" if names else ""
