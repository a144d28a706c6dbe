"""Footprint geometry: the fast rectangle gap equals the general polygon gap."""
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from engine import geometry as geo

coord = st.floats(-0.5, 0.5, allow_nan=False)
size = st.floats(0.005, 0.4, allow_nan=False)
yaw = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=2000, deadline=None)
@given(coord, coord, yaw, size, size, coord, coord, yaw, size, size)
def test_rect_gap_equals_polygon_gap(x1, y1, t1, a1, b1, x2, y2, t2, a2, b2):
    pa, pb = geo.rect(x1, y1, t1, a1, b1), geo.rect(x2, y2, t2, a2, b2)
    fa, fb = geo.frame(x1, y1, t1, a1, b1), geo.frame(x2, y2, t2, a2, b2)
    g, r = geo.gap(pa, pb), geo.rect_gap(fa, pa, fb, pb)
    assert (g < 0) == (r < 0)
    assert abs(g - r) < 1e-9


def test_gap_examples():
    a = geo.rect(0, 0, 0, 0.2, 0.2)
    assert abs(geo.gap(a, geo.rect(0.3, 0, 0, 0.2, 0.2)) - 0.1) < 1e-12
    assert abs(geo.gap(a, geo.rect(0.3, 0.3, 0, 0.2, 0.2)) - math.hypot(0.1, 0.1)) < 1e-12
    assert geo.gap(a, geo.rect(0.05, 0, 0.3, 0.2, 0.2)) < 0
    cross = geo.rect(0, 0, 0, 0.4, 0.02)
    assert geo.gap(cross, geo.rect(0, 0, math.pi / 2, 0.4, 0.02)) < 0  # no corner inside the other


def test_box_gap_is_a_lower_bound():
    a, b = geo.rect(0, 0, 0.4, 0.3, 0.05), geo.rect(0.25, 0.2, -0.7, 0.2, 0.05)
    assert geo.box_gap(a, b) <= geo.gap(a, b) + 1e-12


step = st.sampled_from([(0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)])


@settings(max_examples=2000, deadline=None)
@given(coord, coord, yaw, size, size, coord, coord, yaw, size, size, step)
def test_footprints_give_the_same_floats(x1, y1, t1, a1, b1, x2, y2, t2, a2, b2, d):
    """The engine's precomputed footprints (geometry.rect_footprint, fp_*) compute exactly
    (==, not approximately) what rect, frame, disc, box_gap, rect_gap and gap compute."""
    pa, pb = geo.rect(x1, y1, t1, a1, b1), geo.rect(x2, y2, t2, a2, b2)
    fa, fb = geo.frame(x1, y1, t1, a1, b1), geo.frame(x2, y2, t2, a2, b2)
    A, B = geo.rect_footprint(x1, y1, t1, a1, b1), geo.rect_footprint(x2, y2, t2, a2, b2)
    assert (A[0], A[1], A[2]) == (pa, fa, geo.disc(pa))
    geo.fp_detail(A), geo.fp_detail(B)
    assert geo.fp_box_gap(A, B) == geo.box_gap(pa, pb)
    assert geo.fp_separated(A, B) == geo._separated(pa, pb)
    assert geo.fp_gap(A, B) == geo.rect_gap(fa, pa, fb, pb)
    sw = geo.sweep(pa, *d)
    S = geo.fp_detail(geo.footprint(sw))
    assert S[2] == geo.disc(sw)
    assert geo.fp_box_gap(S, B) == geo.box_gap(sw, pb)
    assert geo.fp_separated(S, B) == geo._separated(sw, pb)
    assert geo.fp_gap(S, B) == geo.gap(sw, pb)


def _reference_hull(points):
    """Andrew's monotone chain as written before geometry.hull was inlined."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return tuple(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and geo._cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return tuple(lower[:-1] + upper[:-1])


@settings(max_examples=1000, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([0.0, 0.1, 0.2, -0.1]) | coord,
                          st.sampled_from([0.0, 0.1, 0.2, -0.1]) | coord), max_size=10),
       coord, coord, yaw, size, size, step)
def test_hull_is_the_reference_hull(points, x, y, t, a, b, d):
    assert geo.hull(points) == _reference_hull(points)
    sw = geo.rect(x, y, t, a, b)
    sw = sw + tuple((px + d[0], py + d[1]) for px, py in sw)
    assert geo.hull(sw) == _reference_hull(sw)
