"""A corpus of hostile spec files (tests/spec/hostile/): each fails with one clear line naming the file.

Every file of the corpus goes through reading, validation and derivation in-process; a sample
goes through the installed command as a subprocess (exit code 2, one line on stderr, no
traceback). Files too big to commit (50 MB, a 10,000-segment chain or star) are written at test
time in ``tmp_path``.
"""
from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from nmsgen.errors import NmsgenError, SpecError
from nmsgen.symbolic import load

HOSTILE = Path(__file__).parent / "hostile"
EXPECTED: dict[str, str] = tomllib.loads((HOSTILE / "expected.toml").read_text(encoding="utf-8"))

#: Derivation-stage cases: the spec validates, the derived model is refused.
DERIVED = {"path_all_fascicle", "compliant_tendon_longer_than_path", "rigid_tendon_longer_than_path",
           "tiny_junction_mass_ok_but_huge_kT_overflow"}


def test_the_corpus_is_large_and_complete():
    files = {path.stem for path in HOSTILE.glob("*.toml")} - {"expected"}
    assert len(EXPECTED) >= 60
    assert files == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_hostile_spec_is_one_clear_error(name):
    path = HOSTILE / f"{name}.toml"
    with pytest.raises(NmsgenError) as caught:
        load(path)
    message = str(caught.value)
    assert EXPECTED[name] in message
    assert message.startswith(f"{path}: ")
    assert "\n" not in message and "\r" not in message and "\x1b" not in message
    assert len(message) < 1000
    if name not in DERIVED:
        assert isinstance(caught.value, SpecError)


def run_cli(*arguments: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """The installed ``nmsgen`` command (beside this Python), as a user runs it."""
    script = Path(sys.executable).parent / "nmsgen"
    command = [str(script)] if script.exists() else [sys.executable, "-m", "nmsgen.cli"]
    return subprocess.run([*command, *arguments], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("name", ["invalid_utf8", "arrays_20000_deep", "integer_400_digits", "newline_in_name",
                                  "path_without_tendon"])
def test_the_command_prints_one_line_and_exits_2(name):
    result = run_cli("derive", str(HOSTILE / f"{name}.toml"))
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("nmsgen: error: ")
    assert EXPECTED[name] in lines[0]
    assert "Traceback" not in result.stderr


def test_a_fake_line_cannot_be_printed():
    # A key with a newline tries to make the error print an "nmsgen: ok" line of its own.
    result = run_cli("derive", str(HOSTILE / "newline_in_key.toml"))
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1
    assert "\\nnmsgen: ok" in result.stderr


def test_a_50_mb_file_is_refused_without_reading_it_all(tmp_path):
    path = tmp_path / "huge.toml"
    with path.open("w", encoding="utf-8") as handle:
        handle.write('[model]\nname = "huge"\n')
        line = "# " + "x" * 1021 + "\n"
        for _ in range(50 * 1024):
            handle.write(line)
    assert path.stat().st_size > 50 * 2**20
    with pytest.raises(SpecError, match="larger than 10 MB"):
        load(path)


def chain(count: int, star: bool) -> str:
    """A spec of ``count`` moving segments, each hinged to the previous one (or all to the base)."""
    parts = ['[model]\nname = "many"\n\n[[segments]]\nname = "base"\nlength = 0.1\nfixed = true\n']
    for k in range(count):
        parent = "base" if star or k == 0 else f"s{k - 1}"
        parts.append(f'[[segments]]\nname = "s{k}"\nlength = 0.1\nmass = 1.0\nwidth = 0.01\n\n'
                     f'[[joints]]\nname = "j{k}"\nparent = "{parent}"\nchild = "s{k}"\n')
    return "\n".join(parts)


@pytest.mark.parametrize("star", [False, True], ids=["chain", "star"])
def test_a_10000_segment_model_fails_fast(tmp_path, star):
    path = tmp_path / "many.toml"
    path.write_text(chain(10_000, star), encoding="utf-8")
    result = run_cli("generate", str(path), "-o", str(tmp_path / "out"), timeout=120.0)  # hung for minutes before
    assert result.returncode == 2
    assert "at most 200 segments are allowed, got 10001" in result.stderr
    assert not (tmp_path / "out").exists()


def test_the_segment_limit_admits_200_segments():
    from nmsgen import parse_spec

    assert len(parse_spec(chain(199, star=False), "many.toml").segments) == 200
    with pytest.raises(SpecError, match="at most 200 segments"):
        parse_spec(chain(200, star=False), "many.toml")
