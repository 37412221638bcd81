"""The import graph of nmsgen/: one way through the stages, no cycle, no private name across modules.

Every module of the package is parsed with ``ast`` (nothing is imported); every ``import`` and
``from ... import`` counts, wherever it is (module level, inside functions, under
``TYPE_CHECKING``). ``from package import name`` is an edge to the submodule ``package.name``
when there is one, else to the package. A package's ``__init__`` running before its submodules
is not counted as an edge (it would make every module depend on the public facade).
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[2] / "nmsgen"

#: The stages in data-flow order; a module may import its own stage and earlier ones only. Keys
#: are module names or package prefixes (the longest match wins); ``nmsgen`` itself (the public
#: facade, ``nmsgen/__init__.py``) matches only exactly and comes last: no module imports it.
STAGES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("helpers", ("nmsgen.errors", "nmsgen.conventions", "nmsgen.parameters", "nmsgen.units", "nmsgen.version",
                 "nmsgen.models", "nmsgen.output_files", "nmsgen.muscle.parameter_sets",
                 "nmsgen.muscle.registry",  # the registry imports nothing of nmsgen (models load by name)
                 "nmsgen.reflexes.afferents")),  # the afferents' names, for the spec and the sensors
    ("spec", ("nmsgen.spec", "nmsgen.osim")),  # nmsgen.osim: the .osim importer writes spec text
    ("symbolic", ("nmsgen.symbolic", "nmsgen.muscle", "nmsgen.reflexes")),
    ("codegen", ("nmsgen.codegen",)),
    ("compiled", ("nmsgen.compiled",)),
    ("ccode", ("nmsgen.ccode",)),
    ("pipeline", ("nmsgen.pipeline",)),
    ("simulate", ("nmsgen.simulate", "nmsgen.delayed", "nmsgen.stepping")),
    ("analyses", ("nmsgen.analyses", "nmsgen.optimal")),
    ("exporters", ("nmsgen.exporters",)),
    ("comparison", ("nmsgen.comparison",)),  # compare-opensim: builds and simulates, runs OpenSim's side
    ("sweeps", ("nmsgen.sweeps",)),
    ("studies", ("nmsgen.studies",)),
    ("cli", ("nmsgen.cli", "nmsgen.__main__")),
    ("api", ("nmsgen",)),
)


def module_files(root: Path) -> dict[str, Path]:
    """Every module under ``root`` (the package directory) by its dotted name."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = (root.name,) + path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = path
    return modules


def imports(name: str, path: Path, modules: dict[str, Path]) -> list[tuple[str, str, int]]:
    """``(imported module, imported name or "", line)`` for every import in module ``name`` of
    the package (other packages are left out)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top = next(iter(modules)).split(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found += [(alias.name, "", node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                found.append((submodule, "", node.lineno) if submodule in modules
                             else (source, alias.name, node.lineno))
    return [(target, imported, line) for target, imported, line in found
            if target == top or target.startswith(top + ".")]


def import_graph(root: Path) -> dict[str, set[str]]:
    modules = module_files(root)
    return {name: {target for target, _, _ in imports(name, path, modules) if target != name}
            for name, path in modules.items()}


def stage(module: str, stages=STAGES) -> int | None:
    """The index of ``module``'s stage in ``stages`` (longest matching prefix), or None."""
    best, best_length = None, -1
    for index, (_, prefixes) in enumerate(stages):
        for prefix in prefixes:
            exact_only = "." not in prefix
            if module == prefix or (not exact_only and module.startswith(prefix + ".")):
                if len(prefix) > best_length:
                    best, best_length = index, len(prefix)
    return best


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The groups of modules that import each other (strongly connected, more than one module),
    each sorted by name."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def connect(node: str) -> None:  # Tarjan's algorithm
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph.get(node, ())):
            if target not in index:
                connect(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            connect(node)
    return sorted(groups)


def cycle_through(group: list[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest path from the group's first module back to itself, inside the group."""
    start, members = group[0], set(group)
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for target in sorted(graph[node] & members):
                if target == start:
                    return paths[node] + [start]
                if target not in paths:
                    paths[target] = paths[node] + [target]
                    following.append(target)
        frontier = following
    raise AssertionError("a strongly connected group without a cycle")


def backward_imports(root: Path, stages=STAGES) -> list[str]:
    """Each import of a later stage, as 'module (stage) imports target (stage)'."""
    names = [n for n, _ in stages]
    problems = []
    for module, targets in sorted(import_graph(root).items()):
        for target in sorted(targets):
            own, other = stage(module, stages), stage(target, stages)
            if own is not None and other is not None and other > own:
                problems.append(f"{module} ({names[own]}) imports {target} ({names[other]})")
    return problems


def private_imports(root: Path) -> list[str]:
    """Each ``from module import _name`` of the package (dunder names such as ``__version__`` aside)."""
    modules = module_files(root)
    return [f"{name}:{line} imports {imported} from {target}"
            for name, path in modules.items() for target, imported, line in imports(name, path, modules)
            if imported.startswith("_") and not imported.startswith("__")]


def test_every_module_has_a_stage():
    unplaced = [m for m in module_files(PACKAGE_ROOT) if stage(m) is None]
    assert not unplaced, f"add these modules to STAGES: {unplaced}"


def test_the_import_graph_has_no_cycle():
    graph = import_graph(PACKAGE_ROOT)
    found = cycles(graph)
    assert not found, "import cycles: " + "; ".join(" -> ".join(cycle_through(group, graph)) for group in found)


def test_no_module_imports_a_later_stage():
    assert backward_imports(PACKAGE_ROOT) == []


def test_no_module_imports_a_private_name_of_another():
    assert private_imports(PACKAGE_ROOT) == []


# -- the checks themselves, on small packages with known faults ----------------------------------

def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "nmsgen"
    for relative, text in files.items():
        path = root / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def test_a_cycle_through_a_function_level_import_is_found(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "compiled.py": "def run():\n    from .simulate import simulate\n",
        "simulate.py": "def simulate():\n    from . import ccode\n",
        "ccode.py": "from .compiled import run\n",
        "spec.py": "import nmsgen.errors\n",
        "errors.py": "",
    })
    graph = import_graph(root)
    assert cycles(graph) == [["nmsgen.ccode", "nmsgen.compiled", "nmsgen.simulate"]]
    assert cycle_through(cycles(graph)[0], graph) == ["nmsgen.ccode", "nmsgen.compiled", "nmsgen.simulate", "nmsgen.ccode"]


def test_a_backward_import_under_type_checking_is_found(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "symbolic/__init__.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..compiled import X\n",
        "compiled.py": "from .symbolic import derive\nfrom .errors import ModelError\n",
        "errors.py": "",
    })
    assert backward_imports(root) == ["nmsgen.symbolic (symbolic) imports nmsgen.compiled (compiled)"]


def test_importing_the_public_facade_from_inside_is_backward(tmp_path):
    root = _package(tmp_path, {"__init__.py": "from .codegen import x\n", "codegen.py": "from . import __version__\n"})
    assert backward_imports(root) == ["nmsgen.codegen (codegen) imports nmsgen (api)"]
    assert private_imports(root) == []  # a dunder is not a private name


def test_a_private_name_is_found_and_a_submodule_is_not_a_name(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "symbolic/__init__.py": "",
        "symbolic/angles.py": "def _exact(): pass\n",
        "symbolic/spatial.py": "from .angles import _exact\nfrom . import angles\n",
    })
    assert private_imports(root) == ["nmsgen.symbolic.spatial:1 imports _exact from nmsgen.symbolic.angles"]
    assert import_graph(root)["nmsgen.symbolic.spatial"] == {"nmsgen.symbolic.angles"}


@pytest.mark.parametrize("module, expected", [
    ("nmsgen", "api"), ("nmsgen.symbolic.kane", "symbolic"), ("nmsgen.muscle.assembly", "symbolic"),
    ("nmsgen.muscle.parameter_sets", "helpers"), ("nmsgen.spec.muscles", "spec"), ("nmsgen.studies.preflex", "studies"),
])
def test_a_module_takes_the_stage_of_its_longest_prefix(module, expected):
    assert STAGES[stage(module)][0] == expected
