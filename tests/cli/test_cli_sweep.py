"""`nmsgen sweep` from the command line: a run on an existing cluster (--scheduler), a resumed
rerun, and every misuse refused in one line (exit 2) before any work."""
from __future__ import annotations

import builtins
from pathlib import Path

import numpy as np
import pytest

from nmsgen.cli import main

PENDULUM = str(Path(__file__).resolve().parents[1] / "specs" / "sweep_pendulum.toml")
BASE = ["sweep", PENDULUM, "--duration", "0.2", "--output-step", "0.1"]


def test_sweep_on_an_existing_cluster_then_resumed(dask_client, tmp_path, capsys):
    zarr = pytest.importorskip("zarr")
    arguments = BASE + ["--grid", "upper.mass=1:2:3", "--grid", "lower.length=0.3:0.5:2", "--measure",
                        "excursion:tip", "--input", "shoulder.torque=0:1,0.05:0", "--chunk-size", "4",
                        "--scheduler", dask_client.scheduler.address, "-o", str(tmp_path)]
    assert main(arguments) == 0
    captured = capsys.readouterr()
    assert f"wrote {tmp_path / 'results.zarr'}: 6 runs, 2 chunks computed on 2 workers, 0 already complete" \
        in captured.out
    assert "sweep: 2/2 chunks done" in captured.err
    group = zarr.open_group(str(tmp_path / "results.zarr"), mode="r")
    assert group["measure"].shape == (6,) and np.all(group["measure"][:] > 0)
    assert group.attrs["settings"]["inputs"] == {"shoulder.torque": [[0.0, 1.0], [0.05, 0.0]]}
    assert main(arguments) == 0
    assert "6 runs, 0 chunks computed, 2 already complete" in capsys.readouterr().out


@pytest.mark.parametrize("extra, message", [
    ([], "give --grid NAME=START:STOP:COUNT or --samples N with --distribution"),
    (["--grid", "upper.mass=1:2:3", "--samples", "3"], "give either --grid or --samples"),
    (["--distribution", "upper.mass=uniform:1:2"], "--distribution needs --samples N"),
    (["--samples", "3"], "--samples needs at least one --distribution"),
    (["--samples", "0", "--distribution", "upper.mass=uniform:1:2"], "--samples 0: must be between 1"),
    (["--samples", "3", "--distribution", "upper.mass=beta:1:2"], "unknown distribution 'beta'"),
    (["--grid", "upper.mass=1:2"], "--grid upper.mass=1:2: expected NAME=START:STOP:COUNT"),
    (["--grid", "upper.mass=1:2:3", "--grid", "upper.mass=1:2:3"], "--grid upper.mass: given twice"),
    (["--grid", "upper.mas=1:2:3"], "has no parameter 'upper.mas' (did you mean 'upper.mass'"),
    (["--grid", "upper.mass=0:2:3"], "--grid upper.mass=0: mass must be positive, got 0"),
    (["--samples", "40", "--distribution", "upper.mass=normal:0.1:1"], "(run "),
    (["--grid", "upper.mass=1:2:3", "--chunk-size", "0"], "--chunk-size 0: must be at least 1"),
    (["--grid", "upper.mass=1:2:3", "--workers", "0"], "--workers 0: must be at least 1"),
    (["--grid", "upper.mass=1:2:3", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
     "--workers: sizes a local cluster"),
    (["--grid", "upper.mass=1:2:3", "--measure", "speed"], "--measure speed: unknown measure; choose states"),
    (["--grid", "upper.mass=1:2:3", "--measure", "excursion:hand"], "has no point 'hand'; points: tip"),
    (["--grid", "upper.mass=1:2:3", "--measure", "excursion"], "--measure excursion: name the point, excursion:POINT; "
                                                             "points: tip"),
    (["--grid", "upper.mass=1:2:3", "--measure", "states:tip"], "--measure states: takes no argument"),
    (["--grid", "upper.mass=1:2:3", "--input", "shoulder.torq=1"], "has no input 'shoulder.torq' (did you mean"),
    (["--grid", "upper.mass=1:2:3", "--input", "shoulder.torque=nan"], "is not a finite number"),
    (["--grid", "upper.mass=1:2:3", "--rtol", "1e-20"], "--rtol 1e-20: must lie in"),
    (["--grid", "upper.mass=1:2:3", "--method", "rk4", "--step", "1e-12"], "RK4 steps"),
    (["--grid", "upper.mass=1:2:3", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler tcp://127.0.0.1:1: cannot connect"),
])
def test_misuse_is_one_line_before_any_work(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.setattr("nmsgen.sweeps.engine.CONNECT_TIMEOUT", 1.0)
    output = tmp_path / "sweep"
    assert main(BASE + extra + ["-o", str(output)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("nmsgen: error: ") and error.count("\n") == 1, error
    assert message in error, error
    assert not output.exists()


def test_bad_spec_and_missing_duration(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text("[model]\nname = 'x'\n[[segments]]\nname = 'a'\nlenght = 1\n")
    assert main(["sweep", str(spec), "--grid", "a.mass=1:2:2", "--duration", "1", "--output-step", "0.1",
                 "-o", str(tmp_path / "o")]) == 2
    assert f"nmsgen: error: {spec}" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", PENDULUM, "--grid", "upper.mass=1:2:2", "-o", str(tmp_path / "o")])
    assert exit_.value.code == 2


def test_without_the_extra_the_error_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    real_import = builtins.__import__

    def no_zarr(name, *args, **kwargs):
        if name == "zarr":
            raise ImportError("No module named 'zarr'", name="zarr")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_zarr)
    assert main(BASE + ["--grid", "upper.mass=1:2:3", "-o", str(tmp_path / "o")]) == 2
    error = capsys.readouterr().err
    assert "sweeps need the optional extra 'sweep' (zarr is missing): pip install 'nmsgen[sweep]'" in error
