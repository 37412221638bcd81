"""Sweeps on a Dask LocalCluster: exact equality with simulate_batch, the Zarr store, resuming."""
from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from nmsgen.errors import SimulationError
from nmsgen.simulate import simulate_batch
from nmsgen.sweeps import Sweep, grid_table, parse_grid, run_sweep, sample_table
from nmsgen.sweeps.engine import parameter_vectors, sweep_model
from nmsgen.sweeps.store import MANIFEST, open_store
from nmsgen.sweeps.table import SweepError

zarr = pytest.importorskip("zarr")

PENDULUM = Path(__file__).resolve().parents[1] / "specs" / "sweep_pendulum.toml"
TEXT = PENDULUM.read_text(encoding="utf-8")
INPUTS = {"shoulder.torque": [(0.0, 2.0), (0.05, 0.0)], "elbow.torque": -0.5}


def pendulum_sweep(chunk_size: int = 4, **changes) -> Sweep:
    table = grid_table([parse_grid("upper.mass=0.5:1.5:5"), parse_grid("lower.length=0.3:0.5:3")])
    settings = dict(spec_text=TEXT, spec_file=str(PENDULUM), table=table, duration=0.3, output_step=0.05,
                    inputs=INPUTS, chunk_size=chunk_size, rtol=1e-9, atol=1e-9)
    settings.update(changes)
    return Sweep(**settings)


def reference(sweep: Sweep) -> np.ndarray:
    """The same runs as one simulate_batch call in this process (defaults: 2 threads)."""
    model = sweep_model(sweep)
    return simulate_batch(model, sweep.duration, sweep.output_step, None, [dict(sweep.inputs)],
                          list(parameter_vectors(model, sweep)), sweep.method, sweep.rtol, sweep.atol,
                          sweep.step).states


def stored(directory: Path) -> np.ndarray:
    return zarr.open_group(str(directory / "results.zarr"), mode="r")["measure"][:]


@pytest.mark.parametrize("chunk_size, method", [(4, "cvodes"), (15, "cvodes"), (6, "rk4")])
def test_results_equal_simulate_batch_bit_for_bit(dask_client, tmp_path, chunk_size, method):
    sweep = pendulum_sweep(chunk_size, method=method, step=1e-3)
    result = run_sweep(sweep, tmp_path, client=dask_client, progress=False)
    assert (result.runs, result.chunks_run, result.chunks_skipped) == (15, math.ceil(15 / chunk_size), 0)
    assert np.array_equal(stored(tmp_path), reference(sweep))


def test_the_store_holds_the_table_the_digest_and_a_manifest(dask_client, tmp_path):
    sweep = pendulum_sweep()
    run_sweep(sweep, tmp_path, client=dask_client, progress=False)
    group = zarr.open_group(str(tmp_path / "results.zarr"), mode="r")
    digest = hashlib.sha256(TEXT.encode("utf-8")).hexdigest()
    assert group.attrs["spec_digest"] == digest
    assert group.attrs["parameter_names"] == ["upper.mass", "lower.length"]
    assert group.attrs["runs"] == 15 and group.attrs["settings"]["chunk_size"] == 4
    expected = [[m, l] for m in (0.5, 0.75, 1.0, 1.25, 1.5) for l in (0.3, 0.4, 0.5)]
    np.testing.assert_allclose(group["parameters"][:], expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(group["time"][:], np.arange(7) * 0.05, rtol=0, atol=1e-15)
    assert group["measure"].shape == (15, 7, 4) and group["measure"].chunks == (4, 7, 4)
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    assert manifest["spec_digest"] == digest and manifest["chunks"] == 4
    assert manifest["state_names"] == ["shoulder.angle", "elbow.angle", "shoulder.speed", "elbow.speed"]
    assert sorted(p.name for p in (tmp_path / "completed").iterdir()) == [
        "000000000-000000004.done", "000000004-000000008.done", "000000008-000000012.done",
        "000000012-000000015.done"]


def test_a_rerun_skips_completed_chunks_and_redoes_unmarked_ones(dask_client, tmp_path):
    sweep = pendulum_sweep()
    model = sweep_model(sweep)
    store = open_store(tmp_path, sweep, model)
    # A killed run: chunks 0 and 2 completed (marked; their values stand out), chunk 1 written
    # but killed before its marker, chunk 3 never started.
    store.write(0, 4, np.full((4, 7, 4), 123.0))
    store.write(8, 12, np.full((4, 7, 4), 456.0))
    store.array[4:8] = np.full((4, 7, 4), -1.0)
    result = run_sweep(sweep, tmp_path, client=dask_client, progress=False)
    assert (result.chunks_run, result.chunks_skipped) == (2, 2)
    values, expected = stored(tmp_path), reference(sweep)
    assert np.all(values[0:4] == 123.0) and np.all(values[8:12] == 456.0)   # skipped, not recomputed
    assert np.array_equal(values[4:8], expected[4:8]) and np.array_equal(values[12:], expected[12:])
    again = run_sweep(sweep, tmp_path, client=dask_client, progress=False)
    assert (again.chunks_run, again.chunks_skipped, again.workers) == (0, 4, 0)


def test_another_spec_table_or_settings_is_refused_without_force(dask_client, tmp_path):
    sweep = pendulum_sweep()
    run_sweep(sweep, tmp_path, client=dask_client, progress=False)
    other_table = pendulum_sweep(table=grid_table([parse_grid("upper.mass=0.5:1.5:4")]))
    with pytest.raises(SweepError, match=f"^-o {tmp_path}: holds a sweep with another parameter table "
                                         r"\(spec digest [0-9a-f]{12}\); use --force"):
        run_sweep(other_table, tmp_path, client=dask_client, progress=False)
    with pytest.raises(SweepError, match="holds a sweep with another spec"):
        run_sweep(pendulum_sweep(spec_text=TEXT.replace("mass = 0.8", "mass = 0.9")), tmp_path, client=dask_client)
    with pytest.raises(SweepError, match="holds a sweep with another settings"):
        run_sweep(pendulum_sweep(duration=0.2), tmp_path, client=dask_client)
    result = run_sweep(other_table, tmp_path, client=dask_client, progress=False, force=True)
    assert (result.runs, result.chunks_skipped) == (4, 0)
    assert np.array_equal(stored(tmp_path), reference(other_table))


def test_a_directory_with_other_files_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(SweepError, match="exists, is not empty and holds no sweep"):
        run_sweep(pendulum_sweep(), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_directory_that_refuses_files_is_one_sweep_error():
    """/proc passes os.access for root but refuses new files: a SweepError naming -o, not an OSError."""
    if not Path("/proc/self").is_dir():
        pytest.skip("no /proc")
    sweep = pendulum_sweep()
    with pytest.raises(SweepError, match="-o /proc/sweep: cannot write"):
        open_store("/proc/sweep", sweep, sweep_model(sweep))


def test_excursion_is_the_tip_distance_from_forward_kinematics(dask_client, tmp_path):
    states_sweep = pendulum_sweep()
    run_sweep(states_sweep, tmp_path / "states", client=dask_client, progress=False)
    run_sweep(pendulum_sweep(measure="excursion", argument="tip"), tmp_path / "tip", client=dask_client,
              progress=False)
    states = stored(tmp_path / "states")
    lengths = states_sweep.table.values[:, 1]

    def tip(q1, q2):  # the base's distal end at (0.1, 0); links of 0.5 m and the varied lower length
        return np.stack([0.1 + 0.5 * np.cos(q1) + lengths * np.cos(q1 + q2),
                         0.5 * np.sin(q1) + lengths * np.sin(q1 + q2)], axis=1)

    expected = np.linalg.norm(tip(states[:, -1, 0], states[:, -1, 1]) - tip(states[:, 0, 0], states[:, 0, 1]), axis=1)
    np.testing.assert_allclose(stored(tmp_path / "tip"), expected, rtol=1e-12, atol=1e-14)


def test_workers_build_each_model_once_and_cache_it_by_digest(dask_client, tmp_path):
    sweep = pendulum_sweep(chunk_size=3)
    run_sweep(sweep, tmp_path, client=dask_client, progress=False)

    def cached():
        from nmsgen.sweeps import engine

        return sorted(engine._MODELS)

    assert any(sweep.digest in digest for digest in dask_client.run(cached).values())


def test_a_failing_run_is_one_error_from_the_worker(dask_client, tmp_path):
    # RK4 with 50 ms steps under a 1e9 N m torque: the states overflow to non-finite values.
    sweep = pendulum_sweep(inputs={"shoulder.torque": 1e9}, method="rk4", step=0.05, output_step=0.1)
    with pytest.raises(SimulationError, match="non-finite states"):
        run_sweep(sweep, tmp_path, client=dask_client, progress=False)


def test_samples_sweep_and_progress_on_stderr(dask_client, tmp_path, capsys):
    table = sample_table(7, [("upper.mass", "uniform", 0.5, 1.5)], seed=3)
    sweep = pendulum_sweep(chunk_size=2, table=table)
    run_sweep(sweep, tmp_path, client=dask_client)
    assert np.array_equal(stored(tmp_path), reference(sweep))
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[0] == "sweep: 0/4 chunks done" and lines[-1] == "sweep: 4/4 chunks done"
