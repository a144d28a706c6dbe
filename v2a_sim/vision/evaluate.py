"""Table 5: attribute accuracy per attribute, overall, position error in metres.

End to end: the SegNet's instances are matched to the renderer's ground-truth
masks (greedy IoU >= 0.5); each visible ground-truth object counts once, a
missed object counts as wrong on every attribute; the position error is the
mean table-plane distance over matched objects.  ``overall`` is the mean of
the seven attribute accuracies.  The same figures with ground-truth masks
(the attribute network alone) are reported beside, as ``gt_masks``.
"""
from __future__ import annotations

import numpy as np
import torch

from . import data, labels, nets, pipeline, segment

PAPER = {"test": {"overall": 0.887, "position_m": 0.062}, "benchmark": {"overall": 0.514, "position_m": 0.102}}


def _scores(correct: dict, errs: list, n: int) -> dict:
    out = {a: (float(np.sum(correct[a])) / n if n else 0.0) for a in labels.ATTRS}
    out["overall"] = float(np.mean([out[a] for a in labels.ATTRS]))
    out["position_m"] = float(np.mean(errs)) if errs else float("nan")
    return out


def end_to_end(seg_net, attr_net, split: data.Split, crop: int) -> dict:
    classes = labels.vocab().classes
    gt_y = {(int(r), int(i)): y for (r, i), y in zip(split.obj, split.y)}
    gt_pos = {(int(r), int(i)): p for (r, i), p in zip(split.obj, split.pos)}
    correct = {a: [] for a in labels.ATTRS}
    errs, n_pred, n_matched = [], 0, 0
    frames = pipeline.detect(seg_net, split.rgb, split.depth, cam=split.cam)
    for row, masks in enumerate(frames):
        n_pred += len(masks)
        gts = {i: split.seg[row] == i for (r, i) in gt_y if r == row}
        m = segment.match(masks, gts)
        dets = pipeline.describe(attr_net, split.rgb[row], split.depth[row], [masks[p] for p in m.values()], crop,
                                     split.cam)
        for (g, _), det in zip(m.items(), dets):
            n_matched += 1
            for k, a in enumerate(labels.ATTRS):
                correct[a].append(det.attrs[a] == classes[a][gt_y[(row, g)][k]])
            errs.append(float(np.hypot(*(np.asarray(det.xy) - gt_pos[(row, g)]))))
    n = len(gt_y)
    res = _scores(correct, errs, n)
    res.update(objects=n, predicted=n_pred, matched=n_matched, recall=n_matched / n if n else 0.0,
               precision=n_matched / n_pred if n_pred else 0.0)
    return res


def gt_masks(attr_net, split: data.Split) -> dict:
    pred = nets.predict_attrs(attr_net, torch.from_numpy(split.crops), torch.from_numpy(np.nan_to_num(split.feats)))
    correct = {a: pred[a] == split.y[:, k] for k, a in enumerate(labels.ATTRS)}
    xy = np.nan_to_num(split.geo) + pred["pos"]
    errs = list(np.hypot(*(xy - split.pos).T))
    geo_errs = np.hypot(*(np.nan_to_num(split.geo) - split.pos).T)
    out = _scores(correct, errs, len(split.y))
    out["position_geometry_only_m"] = float(np.mean(geo_errs)) if len(geo_errs) else float("nan")
    return out


def evaluate(seg_net, attr_net, split: data.Split, crop: int) -> dict:
    return {"end_to_end": end_to_end(seg_net, attr_net, split, crop), "gt_masks": gt_masks(attr_net, split),
            "scenes": len(split.records), "invisible_objects": split.invisible}


ROWS = labels.ATTRS + ("overall",)


def _pct(v) -> str:
    return f"{100 * v:6.1f}" if v == v else "     -"


def table(results: dict) -> str:
    """The Table 5 layout: rows attributes, columns split (ours end to end, ours GT masks, paper)."""
    splits = list(results)
    head = f"{'attribute':<20}" + "".join(f"{s + ' ours':>16}{s + ' gt-mask':>18}{s + ' paper':>16}" for s in splits)
    lines = ["Table 5 - attribute recognition (accuracy %, position error m)", head, "-" * len(head)]
    for r in ROWS:
        cells = ""
        for s in splits:
            paper = PAPER.get(s, {}).get(r, float("nan"))
            cells += f"{_pct(results[s]['end_to_end'][r]):>16}{_pct(results[s]['gt_masks'][r]):>18}{_pct(paper):>16}"
        lines.append(f"{r:<20}{cells}")
    cells = ""
    for s in splits:
        paper = PAPER.get(s, {}).get("position_m", float("nan"))
        cells += (f"{results[s]['end_to_end']['position_m']:>16.3f}{results[s]['gt_masks']['position_m']:>18.3f}"
                  f"{paper:>16.3f}")
    lines.append(f"{'position error (m)':<20}{cells}")
    for s in splits:
        e = results[s]["end_to_end"]
        lines.append(f"{s}: {results[s]['scenes']} scenes, {e['objects']} visible objects "
                     f"({results[s]['invisible_objects']} fully hidden, not counted), segmentation recall "
                     f"{100 * e['recall']:.1f} %, precision {100 * e['precision']:.1f} %, geometry-only "
                     f"position error {results[s]['gt_masks']['position_geometry_only_m']:.3f} m")
    return "\n".join(lines)
