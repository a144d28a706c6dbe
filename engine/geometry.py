"""Planar geometry of footprints: oriented rectangles, their gaps and sweeps.

Everything here is pure Python on tuples so that the engine stays light; a
footprint is a convex polygon given as a tuple of (x, y) corners in
counter-clockwise order.
"""
from __future__ import annotations

import math

Poly = tuple


def rect(x: float, y: float, yaw: float, ex: float, ey: float) -> Poly:
    """Corners of an ex-by-ey rectangle centred at (x, y), turned by yaw."""
    c, s = math.cos(yaw), math.sin(yaw)
    hx, hy = ex / 2.0, ey / 2.0
    return tuple((x + c * px - s * py, y + s * px + c * py)
                 for px, py in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)))


def frame(x: float, y: float, yaw: float, ex: float, ey: float) -> tuple:
    """A rectangle as (cx, cy, cos, sin, half x, half y), for point distances."""
    return (x, y, math.cos(yaw), math.sin(yaw), ex / 2.0, ey / 2.0)


def rect_gap(fa: tuple, a: Poly, fb: tuple, b: Poly) -> float:
    """gap() of two rectangles, exact and cheaper: the closest pair of two disjoint
    convex polygons always has a vertex at one end."""
    if not _separated(a, b):
        return -1.0
    return min(min(_point_rect(p, fb) for p in a), min(_point_rect(p, fa) for p in b))


def _point_rect(p, f) -> float:
    cx, cy, c, s, hx, hy = f
    dx, dy = p[0] - cx, p[1] - cy
    lx = abs(c * dx + s * dy) - hx
    ly = abs(c * dy - s * dx) - hy
    return math.hypot(lx if lx > 0.0 else 0.0, ly if ly > 0.0 else 0.0)


def hull(points) -> Poly:
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return tuple(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return tuple(lower[:-1] + upper[:-1])


def sweep(poly: Poly, dx: float, dy: float) -> Poly:
    """The region a polygon covers while it translates by (dx, dy)."""
    return hull(poly + tuple((x + dx, y + dy) for x, y in poly))


def disc(poly: Poly) -> tuple:
    """(cx, cy, r): a disc around the polygon, centred on its vertex mean."""
    n = len(poly)
    cx = sum(p[0] for p in poly) / n
    cy = sum(p[1] for p in poly) / n
    return cx, cy, max(math.hypot(x - cx, y - cy) for x, y in poly)


def box_gap(a: Poly, b: Poly) -> float:
    """Distance between the axis-aligned boxes of two polygons: a lower bound of their gap."""
    ax, ay = [p[0] for p in a], [p[1] for p in a]
    bx, by = [p[0] for p in b], [p[1] for p in b]
    dx = max(0.0, min(bx) - max(ax), min(ax) - max(bx))
    dy = max(0.0, min(by) - max(ay), min(ay) - max(by))
    return math.hypot(dx, dy)


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _separated(a: Poly, b: Poly) -> bool:
    """Separating-axis test over the edge normals of both polygons."""
    for poly in (a, b):
        n = len(poly)
        for i in range(n):
            x1, y1 = poly[i]
            x2, y2 = poly[(i + 1) % n]
            nx, ny = y2 - y1, x1 - x2
            pa = [nx * x + ny * y for x, y in a]
            pb = [nx * x + ny * y for x, y in b]
            if max(pa) < min(pb) or max(pb) < min(pa):
                return True
    return False


def _point_segment(p, a, b) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L = dx * dx + dy * dy
    t = 0.0 if L == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def gap(a: Poly, b: Poly) -> float:
    """Distance between two convex polygons; -1.0 when they touch or overlap."""
    if not _separated(a, b):
        return -1.0
    best = math.inf
    for p, q in ((a, b), (b, a)):
        n = len(q)
        for v in p:
            for i in range(n):
                d = _point_segment(v, q[i], q[(i + 1) % n])
                if d < best:
                    best = d
    return best

