"""Instance coding for SegNet: targets, loss and decoding into instance masks.

Targets at image resolution: foreground (any object pixel; arm, table and
background are not) and, on foreground pixels, the (dy, dx) offset from the
pixel to its instance's centre of mass.  Decoding: foreground where p >
``FG_THRESHOLD``;
each 8-connected foreground region is one instance, unless its pixels' votes
(pixel + predicted offset) form two or more separate clusters (votes drawn
into an image, dilated by ``VOTE_RADIUS``, connected) that each hold at least
``MIN_VOTES`` pixels and ``MIN_SHARE`` of the region: then the region is split
between the cluster centres (touching objects of close scenes).  Instances
under ``MIN_PIXELS`` pixels are dropped.
"""
from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F

VOTE_RADIUS = 3
MIN_SHARE = 0.15
MIN_PIXELS = 16  # chosen on val (precision up, recall unchanged)
# Foreground is trained with positives weighted x3, which shifts the logit by log 3:
# p > 0.75 is the calibrated p > 0.5 (also the best recall on val).
FG_THRESHOLD = 0.75
MIN_VOTES = 12  # pixels a vote cluster must hold to split a region
MAX_OBJECTS = 250  # labels >= this are background / table / arm


def net_input(rgb: np.ndarray, depth: np.ndarray, cam=None) -> torch.Tensor:
    """(N, 5, H, W) float: RGB in [0, 1], depth in metres minus 1, and the height above
    the table top (decimetres, clipped to -0.5..3) from depth and the known camera."""
    from . import camera
    cam = cam or camera.scene_camera()
    x = torch.from_numpy(rgb).float().div_(255.0).permute(0, 3, 1, 2)
    d = torch.from_numpy(np.minimum(depth, 3.0)).float().sub_(1.0).unsqueeze(1)
    z = torch.from_numpy(np.clip(camera.height_map(cam, depth) * 10.0, -0.5, 3.0)).unsqueeze(1)
    return torch.cat([x, d, z], 1)


def targets(seg: np.ndarray) -> tuple:
    """(fg (N,H,W), offset (N,2,H,W)) float32 at image resolution."""
    n, h, w = seg.shape
    fg = (seg < MAX_OBJECTS).astype(np.float32)
    off = np.zeros((n, 2, h, w), np.float32)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    for k in range(n):
        for i in np.unique(seg[k]):
            if i >= MAX_OBJECTS:
                continue
            m = seg[k] == i
            off[k, 0][m], off[k, 1][m] = yy[m].mean() - yy[m], xx[m].mean() - xx[m]
    return fg, off


def loss(out: torch.Tensor, fg, off) -> torch.Tensor:
    l_fg = F.binary_cross_entropy_with_logits(out[:, 0], fg, pos_weight=torch.tensor(3.0))
    m = fg.unsqueeze(1)
    l_off = (F.smooth_l1_loss(out[:, 1:], off, reduction="none") * m).sum() / (m.sum() * 2 + 1.0)
    return l_fg + 0.1 * l_off


def _clusters(ty, tx, shape) -> tuple:
    """(cluster id per vote, ids) of integer vote positions."""
    import cv2
    img = np.zeros(shape, np.uint8)
    img[ty, tx] = 1
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * VOTE_RADIUS + 1, 2 * VOTE_RADIUS + 1))
    _, cc = cv2.connectedComponents(cv2.dilate(img, k), connectivity=8)
    cl = cc[ty, tx]
    return cl, np.unique(cl, return_counts=True)


def _split(ys, xs, off, shape) -> np.ndarray | None:
    """Cluster index per pixel of one region, or None when it is one instance."""
    fy, fx = ys + off[0, ys, xs], xs + off[1, ys, xs]
    ty = np.clip(np.round(fy), 0, shape[0] - 1).astype(np.int64)
    tx = np.clip(np.round(fx), 0, shape[1] - 1).astype(np.int64)
    cl, (ids, counts) = _clusters(ty, tx, shape)
    keep = ids[(counts >= MIN_VOTES) & (counts >= MIN_SHARE * len(ys))]
    if len(keep) < 2:
        return None
    cy = np.array([fy[cl == k].mean() for k in keep])
    cx = np.array([fx[cl == k].mean() for k in keep])
    return ((fy[:, None] - cy[None]) ** 2 + (fx[:, None] - cx[None]) ** 2).argmin(1)


def decode(out: torch.Tensor, shape: tuple) -> np.ndarray:
    """Instance labels (H, W) int16 (-1 background, 0..K-1 instances) of one output (3, H, W)."""
    import cv2
    fg = (torch.sigmoid(out[0]) > FG_THRESHOLD).numpy()
    off = out[1:].numpy()
    n_comp, comp = cv2.connectedComponents(fg.astype(np.uint8), connectivity=8)
    lab = np.full(fg.shape, -1, np.int64)
    nxt = 0
    for c in range(1, n_comp):
        ys, xs = np.nonzero(comp == c)
        part = _split(ys, xs, off, fg.shape)
        lab[ys, xs] = nxt + (0 if part is None else part)
        nxt += 1 if part is None else int(part.max()) + 1
    H, W = shape
    h, w = fg.shape
    if (h, w) != (H, W):  # nearest-neighbour to the image size
        lab = lab[np.minimum(np.arange(H) * h // H, h - 1)][:, np.minimum(np.arange(W) * w // W, w - 1)]
    return _relabel(lab)


def _relabel(full: np.ndarray) -> np.ndarray:
    out = np.full(full.shape, -1, np.int16)
    k = 0
    for i in np.unique(full):
        m = full == i
        if i < 0 or m.sum() < MIN_PIXELS:
            continue
        out[m] = k
        k += 1
    return out


def masks(labels: np.ndarray) -> list:
    """Boolean masks of the instances of a decoded label image, by label."""
    return [labels == k for k in range(int(labels.max()) + 1)]


def match(pred_masks: list, gt_masks: dict, thresh: float = 0.5) -> dict:
    """Greedy IoU matching: {gt index: pred index} for pairs with IoU >= thresh."""
    pairs = []
    for g, gm in gt_masks.items():
        for p, pm in enumerate(pred_masks):
            inter = np.logical_and(gm, pm).sum()
            if inter:
                pairs.append((inter / np.logical_or(gm, pm).sum(), g, p))
    out, used = {}, set()
    for iou, g, p in sorted(pairs, reverse=True):
        if iou >= thresh and g not in out and p not in used:
            out[g] = p
            used.add(p)
    return out
