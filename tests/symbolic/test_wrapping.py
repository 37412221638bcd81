"""Wrapping over a cylinder (nmsgen.muscle.wrapping): the wrapped length against closed forms
(2-D: tangent lengths + arc, with acos; 3-D: the helix unrolled), against brute-force numeric
shortest paths (planar: over the contact angles; 3-D: Nelder–Mead over both contact points'
angles and heights, the path tangent line + helix + tangent line), its gradient against central
finite differences, and OpenSim's engagement rules (quadrants, the cylinder's ends, points
inside). The wrap is evaluated as a model evaluates it: its named intermediates in order."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from nmsgen.muscle.wrapping import wrapped_segment

RADIUS, LENGTH = 0.03, 1.0
NUMERIC = [{"Step": lambda x: np.heaviside(x, 0.0)}, "math"]


@functools.lru_cache(maxsize=None)
def evaluate(quadrant: str, radius: float = RADIUS, length: float = LENGTH):
    """The wrapped length and its gradient as functions of the end points (cylinder frame, m)."""
    ends = sympy.symbols("p_x p_y p_z q_x q_y q_z", real=True)
    steps = []

    def define(quantity: str, letter: str, expression: sympy.Expr) -> sympy.Symbol:
        symbol = sympy.Symbol(f"w_{len(steps)}", real=True)
        steps.append((symbol, sympy.lambdify(list(ends) + [s for s, _ in steps], expression, modules=NUMERIC)))
        return symbol

    value, gradient = wrapped_segment(ends[:3], ends[3:], sympy.Float(radius), sympy.Float(length), quadrant, define)
    outputs = sympy.lambdify([list(ends) + [s for s, _ in steps]], [value, *gradient], modules=NUMERIC)

    def run(p, q):
        values = [float(v) for v in (*p, *q)]
        for _, function in steps:
            values.append(float(function(*values)))
        return outputs(values)

    return (lambda p, q: float(run(p, q)[0])), (lambda p, q: np.array(run(p, q)[1:], dtype=float))


def closed_form_2d(p, q, radius):
    """Tangent lengths + arc, the short way round (acos form, independent of the module's atan2)."""
    d1, d2 = math.hypot(p[0], p[1]), math.hypot(q[0], q[1])
    between = math.acos((p[0] * q[0] + p[1] * q[1]) / (d1 * d2))
    arc = between - math.acos(radius / d1) - math.acos(radius / d2)
    return math.sqrt(d1 ** 2 - radius ** 2) + radius * arc + math.sqrt(d2 ** 2 - radius ** 2)


def brute_force(p, q, radius, counter_clockwise: bool):
    """The shortest planar path from p to q round the circle in the given sense, by brute force:
    |P T(θ1)| + R·(arc from θ1 to θ2) + |T(θ2) Q| minimised over the contact angles on a dense
    grid, refined on finer grids (within a quarter turn of each point's direction the two contact
    angles separate: the arc is sense·(θ2 − θ1) up to whole turns)."""
    p, q = np.asarray(p[:2], float), np.asarray(q[:2], float)
    sense = 1.0 if counter_clockwise else -1.0

    def refine(cost, centre, width):
        for _ in range(8):
            grid = np.linspace(centre - width, centre + width, 4001)
            centre = grid[np.argmin(cost(grid))]
            width /= 200
        return centre

    def clear(a, t):
        """+inf where the straight piece from a to the contact point cuts into the disc."""
        b = np.stack([radius * np.cos(t), radius * np.sin(t)], axis=1)
        d = b - a
        s = np.clip(-(d @ a) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        closest = np.hypot(a[0] + s * d[:, 0], a[1] + s * d[:, 1])
        return np.where(closest >= radius * (1 - 1e-12), 0.0, np.inf)

    def leave(t):
        return np.hypot(p[0] - radius * np.cos(t), p[1] - radius * np.sin(t)) - sense * radius * t + clear(p, t)

    def arrive(t):
        return np.hypot(q[0] - radius * np.cos(t), q[1] - radius * np.sin(t)) + sense * radius * t + clear(q, t)

    # the contact angle lies within a quarter turn of the point's direction, on the sense's side
    t1 = refine(leave, math.atan2(p[1], p[0]) + sense * math.pi / 4, math.pi / 4)
    t2 = refine(arrive, math.atan2(q[1], q[0]) - sense * math.pi / 4, math.pi / 4)
    turn = (sense * (t2 - t1)) % (2 * math.pi)
    return (math.hypot(*(p - radius * np.array([math.cos(t1), math.sin(t1)]))) + radius * turn
            + math.hypot(*(q - radius * np.array([math.cos(t2), math.sin(t2)]))))


def test_planar_wrap_equals_tangents_plus_arc():
    length, _ = evaluate("all")
    p, q = (0.1, 0.01, 0.0), (-0.08, 0.02, 0.0)       # the segment passes 0.015 m from the axis
    assert length(p, q) == pytest.approx(closed_form_2d(p, q, RADIUS), abs=1e-12)
    assert length(p, q) > math.dist(p, q)


def test_no_wrap_when_the_segment_misses():
    length, _ = evaluate("all")
    p, q = (0.1, 0.05, 0.0), (-0.08, 0.06, 0.0)
    assert length(p, q) == pytest.approx(math.dist(p, q), abs=1e-15)


def test_helix_unrolled():
    length, _ = evaluate("all")
    p, q = (0.1, 0.01, -0.05), (-0.08, 0.02, 0.07)
    planar = closed_form_2d(p, q, RADIUS)
    assert length(p, q) == pytest.approx(math.hypot(planar, q[2] - p[2]), abs=1e-12)


@pytest.mark.parametrize("rise", [0.0, 0.04, -0.12])
def test_brute_force_shortest_path(rise):
    """The planar part by brute force, the rise by unrolling the cylinder."""
    length, _ = evaluate("all")
    p, q = (0.07, -0.01, 0.0), (-0.05, 0.03, rise)
    sense = (p[0] * q[1] - p[1] * q[0]) > 0
    assert length(p, q) == pytest.approx(math.hypot(brute_force(p, q, RADIUS, sense), rise), abs=1e-9)


def test_quadrant_forces_the_far_side():
    """The straight line passes on the cylinder's −y side (it would wrap there): with quadrant
    "+y" the path goes over the top, the long way, as OpenSim."""
    below, _ = evaluate("all")
    above, _ = evaluate("+y")
    p, q = (-0.1, -0.02, 0.0), (0.1, -0.02, 0.0)
    assert below(p, q) == pytest.approx(brute_force(p, q, RADIUS, True), abs=1e-8)
    assert above(p, q) == pytest.approx(brute_force(p, q, RADIUS, False), abs=1e-8)
    assert above(p, q) > below(p, q)


def test_quadrant_wraps_a_line_passing_on_the_forbidden_side():
    """Points on opposite sides of the x axis, line passing below the cylinder without touching
    it: quadrant "+y" wraps over the top (OpenSim's "wrapped" case); "-y" does not."""
    p, q = (-0.1, 0.01, 0.0), (0.1, -0.09, 0.0)
    assert evaluate("-y")[0](p, q) == pytest.approx(math.dist(p, q), abs=1e-15)
    assert evaluate("+y")[0](p, q) == pytest.approx(brute_force(p, q, RADIUS, False), abs=1e-8)


def test_beyond_the_ends_and_inside_no_wrap():
    length, _ = evaluate("all", length=0.1)
    p, q = (0.1, 0.01, 0.3), (-0.08, 0.02, 0.4)           # both tangent points above z = 0.05
    assert length(p, q) == pytest.approx(math.dist(p, q), abs=1e-15)
    p, q = (0.01, 0.0, 0.0), (-0.08, 0.02, 0.0)           # p inside the radius
    assert length(p, q) == pytest.approx(math.dist(p, q), abs=1e-15)


def central_difference(f, p, q, h=1e-7):
    x = np.array(p + q, dtype=float)
    out = []
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        out.append((f(tuple(x[:3] + e[:3]), tuple(x[3:] + e[3:]))
                    - f(tuple(x[:3] - e[:3]), tuple(x[3:] - e[3:]))) / (2 * h))
    return np.array(out)


@pytest.mark.parametrize("quadrant", ["all", "+y", "-x"])
def test_gradient_matches_finite_differences(quadrant):
    length, gradient = evaluate(quadrant)
    for p, q in [((0.1, 0.01, -0.05), (-0.08, 0.02, 0.07)), ((-0.1, -0.02, 0.0), (0.1, -0.03, 0.02)),
                 ((0.05, 0.09, 0.01), (0.06, -0.07, -0.03))]:
        assert np.allclose(gradient(p, q), central_difference(length, p, q), atol=1e-6)


@settings(max_examples=12, deadline=None)
@given(st.floats(0.04, 0.3), st.floats(-math.pi, math.pi), st.floats(0.04, 0.3), st.floats(0.5, 3.0),
       st.floats(-0.1, 0.1), st.floats(0.3, 1.0), st.sampled_from(["all", "+y"]))
def test_random_geometry(d1, a1, d2, gap, rise, scale, quadrant):
    """Random points (and so radii, by scaling): the length is never shorter than the straight
    segment, equals a brute-force shortest path going round one way or the other when it wraps,
    and (no quadrant) wraps exactly when the segment crosses the circle."""
    length, gradient = evaluate(quadrant, length=10.0)
    radius = RADIUS      # another radius r is this one with the points scaled by RADIUS / r
    p = (scale * d1 * math.cos(a1), scale * d1 * math.sin(a1), 0.0)
    q = (scale * d2 * math.cos(a1 + gap), scale * d2 * math.sin(a1 + gap), rise)
    d1, d2 = scale * d1, scale * d2
    if min(d1, d2) <= radius * 1.01:
        return
    value, straight = length(p, q), math.dist(p, q)
    assert value >= straight - 1e-12
    if value > straight + 1e-9:
        candidates = [math.hypot(brute_force(p, q, radius, sense), rise) for sense in (True, False)]
        assert min(abs(value - c) for c in candidates) < 1e-9
    if quadrant == "all":
        crosses = gap > math.acos(radius / d1) + math.acos(radius / d2)
        assert (value > straight + 1e-12) == crosses or abs(gap - math.acos(radius / d1) - math.acos(radius / d2)) < 1e-6


def nelder_mead(cost, start: np.ndarray, scale: np.ndarray, iterations: int = 4000) -> np.ndarray:
    """The minimum of ``cost`` near ``start`` by Nelder–Mead (numpy), restarted twice."""
    best = np.asarray(start, float)
    for _ in range(3):
        simplex = np.vstack([best] + [best + np.eye(len(best))[k] * scale[k] for k in range(len(best))])
        values = np.array([cost(x) for x in simplex])
        for _ in range(iterations):
            order = np.argsort(values)
            simplex, values = simplex[order], values[order]
            centre = simplex[:-1].mean(axis=0)
            reflected = centre + (centre - simplex[-1])
            r = cost(reflected)
            if r < values[0]:
                expanded = centre + 2 * (centre - simplex[-1])
                e = cost(expanded)
                simplex[-1], values[-1] = (expanded, e) if e < r else (reflected, r)
            elif r < values[-2]:
                simplex[-1], values[-1] = reflected, r
            else:
                contracted = centre + 0.5 * (simplex[-1] - centre)
                c = cost(contracted)
                if c < values[-1]:
                    simplex[-1], values[-1] = contracted, c
                else:
                    simplex[1:] = simplex[0] + 0.5 * (simplex[1:] - simplex[0])
                    values[1:] = [cost(x) for x in simplex[1:]]
            if np.ptp(values) < 1e-16:
                break
        best = simplex[np.argmin(values)]
        scale = scale / 100
    return best


def shortest_3d(p, q, radius, counter_clockwise: bool) -> tuple[float, float]:
    """Paths from p to q over the cylinder going round in the given sense, in 3-D: a straight line
    to a contact point (θ1, z1) on the surface, the helix to (θ2, z2) (the cylinder's geodesic
    between them, turning sense·(θ2 − θ1) in [0, 2π)), a straight line to q, that do not cut into
    the cylinder. Returns (the shortest over the heights z1, z2 with the contact angles at the
    tangent points of p's and q's projections, by Nelder–Mead; the shortest found over all four
    parameters from there: a valid path, so never shorter than the true shortest one)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    sense = 1.0 if counter_clockwise else -1.0

    def contact(t, z):
        return np.array([radius * math.cos(t), radius * math.sin(t), z])

    def outside(a, b) -> bool:
        """Whether the straight piece from a to the surface point b stays outside the cylinder."""
        d = b[:2] - a[:2]
        s = min(max(-(d @ a[:2]) / (d @ d), 0.0), 1.0)
        return math.hypot(*(a[:2] + s * d)) >= radius * (1 - 1e-12)

    def cost(x):
        t1, z1, t2, z2 = x
        first, last = contact(t1, z1), contact(t2, z2)
        if not (outside(p, first) and outside(q, last)):
            return math.inf
        turn = (sense * (t2 - t1)) % (2 * math.pi)
        return np.linalg.norm(p - first) + math.hypot(radius * turn, z2 - z1) + np.linalg.norm(q - last)

    # planar contact angles: the tangent points of p and q on the circle, on the sense's side
    t1 = math.atan2(p[1], p[0]) + sense * math.acos(radius / math.hypot(p[0], p[1]))
    t2 = math.atan2(q[1], q[0]) - sense * math.acos(radius / math.hypot(q[0], q[1]))
    heights = nelder_mead(lambda z: cost([t1, z[0], t2, z[1]]), np.array([p[2], q[2]]), np.array([0.01, 0.01]))
    start = np.array([t1, heights[0], t2, heights[1]])
    free = nelder_mead(cost, start, np.array([0.01, 0.01, 0.01, 0.01]))
    return float(cost(start)), float(min(cost(free), cost(start)))


@pytest.mark.parametrize("rise", [0.0, 0.05, -0.2])
def test_helix_is_the_numeric_3d_shortest_path(rise):
    length, _ = evaluate("all")
    p, q = (0.07, -0.01, -0.02), (-0.05, 0.03, -0.02 + rise)
    on_heights, free = shortest_3d(p, q, RADIUS, True)
    assert length(p, q) == pytest.approx(on_heights, abs=1e-9)
    assert length(p, q) <= free + 1e-12


@settings(max_examples=25, deadline=None)
@given(st.floats(1.2, 8.0), st.floats(-math.pi, math.pi), st.floats(1.2, 8.0), st.floats(-math.pi, math.pi),
       st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), st.sampled_from([0.01, 0.03, 0.1]),
       st.sampled_from(["all", "+x", "-x", "+y", "-y"]))
def test_random_helical_geometry(d1, a1, d2, a2, z1, z2, radius, quadrant):
    """Random end points (distances from the axis and heights in radii), radii and quadrants: the
    length is never shorter than the straight segment; where it wraps it is the 3-D numeric
    shortest path round one way or the other; its gradient is the central difference."""
    length, gradient = evaluate(quadrant, radius, 1000.0)
    p = (radius * d1 * math.cos(a1), radius * d1 * math.sin(a1), radius * z1)
    q = (radius * d2 * math.cos(a2), radius * d2 * math.sin(a2), radius * z2)
    assume(math.dist(p, q) > 0.1 * radius)     # not (nearly) one point
    value, straight = length(p, q), math.dist(p, q)
    assert value >= straight - 1e-12
    tie = False
    if value > straight + 1e-12:
        candidates = [shortest_3d(p, q, radius, sense) for sense in (True, False)]
        assert min(abs(value - heights) for heights, _ in candidates) < 1e-9 * max(1.0, value / radius)
        assert all(value <= free + 1e-12 for heights, free in candidates if abs(value - heights) < 1e-6 * radius)
        tie = abs(candidates[0][0] - candidates[1][0]) < 1e-6 * radius    # both ways equal: a kink
    h = radius * 1e-6
    numeric = central_difference(length, p, q, h)
    if np.all(np.abs(numeric) < 10) and not tie:     # not across a switch of the wrap (a jump in L)
        assert np.allclose(gradient(p, q), numeric, atol=1e-5)
