"""Where a fingertip meets a pack mesh from above: the top surface of convex hulls, an exposed
flat spot on it, and the button's place on an appliance (moved onto the top surface when the
pack mesh buries or roofs the category's spot)."""
from __future__ import annotations

import numpy as np


def button_pos(obj, meshes=None):
    """Where the button body stands: the category's spot, moved onto the top surface when a
    pack mesh buries or roofs it (the stand mixer's column sits under its motor head)."""
    ex, ey, ez = obj.bbox
    spot = [0.0, 0.38 * ey, 0.3 * ez] if obj.category == "blender" else [0.3 * ex, 0.0, ez]
    if meshes is None or meshes.source != "pack":
        return spot
    return exposed_spot(meshes.hulls, obj.bbox, spot)


def top_heights(hulls, xy) -> np.ndarray:
    """Height of the highest collision surface above each point ``xy`` (N, 2); -1 where none.

    Exact for convex hulls: the top of a vertical line through a convex polytope is the
    lowest of its upward faces' planes there, valid where it is above the downward faces'
    highest plane and inside the side faces.
    """
    xy = np.asarray(xy, float)
    out = np.full(len(xy), -1.0)
    for h in hulls:
        v = h.vert[h.face]
        n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        d = np.einsum("ij,ij->i", n, v[:, 0])
        lin = d[None, :] - xy @ n[:, :2].T  # n_z z <= lin on every face
        up, down, side = n[:, 2] > 1e-6, n[:, 2] < -1e-6, np.abs(n[:, 2]) <= 1e-6
        top = (lin[:, up] / n[up, 2]).min(axis=1) if up.any() else np.full(len(xy), -1.0)
        bot = (lin[:, down] / n[down, 2]).max(axis=1) if down.any() else np.full(len(xy), 0.0)
        ok = (top >= bot - 1e-9) & ((lin[:, side] >= -1e-6).all(axis=1) if side.any() else True)
        out = np.where(ok & (top > out), top, out)
    return out


def exposed_spot(hulls, bbox, spot, half: float = 0.012, step: float = 0.006):
    """``spot`` when a fingertip can reach it from above, else the nearest flat top-surface spot.

    A spot is reachable when nothing within 3 cm of it stands more than 5 mm above it;
    flat when the surface under the button's ``half``-wide square varies by under 4 mm.
    """
    ex, ey, _ = bbox
    xs = np.arange(-ex / 2 + half, ex / 2 - half + 1e-9, step)
    ys = np.arange(-ey / 2 + half, ey / 2 - half + 1e-9, step)
    g = np.array([(x, y) for x in xs for y in ys])
    if not len(g):
        return spot
    hz = top_heights(hulls, g)

    def near(c, r):
        return np.linalg.norm(g - c, axis=1) <= r

    def good(k):
        sq = (np.abs(g[:, 0] - g[k, 0]) <= half) & (np.abs(g[:, 1] - g[k, 1]) <= half)
        return hz[k] > 0 and np.ptp(hz[sq]) < 0.004 and hz[near(g[k], 0.03)].max() <= hz[k] + 0.005
    k0 = int(np.argmin(np.linalg.norm(g - spot[:2], axis=1)))
    if hz[near(np.asarray(spot[:2]), 0.03)].max() <= spot[2] + 0.005:
        return spot
    order = np.argsort(np.linalg.norm(g - g[k0], axis=1))
    for k in order:
        if good(k):
            return [float(g[k, 0]), float(g[k, 1]), float(hz[k])]
    return spot
