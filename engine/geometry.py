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

    lower, upper = _half(pts), _half(reversed(pts))
    return tuple(lower[:-1] + upper[:-1])


def _half(seq) -> list:
    out = []
    for p in seq:
        px, py = p
        while len(out) >= 2:
            (ox, oy), (ax, ay) = out[-2], out[-1]
            if (ax - ox) * (py - oy) - (ay - oy) * (px - ox) <= 0:  # _cross(o, a, p) <= 0
                out.pop()
            else:
                break
        out.append(p)
    return out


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



# ---------------------------------------------------------------- precomputed footprints
# A footprint for repeated gap queries is a list [poly, frame or None, disc, box, axes,
# edges]; the last three are filled when first needed (fp_detail, fp_axes, fp_edges):
# box = (min x, max x, min y, max y), axes = (nx, ny, lo, hi) per edge normal with the
# polygon's own projection range, edges = (x, y, dx, dy, squared length) per edge
# (only for polygons without a frame). Every float here is the one rect(), frame(),
# disc(), box_gap(), rect_gap() and gap() compute, by the same expressions in the same
# order (tests/test_engine_geometry.py checks equality, not closeness): the footprint
# only saves recomputing one side of a pair.


def footprint(poly: Poly, frame_: tuple | None = None) -> list:
    return [poly, frame_, disc(poly), None, None, None]


def rect_footprint(x: float, y: float, yaw: float, ex: float, ey: float) -> list:
    """footprint(rect(...), frame(...)) in one go."""
    c, s = math.cos(yaw), math.sin(yaw)
    hx, hy = ex / 2.0, ey / 2.0
    nx, ny = -hx, -hy
    x0, y0 = x + c * nx - s * ny, y + s * nx + c * ny
    x1, y1 = x + c * hx - s * ny, y + s * hx + c * ny
    x2, y2 = x + c * hx - s * hy, y + s * hx + c * hy
    x3, y3 = x + c * nx - s * hy, y + s * nx + c * hy
    cx, cy = sum((x0, x1, x2, x3)) / 4, sum((y0, y1, y2, y3)) / 4
    hyp = math.hypot
    r = max(hyp(x0 - cx, y0 - cy), hyp(x1 - cx, y1 - cy), hyp(x2 - cx, y2 - cy), hyp(x3 - cx, y3 - cy))
    return [((x0, y0), (x1, y1), (x2, y2), (x3, y3)), (x, y, c, s, hx, hy), (cx, cy, r), None, None, None]


def fp_detail(f: list) -> list:
    """Fill the footprint's box (for fp_box_gap)."""
    if f[3] is None:
        poly = f[0]
        if len(poly) == 4:
            f[3] = _box4(poly)
        else:
            xs, ys = [p[0] for p in poly], [p[1] for p in poly]
            f[3] = (min(xs), max(xs), min(ys), max(ys))
    return f


def fp_axes(f: list) -> list:
    """The footprint's edge normals with their own projection ranges (filled on first need)."""
    if f[4] is None:
        poly = f[0]
        if len(poly) == 4:
            f[4] = _axes4(poly)
        else:
            n, axes = len(poly), []
            for i in range(n):
                x1, y1 = poly[i]
                x2, y2 = poly[(i + 1) % n]
                nx, ny = y2 - y1, x1 - x2
                proj = [nx * x + ny * y for x, y in poly]
                axes.append((nx, ny, min(proj), max(proj)))
            f[4] = axes
    return f[4]


def _box4(poly: Poly) -> tuple:
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = poly
    return (min(x0, x1, x2, x3), max(x0, x1, x2, x3), min(y0, y1, y2, y3), max(y0, y1, y2, y3))


def _axes4(poly: Poly) -> tuple:
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = poly
    out = []
    for nx, ny in ((y1 - y0, x0 - x1), (y2 - y1, x1 - x2), (y3 - y2, x2 - x3), (y0 - y3, x3 - x0)):
        p0, p1, p2, p3 = nx * x0 + ny * y0, nx * x1 + ny * y1, nx * x2 + ny * y2, nx * x3 + ny * y3
        out.append((nx, ny, min(p0, p1, p2, p3), max(p0, p1, p2, p3)))
    return out


def _edge(a, b) -> tuple:
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (a[0], a[1], dx, dy, dx * dx + dy * dy)


def fp_box_gap(a: list, b: list) -> float:
    """box_gap() of two footprints (fp_detail'ed)."""
    a0, a1, a2, a3 = a[3]
    b0, b1, b2, b3 = b[3]
    dx = max(0.0, b0 - a1, a0 - b1)
    dy = max(0.0, b2 - a3, a2 - b3)
    return math.hypot(dx, dy)


def fp_separated(a: list, b: list) -> bool:
    """_separated() of two footprints; b is a rectangle. Its axes go first: an object's
    are shared by every query near it, a query's are only computed if still needed."""
    pa = a[0]
    for nx, ny, lo, hi in fp_axes(b):
        proj = [nx * x + ny * y for x, y in pa]
        if max(proj) < lo or hi < min(proj):
            return True
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = b[0]
    for nx, ny, lo, hi in fp_axes(a):
        p0, p1, p2, p3 = nx * x0 + ny * y0, nx * x1 + ny * y1, nx * x2 + ny * y2, nx * x3 + ny * y3
        if hi < min(p0, p1, p2, p3) or max(p0, p1, p2, p3) < lo:
            return True
    return False


def fp_gap(a: list, b: list) -> float:
    """rect_gap() when both footprints carry a frame, else gap(); -1.0 when they touch."""
    if not fp_separated(a, b):
        return -1.0
    fa, fb = a[1], b[1]
    if fa is not None and fb is not None:
        return min(_point_rect_min(a[0], fb), _point_rect_min(b[0], fa))
    best, hypot = math.inf, math.hypot
    for p, q in ((a[0], b[5] or fp_edges(b)), (b[0], a[5] or fp_edges(a))):
        for px, py in p:
            for ax, ay, dx, dy, L in q:
                t = 0.0 if L == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / L))
                d = hypot(px - ax - t * dx, py - ay - t * dy)
                if d < best:
                    best = d
    return best


def fp_edges(f: list) -> tuple:
    if f[5] is None:
        poly, n = f[0], len(f[0])
        f[5] = tuple(_edge(poly[i], poly[(i + 1) % n]) for i in range(n))
    return f[5]


def _point_rect_min(poly: Poly, f: tuple) -> float:
    """min(_point_rect(p, f) for p in poly)."""
    cx, cy, c, s, hx, hy = f
    hypot, m = math.hypot, math.inf
    for px, py in poly:
        dx, dy = px - cx, py - cy
        lx = abs(c * dx + s * dy) - hx
        ly = abs(c * dy - s * dx) - hy
        d = hypot(lx if lx > 0.0 else 0.0, ly if ly > 0.0 else 0.0)
        if d < m:
            m = d
    return m
