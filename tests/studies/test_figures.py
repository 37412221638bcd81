"""The study figures show what they are for: comparable scales, labelled axes with units, one
quantity per axis, legends off the data, nothing cut off. Checked on the matplotlib objects
the figure functions return, not on pixels."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import same_color
from matplotlib.container import BarContainer

from nmsgen.analyses.induced import induced_accelerations
from nmsgen.analyses.moment_arms import sweep
from nmsgen.studies import muscle, preflex, preflex_output
from nmsgen.studies.induced_figure import induced_figure
from nmsgen.studies.moment_arms import sweep_figure
from nmsgen.studies.zajac_gordon import posture_figure, soleus_results

from conftest import compiled_bundled

#: Inches every drawn artist keeps from the canvas edge (the old B3 label touched it at 0.023).
EDGE = 0.05
UNIT = re.compile(r"\((?:[^()]*\b)?(m|mm|N|ms|s|deg|L0|L0/s|L0T|F0|rad/s²)(?:[^()]*)\)")


@pytest.fixture(scope="module")
def study():
    return preflex.run().variants


@pytest.fixture(scope="module")
def muscle_results():
    results = muscle.run()
    return results.curves, results.stretch, results.force_velocity


def _rendered(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _axes_with_data(fig):
    return [a for a in fig.axes if a.lines or a.patches or a.collections]


#: Fig. 10.14's colours, as its legend states them.
ELLIPSE_COLOURS = {"stiffness": "tab:purple", "viscosity": "tab:orange"}


def _lines(axis, kind):
    return [line for line in axis.lines if same_color(line.get_color(), ELLIPSE_COLOURS[kind])]


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _all_figures(study, muscle_results):
    curves, b1, fv = muscle_results
    three = compiled_bundled("zajac_gordon_3seg")
    ankle = compiled_bundled("ankle_3axis")
    arm = compiled_bundled("preflex_arm")
    return {
        "10.13A": preflex_output.hand_paths_figure(study),
        "10.13B": preflex_output.stick_figure(study),
        "10.14": preflex_output.ellipses_figure(study),
        "operating points": preflex_output.operating_points_figure(study),
        "muscle curves": muscle.curves_figure(curves),
        "B1": muscle.b1_figure(b1),
        "B2": muscle.b2_figure(fv),
        "B3": muscle.b3_figure(fv),
        "Zajac-Gordon": posture_figure(three, soleus_results(compiled_bundled("zajac_gordon_2seg"), three)),
        "moment arms": sweep_figure(sweep(ankle, "abductor", "adduction", 15), "abductor"),
        "induced": induced_figure(induced_accelerations(arm, arm.initial_state), "preflex arm"),
    }


def test_every_figure_labels_its_axes_with_units_and_keeps_its_text_on_the_canvas(study, muscle_results):
    problems = []
    for name, fig in _all_figures(study, muscle_results).items():
        tight = fig.get_tightbbox(_rendered(fig))   # every drawn artist, in inches
        width, height = fig.get_size_inches()
        margin = min(tight.x0, tight.y0, width - tight.x1, height - tight.y1)
        if margin < EDGE:
            problems.append(f"{name}: drawn text or data {margin:.3f} in from the canvas edge (at least {EDGE})")
        for axis in _axes_with_data(fig):  # inner panels of a shared grid may leave a label to the outer ones
            if axis.get_xlabel() and not (UNIT.search(axis.get_xlabel()) or axis.get_xlabel() == "joint coordinate"):
                problems.append(f"{name}: x label '{axis.get_xlabel()}' has no unit")
            if axis.get_ylabel() and not (UNIT.search(axis.get_ylabel()) or "isometric force" in axis.get_ylabel()):
                problems.append(f"{name}: y label '{axis.get_ylabel()}' has no unit")
    assert problems == []


def test_fig_10_14_stiffness_ellipses_are_drawn_large_enough_to_compare_on_a_stated_second_scale(study):
    fig = preflex_output.ellipses_figure(study)
    _rendered(fig)
    panels = [a for a in fig.axes if _lines(a, "stiffness") or _lines(a, "viscosity")]
    extents = [np.hypot(*line.get_data()).max() / ((a.get_xlim()[1] - a.get_xlim()[0]) / 2)
               for a in panels for line in _lines(a, "stiffness")]
    assert max(extents, default=0.0) > 0.3   # at 1:10 alone the largest was 4 % of the axes' half-width
    legend = " ".join(t.get_text() for legend in fig.legends for t in legend.get_texts())
    stated = re.search(r"magnified ×(\d+(?:\.\d+)?)", legend)
    assert stated, "the legend must say how much the stiffness ellipses are magnified"
    magnification = float(stated.group(1))
    assert magnification > 1
    assert f"×{magnification:g}" in fig.get_suptitle()
    assert len(panels) == len(preflex.SETS) * len(preflex.PATTERNS)
    for i, s in enumerate(preflex.SETS):
        for j, p in enumerate(preflex.PATTERNS):
            axis = panels[i * len(preflex.PATTERNS) + j]
            data = study[s].impedance[p]
            stiffness, viscosity = _lines(axis, "stiffness"), _lines(axis, "viscosity")
            assert len(stiffness) == data["stiffness_ellipse"].stable and len(viscosity) == data["viscosity_ellipse"].stable
            for lines, key, drawn_scale in ((stiffness, "stiffness_ellipse", 0.01 * magnification),
                                             (viscosity, "viscosity_ellipse", 0.10)):
                for line in lines:  # semi-major axis drawn = force of 1 cm (× the stated factor) or 10 cm/s
                    radius = np.hypot(*line.get_data()).max()
                    assert radius == pytest.approx(data[key].axes[0] * drawn_scale, rel=1e-6)
    # The second scale reads the stiffness's own newtons: parent limits / magnification.
    seconds = [(parent, child) for parent in panels for child in parent.child_axes]
    assert seconds
    for parent, child in seconds:
        label = child.get_xlabel() or child.get_ylabel()
        if child.get_xlabel():
            assert np.allclose(np.array(child.get_xlim()) * magnification, parent.get_xlim())
        if child.get_ylabel():
            assert np.allclose(np.array(child.get_ylim()) * magnification, parent.get_ylim())
        if label:
            assert "stiffness" in label and "(N)" in label


def test_fig_10_13B_stick_panels_share_one_scale_with_labelled_axes_and_one_hand_x_plot(study):
    fig = preflex_output.stick_figure(study)
    _rendered(fig)
    sticks = [a for a in fig.axes if a.get_aspect() == 1.0]
    hand_x = [a for a in fig.axes if "hand x" in a.get_ylabel()]
    assert len(sticks) == 2 * len(preflex.DIRECTIONS) and len(hand_x) == 1
    assert len({a.get_xlim() for a in sticks}) == 1 and len({a.get_ylim() for a in sticks}) == 1
    (x0, x1), (y0, y1) = sticks[0].get_xlim(), sticks[0].get_ylim()
    for axis in sticks:
        assert axis.get_xlabel() == "x (m)" and axis.get_ylabel() == "y (m)"
        for line in axis.lines:  # no arm is cut off by the common limits
            x, y = line.get_data()
            assert x0 <= np.min(x) and np.max(x) <= x1 and y0 <= np.min(y) and np.max(y) <= y1
    assert "(ms)" in hand_x[0].get_xlabel() and "(m)" in hand_x[0].get_ylabel()
    assert len(hand_x[0].lines) == 2 * len(preflex.DIRECTIONS)   # IV-A and IV-E, every gun direction


def test_operating_point_fv_curves_span_every_visited_velocity(study):
    fig = preflex_output.operating_points_figure(study)
    right = fig.axes[1]
    curves = [line for line in right.lines if line.get_linestyle() != "None"]
    points = [line for line in right.lines if line.get_linestyle() == "None"]
    assert len(curves) == 2 and points
    visited = np.concatenate([line.get_xdata() for line in points])
    for curve in curves:
        assert curve.get_xdata().min() <= visited.min() and visited.max() <= curve.get_xdata().max()


def _bar_axes(fig):
    """{bar label: the axes it is drawn in} of every labelled bar series."""
    return {c.get_label(): axis for axis in fig.axes for c in axis.containers if isinstance(c, BarContainer)}


def test_induced_figure_puts_muscles_and_absolute_sources_on_separate_axes_with_legends_off_the_data():
    model = compiled_bundled("preflex_arm")
    result = induced_accelerations(model, model.initial_state)
    fig = induced_figure(result, "preflex arm")
    renderer = _rendered(fig)
    bars = _bar_axes(fig)
    absolute = {bars[k] for k in ("gravity", "velocity products", "inputs", "total")}
    assert len(absolute) == 1
    (absolute,) = absolute
    muscle_axes = {axis for axis in fig.axes for c in axis.containers if c.get_label() in result.muscles}
    assert len(muscle_axes) == 2 and absolute not in muscle_axes
    per_newton = [a for a in muscle_axes if "per N" in a.get_ylabel()]
    at_force = [a for a in muscle_axes if "per N" not in a.get_ylabel()]
    assert len(per_newton) == 1 and len(at_force) == 1
    # Bars are the analysis' numbers, and each muscle axis is scaled to its own bars.
    for axis, values in ((per_newton[0], result.unit_muscles), (at_force[0], result.muscles)):
        for container in axis.containers:
            heights = [bar.get_height() for bar in container]
            np.testing.assert_allclose(heights, values[container.get_label()], rtol=1e-12, atol=1e-300)
        tallest = max(abs(v).max() for v in values.values())
        low, high = axis.get_ylim()
        assert tallest / (high - low) > 0.3
    gravity = next(c for c in absolute.containers if c.get_label() == "gravity")
    np.testing.assert_allclose([bar.get_height() for bar in gravity], result.gravity)
    frames = [axis.get_window_extent(renderer) for axis in fig.axes]
    for axis in fig.axes:
        legend = axis.get_legend()
        assert legend is not None
        assert not any(_overlaps(legend.get_window_extent(renderer), frame) for frame in frames)


def test_induced_figure_of_a_model_without_muscles_has_one_axes():
    model = compiled_bundled("chapter_arm")
    fig = induced_figure(induced_accelerations(model, model.initial_state))
    assert len(fig.axes) == 1 and "all muscles" not in _bar_axes(fig)


def test_zajac_gordon_posture_legend_is_off_the_postures():
    three = compiled_bundled("zajac_gordon_3seg")
    fig = posture_figure(three, soleus_results(compiled_bundled("zajac_gordon_2seg"), three))
    renderer = _rendered(fig)
    poses = fig.axes[0]
    assert not _overlaps(poses.get_legend().get_window_extent(renderer), poses.get_window_extent(renderer))


def test_fv_figures_keep_every_coinciding_curve_visible(muscle_results):
    _, _, fv = muscle_results
    for fig in (muscle.b2_figure(fv), muscle.b3_figure(fv)):
        for axis in fig.axes:
            styles = [(line.get_linewidth(), line.get_linestyle()) for line in axis.lines if line.get_label() in
                      {f"{L:g} L0" for L in fv.lengths}]
            assert len(styles) == len(fv.lengths) and len(set(styles)) == len(styles)
            # drawn widest first, so a narrower curve on top never hides a wider one below it
            widths = [w for w, _ in styles]
            assert widths == sorted(widths, reverse=True)


def test_moment_arm_figure_states_the_sign_convention():
    fig = sweep_figure(sweep(compiled_bundled("ankle_3axis"), "abductor", "adduction", 7), "abductor")
    assert "−∂L/∂q" in fig.axes[0].get_ylabel() and "(mm)" in fig.axes[0].get_ylabel()
    assert not math.isnan(fig.axes[0].get_ylim()[0])


@pytest.mark.parametrize("ratio, factor", [(23.3, 20), (7.0, 5), (1.5, 1), (0.3, 1), (100.0, 100), (999.0, 500),
                                           (0.0, 1)])
def test_stiffness_magnification_is_a_round_factor_not_above_the_size_ratio(ratio, factor):
    assert preflex_output._nice_floor(ratio) == factor
