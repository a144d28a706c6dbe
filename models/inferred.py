"""Plans made on an inferred scene, re-indexed to the ground-truth scene the engine judges.

``v2a vision infer`` writes scene records whose objects are ordered as the
vision model found them: objects matched to a ground-truth object first (in
ground-truth order) with ``gt_index``, missed ground-truth objects absent,
unmatched detections last with ``gt_index: null``. A model that reads such a
record (MAM, neuro-symbolic) writes ``move::k`` / ``avoid::k`` with k an index
into the *inferred* record, while ``v2a evaluate`` runs the plan on the
ground-truth scene. So every object token is mapped through ``gt_index``:

- a matched detection k becomes its ground-truth index;
- an unmatched detection k (a phantom: no real object is there) becomes
  ``n_gt + k``, an index past the ground-truth scene, which the engine rejects
  ("object ... is out of range"), so the plan fails, as it would if a robot
  reached for an object that is not there. ``v2a evaluate`` counts such plans
  as unparsable; a valid instruction's plan fails, an invalid one's is not
  ``INVALID`` and fails too;
- an index past the inferred record (never written by the models) also maps
  past the ground truth.

A record without ``"inferred": true`` is taken to be in ground-truth order
(identity map). A blind model (``text_lstm``) never reads the scene, so its
indices are not about the inferred record and are left as they are.
"""
from __future__ import annotations

from engine.errors import V2AError

OBJECT_HEADS = ("move", "avoid")
READS_SCENE = ("mam", "neuro_symbolic")


def index_map(record: dict, n_gt: int) -> list | None:
    """Inferred object position -> ground-truth index (or past ``n_gt``); None: identity."""
    if not record.get("inferred"):
        return None
    out = []
    for k, o in enumerate(record.get("objects", [])):
        if "gt_index" not in o:
            raise V2AError(f"inferred scene {record.get('index')}: object {k} has no gt_index")
        g = o["gt_index"]
        if g is not None and not (isinstance(g, int) and 0 <= g < n_gt):
            raise V2AError(f"inferred scene {record.get('index')}: object {k} has gt_index {g!r} "
                           f"outside the ground-truth scene's {n_gt} objects")
        out.append(n_gt + k if g is None else g)
    return out


def map_token(tok: str, mapping: list, n_gt: int) -> str:
    head, sep, arg = tok.partition("::")
    if not sep or head not in OBJECT_HEADS or not arg.isdigit():
        return tok
    k = int(arg)
    return f"{head}::{mapping[k] if k < len(mapping) else n_gt + k}"


def map_plan(plan: list, record: dict, n_gt: int) -> list:
    """``plan`` (indices into ``record``) with indices into the ground-truth scene."""
    mapping = index_map(record, n_gt)
    if mapping is None:
        return list(plan)
    return [map_token(t, mapping, n_gt) for t in plan]


def phantom(plan: list, n_gt: int) -> bool:
    """Whether a mapped plan names an object past the ground-truth scene."""
    parts = (t.partition("::") for t in plan)
    return any(h in OBJECT_HEADS and a.isdigit() and int(a) >= n_gt for h, _, a in parts)


def to_ground_truth(kind: str, items: list, plans: list, gt_scenes: dict) -> tuple:
    """(mapped plans, number naming a phantom) for ``items`` read from inferred scenes.

    ``gt_scenes``: scene index -> ground-truth record (the one ``v2a evaluate`` uses).
    """
    if kind not in READS_SCENE:
        return list(plans), 0
    out, bad = [], 0
    for it, p in zip(items, plans):
        n_gt = len(gt_scenes[it.q["scene_index"]]["objects"])
        m = map_plan(p, it.scene, n_gt)
        bad += phantom(m, n_gt)
        out.append(m)
    return out, bad


def read_scenes(path) -> dict:
    """scene index -> record of a scenes.jsonl (e.g. ``v2a vision infer`` output)."""
    from v2a_sim.evaluation import data as ev_data
    recs = ev_data.read_jsonl(path, "scenes")
    return {r.get("index", k): r for k, r in enumerate(recs)}


def predict_split(bundle, data_dir, split: str, scenes_path=None) -> tuple:
    """(items, plans indexing the ground-truth scenes, phantom count) of one split; the
    model reads ``scenes_path`` when given (mapped back through ``gt_index``)."""
    from v2a_sim.evaluation import data as ev_data

    from . import data
    scenes = read_scenes(scenes_path) if scenes_path else None
    items = data.load(data_dir, split, scenes_from=scenes)
    plans = bundle.predict(items)
    if scenes is None:
        return items, plans, 0
    gt = ev_data.load_split(data_dir, split).scenes
    plans, bad = to_ground_truth(bundle.kind, items, plans, gt)
    return items, plans, bad
