"""Generated code: deterministic, up to date in generated/, standalone, and C-compilable."""
from __future__ import annotations

import hashlib
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nmsgen.codegen import generate_module
from nmsgen.compiled import CompiledModel
from nmsgen.models import bundled_names, bundled_spec

from conftest import compiled_bundled, symbolic_bundled

ROOT = Path(__file__).resolve().parents[2]

GENERATE = "import sys, nmsgen; from nmsgen.codegen import generate_module; sys.stdout.write(generate_module(nmsgen.load(sys.argv[1])))"


def test_generation_is_byte_identical_across_processes_and_hash_seeds():
    spec = str(bundled_spec("chapter_arm"))
    outputs = []
    for seed in ("0", "12345"):
        environment = dict(os.environ, PYTHONHASHSEED=seed)
        run = subprocess.run([sys.executable, "-c", GENERATE, spec], capture_output=True, env=environment, check=True)
        outputs.append(run.stdout)
    assert outputs[0] == outputs[1]
    assert outputs[0].decode() == generate_module(symbolic_bundled("chapter_arm"))


GENERATE_FROM_TEXT = (
    "import sys, pathlib, nmsgen; from nmsgen.codegen import generate_module; "
    "text = pathlib.Path(sys.argv[1]).read_text(encoding='utf-8'); "
    "sys.stdout.write(generate_module(nmsgen.derive(nmsgen.parse_spec(text, 'arm.toml'))))"
)


def test_spec_parsed_from_text_gives_the_same_bytes_from_any_directory_and_hash_seed(tmp_path):
    """The header's digest hashes the spec text, never a file of the spec's name in the cwd."""
    text = bundled_spec("chapter_arm").read_text(encoding="utf-8")
    source = tmp_path / "elsewhere" / "input.toml"
    source.parent.mkdir()
    source.write_text(text, encoding="utf-8")
    plain, decoy = tmp_path / "plain", tmp_path / "decoy"
    plain.mkdir()
    decoy.mkdir()
    (decoy / "arm.toml").write_text(text.replace("chapter's", "a decoy's"), encoding="utf-8")
    outputs = []
    for directory, seed in ((plain, "0"), (decoy, "0"), (decoy, "4242")):
        environment = dict(os.environ, PYTHONHASHSEED=seed)
        run = subprocess.run([sys.executable, "-c", GENERATE_FROM_TEXT, str(source)], cwd=directory,
                             capture_output=True, env=environment, check=True)
        outputs.append(run.stdout)
    assert outputs[1] == outputs[0]
    assert outputs[2] == outputs[0]
    expected = hashlib.sha256(text.encode("utf-8")).hexdigest()
    assert f"Spec SHA-256: {expected}\n" in outputs[0].decode()


@pytest.mark.parametrize("name", bundled_names())
def test_generated_directory_is_up_to_date(name):
    path = ROOT / "generated" / f"{name}.py"
    assert path.is_file(), f"{path} is missing: run `make generate`"
    assert path.read_text(encoding="utf-8") == generate_module(symbolic_bundled(name)), (
        f"{path} is stale: run `make generate`"
    )


def test_generated_module_is_standalone_and_matches_the_compiled_model():
    path = ROOT / "generated" / "chapter_arm.py"
    spec = importlib.util.spec_from_file_location("generated_chapter_arm", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    imports = [line for line in path.read_text(encoding="utf-8").splitlines() if line.startswith(("import ", "from "))]
    assert imports == ["import casadi as ca"]
    from_file = CompiledModel.from_module(module)
    direct = compiled_bundled("chapter_arm")
    x = np.array([1.1, 0.4, 0.5, -2.0])
    r = np.array([1.0, -2.0, 30.0, 40.0])
    np.testing.assert_array_equal(from_file.forward_dynamics(x, r), direct.forward_dynamics(x, r))


def test_c_code_matches_the_casadi_functions(tmp_path):
    from nmsgen.ccode import compile_c

    model = compiled_bundled("chapter_arm")
    compiled = compile_c(model, tmp_path)
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.uniform(-2, 2, 4)
        r = rng.uniform(-50, 50, 4)
        np.testing.assert_allclose(compiled.forward_dynamics(x, r), model.forward_dynamics(x, r), rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(compiled.point("hand", x)[2], model.point("hand", x)[2], atol=1e-15)
    libraries = sorted(tmp_path.glob("*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    compile_c(model, tmp_path)  # cached: not rebuilt
    assert libraries[0].stat().st_mtime_ns == stamp


def test_missing_compiler_is_a_clear_error(tmp_path, monkeypatch):
    from nmsgen.ccode import compile_c
    from nmsgen.errors import ToolchainError

    monkeypatch.setenv("CC", "no-such-compiler-here")
    with pytest.raises(ToolchainError, match="no C compiler found"):
        compile_c(compiled_bundled("chapter_arm"), tmp_path)


def test_a_hostile_file_name_cannot_inject_code(tmp_path):
    import nmsgen
    from nmsgen.models import pendulum_chain_spec

    name = 'evil"""; raise SystemExit("injected"); """.toml'
    path = tmp_path / name
    path.write_text(pendulum_chain_spec(1))
    source = generate_module(nmsgen.load(path))
    assert "raise SystemExit" not in source
    CompiledModel.from_source(source)  # executes cleanly
