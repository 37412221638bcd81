"""Example A2: moment arms about three ankle axes, against finite differences of the path length."""
from __future__ import annotations

import numpy as np
import pytest

from nmsgen.analyses.moment_arms import sweep
from nmsgen.cli import main
from nmsgen.errors import ModelError
from nmsgen.models import bundled_spec
from nmsgen.studies import moment_arms

from conftest import compiled_bundled


@pytest.fixture(scope="module")
def ankle():
    return compiled_bundled("ankle_3axis")


def test_three_axis_moment_arms_equal_minus_the_path_length_gradient(ankle):
    rng = np.random.default_rng(8)
    for _ in range(4):
        x = np.array(ankle.initial_state)
        x[:3] += rng.uniform(-0.4, 0.4, 3)
        for muscle in ankle.muscles:
            out = ankle.muscle(muscle, x)
            for index, coordinate in enumerate(ankle.coordinates):
                h = 1e-6
                plus, minus = x.copy(), x.copy()
                plus[index] += h
                minus[index] -= h
                gradient = (ankle.muscle(muscle, plus)["path_length"] - ankle.muscle(muscle, minus)["path_length"]) / (2 * h)
                assert out[f"moment_arm.{coordinate}"] == pytest.approx(-gradient, abs=1e-9)


def test_a_flexor_extensor_with_a_larger_abduction_moment_arm(ankle):
    result = sweep(ankle, "peroneus_brevis", "flexion")
    assert np.all(np.abs(result.moment_arms["adduction"]) > np.abs(result.moment_arms["flexion"]))
    assert result.moment_arms["flexion"].min() < 0 < result.moment_arms["flexion"].max()  # changes with angle


def test_an_abductor_whose_moment_arm_vanishes_as_the_joint_abducts(ankle):
    result = sweep(ankle, "abductor", "adduction", 71)
    arms = result.moment_arms["adduction"]
    neutral = int(np.argmin(np.abs(result.angles)))
    assert arms[neutral] < -0.01                              # an abductor (negative = towards abduction)
    towards_abduction = arms[:neutral + 1][::-1]
    zero = np.nonzero(towards_abduction > 0)[0][0]            # crosses zero inside the range of motion
    assert np.all(np.diff(np.abs(towards_abduction[:zero])) < 0)


def test_reproduce_moment_arms_and_the_sweep_command(tmp_path, capsys):
    report = moment_arms.write(moment_arms.run(), tmp_path).read_text()
    assert report.count("**reproduced**") == 2
    assert (tmp_path / "moment_arms_fig_10_3_peroneus_brevis.png").stat().st_size > 10_000
    spec = str(bundled_spec("ankle_3axis"))
    assert main(["moment-arms", spec, "--muscle", "soleus", "--joint", "flexion", "--points", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 + 5 and "about flexion" in lines[1]
    assert main(["moment-arms", spec, "--muscle", "gastrocnemius", "--joint", "flexion"]) == 2
    assert "no muscle 'gastrocnemius'" in capsys.readouterr().err


def test_sweep_rejects_an_unknown_coordinate(ankle):
    with pytest.raises(ModelError, match="no joint coordinate 'knee'"):
        sweep(ankle, "soleus", "knee")
