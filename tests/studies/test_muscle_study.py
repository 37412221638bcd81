"""Examples B1-B3 on the bundled ergometer: the chapter's claims, with the measures of the study."""
from __future__ import annotations

import numpy as np
import pytest

from nmsgen.cli import main
from nmsgen.studies import muscle


@pytest.fixture(scope="module")
def results():
    return muscle.run()


def test_b1_fascicles_shorten_while_the_whole_muscle_lengthens(results):
    b1 = results.stretch
    active = b1.time > muscle.ACTIVATION_ON
    assert np.all(np.diff(b1.path_length) > 0)                  # the unit is stretched throughout
    assert b1.most_negative_velocity < -0.01                    # ... and yet the fascicle shortens
    assert b1.shortening > 0.01
    assert np.any(b1.fascicle_velocity[active] < -0.01)


def test_b1_lumping_the_series_elasticity_mispredicts_force(results):
    b1 = results.stretch
    assert b1.force_error > 0.10


def test_b2_congruent_only_with_the_compression_element_accounted_for(results):
    fv = results.force_velocity
    assert fv.accounted_spread < muscle.CONGRUENT < muscle.INCONGRUENT < fv.naive_spread
    # The excluded (clipped) velocities are those where 0.67 L0 can no longer pull.
    assert -2.0 < fv.velocities.min() < -0.5


def test_b3_lengthening_halves_depend_on_length(results):
    fv = results.force_velocity
    assert fv.shortening_spread < muscle.CONGRUENT
    assert fv.lengthening_spread > muscle.INCONGRUENT


def test_curves_have_the_published_landmarks(results):
    curves = results.curves
    assert curves.lengths[np.argmax(curves.active)] == pytest.approx(1.0, abs=0.01)
    assert np.all(curves.active_with_compression <= curves.active + 1e-12)
    assert np.interp(1.0, curves.tendon_lengths, curves.tendon_force) == pytest.approx(1.0, abs=2e-3)


def test_reproduce_muscle_writes_the_report_and_figures(tmp_path, capsys):
    assert main(["reproduce", "muscle", "-o", str(tmp_path)]) == 0
    report = (tmp_path / "muscle.md").read_text()
    assert report.count("**reproduced**") == 4 and "not reproduced" not in report
    for stem in ("muscle_curves", "muscle_b1_stretch", "muscle_b2_force_velocity", "muscle_b3_force_velocity"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 10_000
        assert (tmp_path / f"{stem}.svg").is_file()
