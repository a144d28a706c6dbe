"""Instance coding for SegNet: targets, loss and decoding into instance masks.

Targets at image resolution: foreground
(any object pixel), a Gaussian heatmap around each instance's centre of mass
(sigma ``SIGMA`` pixels) and, on foreground pixels, the (dy, dx) offset to
that centre.  Decoding: foreground where p > 0.5; centres are heatmap peaks
(5x5 local maxima above ``PEAK``); each connected foreground region is one
instance unless two or more centres each win enough of its pixels (pixel +
predicted offset nearest the centre), then it is split between them; instances under ``MIN_PIXELS``
image pixels are dropped.
"""
from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F

SIGMA = 4.0
PEAK = 0.3
MIN_PIXELS = 6
MIN_VOTES = 12  # pixels a centre must win to split a region
MAX_OBJECTS = 250  # labels >= this are background / table / arm


def net_input(rgb: np.ndarray, depth: np.ndarray) -> torch.Tensor:
    """(N, 4, H, W) float: RGB in [0, 1] and depth in metres minus 1."""
    x = torch.from_numpy(rgb).float().div_(255.0).permute(0, 3, 1, 2)
    d = torch.from_numpy(np.minimum(depth, 3.0)).float().sub_(1.0).unsqueeze(1)
    return torch.cat([x, d], 1)


def targets(seg: np.ndarray) -> tuple:
    """(fg (N,H,W), heat (N,H,W), offset (N,2,H,W)) float32 at image resolution."""
    lab = seg
    n, h, w = lab.shape
    fg = (lab < MAX_OBJECTS).astype(np.float32)
    heat = np.zeros((n, h, w), np.float32)
    off = np.zeros((n, 2, h, w), np.float32)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    for k in range(n):
        for i in np.unique(lab[k]):
            if i >= MAX_OBJECTS:
                continue
            m = lab[k] == i
            cy, cx = yy[m].mean(), xx[m].mean()
            heat[k] = np.maximum(heat[k], np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * SIGMA ** 2)))
            off[k, 0][m], off[k, 1][m] = cy - yy[m], cx - xx[m]
    return fg, heat, off


def loss(out: torch.Tensor, fg, heat, off) -> torch.Tensor:
    l_fg = F.binary_cross_entropy_with_logits(out[:, 0], fg, pos_weight=torch.tensor(3.0))
    p = torch.sigmoid(out[:, 1])
    l_heat = ((p - heat) ** 2 * (1.0 + 9.0 * heat)).mean() * 10.0
    m = fg.unsqueeze(1)
    l_off = (F.smooth_l1_loss(out[:, 2:], off, reduction="none") * m).sum() / (m.sum() * 2 + 1.0)
    return l_fg + l_heat + 0.1 * l_off


def decode(out: torch.Tensor, shape: tuple) -> np.ndarray:
    """Instance labels (H, W) int16 (-1 background, 0..K-1 instances) of one output (4, h, w).

    Connected foreground regions are the first cut; a region is split between
    centres only where at least two heatmap peaks each win ``MIN_VOTES`` of its
    pixels (pixel + offset nearest the peak), so thin objects with a weak peak
    keep their own region.
    """
    import cv2
    fg = (torch.sigmoid(out[0]) > 0.5).numpy()
    heat = torch.sigmoid(out[1])
    peaks = (heat == F.max_pool2d(heat[None, None], 5, 1, 2)[0, 0]) & (heat > PEAK)
    centres = torch.nonzero(peaks).float().numpy()
    n_comp, comp = cv2.connectedComponents(fg.astype(np.uint8), connectivity=8)
    lab = np.full(fg.shape, -1, np.int64)
    off = out[2:].numpy()
    nxt = 0
    for c in range(1, n_comp):
        ys, xs = np.nonzero(comp == c)
        if len(centres):
            ty, tx = ys + off[0, ys, xs], xs + off[1, ys, xs]
            win = ((ty[:, None] - centres[None, :, 0]) ** 2 + (tx[:, None] - centres[None, :, 1]) ** 2).argmin(1)
            ids, counts = np.unique(win, return_counts=True)
            keep = ids[counts >= MIN_VOTES]
        else:
            keep = ()
        if len(keep) < 2:
            lab[ys, xs] = nxt
            nxt += 1
            continue
        d = ((ty[:, None] - centres[None, keep, 0]) ** 2 + (tx[:, None] - centres[None, keep, 1]) ** 2)
        lab[ys, xs] = nxt + d.argmin(1)
        nxt += len(keep)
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
