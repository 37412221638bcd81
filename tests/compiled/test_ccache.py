"""The C library cache (nmsgen.ccode): concurrent builds, trust, links and the machine key.

Libraries are loaded in child processes where a test plants a bad file under an entry's name:
a process can ``dlopen`` a path only once (a second load returns the first mapping) and loading
a truncated library crashes the process with SIGBUS.
"""
from __future__ import annotations

import hashlib
import math
import os
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import casadi as ca
import pytest

from nmsgen import ccode
from nmsgen.errors import CacheError

NOBODY = 65534
X = 0.5  # where the tiny function is evaluated

# A child process: build (or load) the library of a tiny function and print its value at X.
# "sine" is 2 sin(x), the model's function; "triple" (3 x) is a foreign library with the same
# symbol. With a barrier directory, the children wait for each other and then start staggered.
JOB = textwrap.dedent("""
    import os, sys, time
    import casadi as ca
    from nmsgen.ccode import build_library

    cache, flavour, barrier, index, count = sys.argv[1:6]
    x = ca.SX.sym("x")
    tiny = ca.Function("tiny", [x], [2 * ca.sin(x) if flavour == "sine" else 3 * x])
    if barrier != "-":
        open(os.path.join(barrier, index), "w").close()
        while len(os.listdir(barrier)) < int(count):
            time.sleep(0.01)
        time.sleep(0.1 * int(index))
    print(float(build_library({"tiny": tiny}, "nmsgen_tiny", cache)["tiny"](%r)))
""" % X)

# The real compiler, which fails if the file it compiles is written while it compiles (the
# pause widens the window, as a big model's compile time does).
CHECKING_COMPILER = textwrap.dedent("""\
    #!/bin/sh
    source=""
    for argument in "$@"; do case "$argument" in *.c) source="$argument";; esac; done
    [ -z "$source" ] && exec cc "$@"
    before=$(stat -c '%i %s %y' "$source")
    sleep 0.3
    cc "$@" || exit $?
    after=$(stat -c '%i %s %y' "$source")
    [ "$before" = "$after" ] || { echo "$source was rewritten during compilation" >&2; exit 1; }
""")


def _job(tmp_path: Path, cache: Path, flavour: str = "sine", barrier: str = "-", index: int = 0,
         count: int = 1, env: dict | None = None) -> subprocess.Popen:
    script = tmp_path / "job.py"
    if not script.exists():
        script.write_text(JOB)
    return subprocess.Popen([sys.executable, str(script), str(cache), flavour, barrier, str(index), str(count)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **(env or {})})


def _run(tmp_path: Path, cache: Path, flavour: str = "sine", **options) -> subprocess.CompletedProcess:
    process = _job(tmp_path, cache, flavour, **options)
    stdout, stderr = process.communicate(timeout=120)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def _tiny(flavour: str = "sine") -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("tiny", [x], [2 * ca.sin(x) if flavour == "sine" else 3 * x])


def _build(cache: Path, flavour: str = "sine") -> float:
    return float(ccode.build_library({"tiny": _tiny(flavour)}, "nmsgen_tiny", cache)["tiny"](X))


def _entry(cache: Path, suffix: str) -> Path:
    (path,) = cache.glob(f"nmsgen_tiny_*{suffix}")
    return path


def test_concurrent_cold_builds_never_fail(tmp_path):
    compiler = tmp_path / "checking-cc"
    compiler.write_text(CHECKING_COMPILER)
    compiler.chmod(0o755)
    for round_ in range(3):
        cache, barrier = tmp_path / f"cache{round_}", tmp_path / f"barrier{round_}"
        barrier.mkdir()
        jobs = [_job(tmp_path, cache, barrier=str(barrier), index=i, count=4, env={"CC": str(compiler)})
                for i in range(4)]
        results = [(job.communicate(timeout=120), job.returncode) for job in jobs]
        for (stdout, stderr), code in results:
            assert code == 0, stderr[-3000:]
            assert float(stdout) == pytest.approx(2 * math.sin(X), rel=1e-15)
        names = sorted(path.name.split("_")[-1].split(".", 1)[1] for path in cache.iterdir())
        assert names == ["c", "lock", "so", "so.sha256"]  # one entry, no temporary leftovers


def test_a_truncated_library_is_rebuilt_not_loaded(tmp_path):
    cache = tmp_path / "cache"
    assert _run(tmp_path, cache).returncode == 0
    library = _entry(cache, ".so")
    os.truncate(library, library.stat().st_size // 2)
    result = _run(tmp_path, cache)
    assert result.returncode == 0, result.stderr[-3000:]
    assert float(result.stdout) == pytest.approx(2 * math.sin(X), rel=1e-15)
    assert "does not match its recorded SHA-256" in result.stderr and "rebuilding it" in result.stderr
    recorded = _entry(cache, ".so.sha256").read_text().split()[0]
    assert recorded == hashlib.sha256(library.read_bytes()).hexdigest()


def test_a_foreign_library_under_the_expected_name_is_rebuilt_not_loaded(tmp_path):
    cache, elsewhere = tmp_path / "cache", tmp_path / "elsewhere"
    assert _run(tmp_path, cache).returncode == 0
    assert float(_run(tmp_path, elsewhere, "triple").stdout) == pytest.approx(3 * X)
    shutil.copyfile(_entry(elsewhere, ".so"), _entry(cache, ".so"))  # same symbol, other code
    result = _run(tmp_path, cache)
    assert result.returncode == 0, result.stderr[-3000:]
    assert float(result.stdout) == pytest.approx(2 * math.sin(X), rel=1e-15)
    assert "rebuilding it" in result.stderr


def test_a_new_cache_directory_is_private(tmp_path):
    cache = tmp_path / "new" / "cache"
    assert _build(cache) == pytest.approx(2 * math.sin(X), rel=1e-15)
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700


@pytest.mark.parametrize("damage, message", [
    (lambda path: os.chown(path, NOBODY, -1), f"owned by uid {NOBODY}"),
    (lambda path: os.chmod(path, 0o777), "writable by group or others"),
    (lambda path: os.chmod(path, 0o720), "writable by group or others"),
])
def test_an_untrusted_cache_directory_is_refused(tmp_path, damage, message):
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    damage(cache)
    with pytest.raises(CacheError, match=message) as error:
        _build(cache)
    assert str(cache) in str(error.value)
    assert not any(cache.iterdir())  # nothing written into it


@pytest.mark.parametrize("damage, message", [
    (lambda path: os.chown(path, NOBODY, -1), f"owned by uid {NOBODY}"),
    (lambda path: os.chmod(path, 0o766), "writable by group or others"),
])
def test_an_untrusted_cached_library_is_refused(tmp_path, damage, message):
    cache = tmp_path / "cache"
    _build(cache)
    library = _entry(cache, ".so")
    damage(library)
    with pytest.raises(CacheError, match=message) as error:
        _build(cache)
    assert str(library) in str(error.value)


def test_a_link_at_the_source_path_is_replaced_and_its_target_untouched(tmp_path):
    cache, victim = tmp_path / "cache", tmp_path / "victim.txt"
    victim.write_text("precious\n")
    _build(cache)
    source = _entry(cache, ".c")
    for path in cache.iterdir():  # forget the entry: the next call builds it again
        path.unlink()
    source.symlink_to(victim)
    assert _build(cache) == pytest.approx(2 * math.sin(X), rel=1e-15)
    assert victim.read_text() == "precious\n"
    assert not source.is_symlink() and "tiny" in source.read_text()


@pytest.mark.parametrize("suffix", [".so", ".so.sha256", ".lock"])
def test_a_link_at_an_entry_path_is_refused_and_its_target_untouched(tmp_path, suffix):
    cache, victim = tmp_path / "cache", tmp_path / "victim"
    _build(cache)
    path = _entry(cache, suffix)
    shutil.copyfile(path, victim)  # a faithful copy: following the link would even "work"
    content = victim.read_bytes()
    path.unlink()
    path.symlink_to(victim)
    with pytest.raises(CacheError, match="symbolic link") as error:
        _build(cache)
    assert str(path) in str(error.value)
    assert victim.read_bytes() == content and path.is_symlink()


def test_a_cache_path_that_cannot_be_a_directory_is_a_clear_error(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(CacheError, match="cannot create the C cache directory"):
        _build(blocker / "cache")
    with pytest.raises(CacheError, match="not a directory"):
        _build(blocker)


def test_an_unwritable_cache_directory_is_a_clear_error(tmp_path):
    """Root may write into any ordinary directory, but not into /sys (owned by root, 0555)."""
    if os.geteuid() == 0:
        cache = Path("/sys")
    else:
        cache = tmp_path / "cache"
        cache.mkdir(mode=0o500)
    with pytest.raises(CacheError, match="set NMSGEN_CACHE to a writable directory") as error:
        _build(cache)
    assert str(cache) in str(error.value)


def test_the_key_changes_with_the_machine(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    for cpu in ("cpu A", "cpu B"):
        monkeypatch.setattr(ccode, "machine_identity", lambda compiler, cpu=cpu: cpu)
        assert _build(cache) == pytest.approx(2 * math.sin(X), rel=1e-15)
    assert len(list(cache.glob("*.so"))) == 2


@pytest.mark.skipif(not Path("/proc/cpuinfo").exists(), reason="no /proc/cpuinfo")
def test_the_machine_identity_names_the_cpu_model_and_flags():
    lines = [line.split(":", 1) for line in Path("/proc/cpuinfo").read_text().splitlines() if ":" in line]
    wanted = [value.strip() for key, value in lines if key.strip() in ("model name", "flags", "Features")]
    identity = ccode.machine_identity(ccode.find_compiler())
    assert wanted and all(value in identity for value in wanted)
    assert ca.__version__ in identity
