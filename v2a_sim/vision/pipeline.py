"""From rendered frames to objects: SegNet instances, then attributes and positions.

``detect`` runs the SegNet on a batch of frames and decodes instance masks;
``describe`` builds each mask's network input (masked crop beside the image,
geometric features) and runs the attribute network.  The position of an
object is the camera geometry estimate from its mask and depth
(camera.position) plus the network's learnt residual.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

from . import camera, data, labels, nets, segment


class Detection(NamedTuple):
    mask: np.ndarray  # (H, W) bool
    attrs: dict  # attr -> class name
    xy: tuple  # (x, y) metres
    geo_xy: tuple  # the geometric estimate before the residual


@torch.no_grad()
def detect(seg_net, rgb: np.ndarray, depth: np.ndarray, bs: int = 8, cam=None) -> list:
    """Per frame, the list of predicted instance masks."""
    seg_net.eval()
    out = []
    for i in range(0, len(rgb), bs):
        y = seg_net(segment.net_input(rgb[i:i + bs], depth[i:i + bs], cam))
        out += [segment.masks(segment.decode(o, rgb.shape[1:3])) for o in y]
    return out


def inputs(rgb, depth, masks: list, crop: int, cam=None) -> tuple:
    cam = cam or camera.scene_camera()
    crops, feats, geo = [], [], []
    for m in masks:
        f, g = data.features(cam, m, depth)
        crops.append(data.make_input(rgb, m, crop))
        feats.append(f)
        geo.append(g)
    return np.asarray(crops, np.uint8).reshape(-1, 6, crop, crop), np.asarray(feats, np.float32), np.asarray(geo)


def describe(attr_net, rgb, depth, masks: list, crop: int, cam=None) -> list:
    """Detections of one frame's masks."""
    if not masks:
        return []
    crops, feats, geo = inputs(rgb, depth, masks, crop, cam)
    pred = nets.predict_attrs(attr_net, torch.from_numpy(crops), torch.from_numpy(np.nan_to_num(feats)))
    classes = labels.vocab().classes
    out = []
    for k, m in enumerate(masks):
        attrs = {a: classes[a][int(pred[a][k])] for a in labels.ATTRS}
        xy = np.nan_to_num(geo[k]) + pred["pos"][k]
        out.append(Detection(m, attrs, (float(xy[0]), float(xy[1])), tuple(map(float, geo[k]))))
    return out


def run(seg_net, attr_net, rgb: np.ndarray, depth: np.ndarray, crop: int, cam=None) -> list:
    """Per frame, its detections."""
    return [describe(attr_net, rgb[i], depth[i], ms, crop, cam)
            for i, ms in enumerate(detect(seg_net, rgb, depth, cam=cam))]
