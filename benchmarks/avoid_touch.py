"""How often does a missing ``avoid`` make the physical hand touch the close neighbour?

Spec section 4: ``move::down`` at object j needs every close neighbour of j (footprint gap under
the gripper's clearance, ``gripper_clearance_m``) in the avoid set.  Corrupted plans that delete
such an ``avoid`` fail symbolically (``not_avoided``); they fail physically only if the hand's
default approach, which does not look for the unlisted neighbour, meets it.  For every pair (j, k)
of the first ``--scenes`` scenes of a split with k close to j, this rolls out
``move::j avoid::<the other close neighbours> move::down`` and records whether the arm touched k,
binned by the engine's footprint gap and by k's height (flat: under 2 cm).  One JSON line: the
touch rate per bin and overall, i.e. the largest share of such corruptions a physical rollout can
detect.  ``--plot F.png`` draws it.

    python benchmarks/avoid_touch.py --data DIR [--split val] [--scenes 300] [--plot F.png]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

FLAT_M = 0.02
BIN_M = 0.005


def pairs(world) -> list:
    """(j, k, gap, others) for every k closer to j than the clearance; others: j's other close ones."""
    s, out = world.initial, []
    for j in range(world.n):
        fp = world.fp(j, s.pos[j], s.yaw[j])
        gaps = {k: world.gap(("bench", j), fp, k, s) for k in range(world.n) if k != j}
        close = {k: g for k, g in gaps.items() if 0.0 <= g < world.clearance}
        out += [(j, k, g, sorted(m for m in close if m != k)) for k, g in close.items()]
    return out


def touched(pv) -> list:
    if pv.error != "touched":
        return []
    msg = pv.message
    return json.loads(msg[msg.index("["):msg.index("]") + 1])


def run(scene_recs) -> list:
    from engine.world import World
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import physical
    from tqdm import tqdm
    rows = []
    for rec in tqdm(scene_recs, desc="scenes", unit="scene", file=sys.stderr):
        ph = new(rec)
        w = World(ph.scene)
        for j, k, g, others in pairs(w):
            plan = [f"move::{j}"] + [f"avoid::{m}" for m in others] + ["move::down"]
            pv = physical(ph, plan, "pick_up", [j], {})[0]
            rows.append({"gap": g, "flat": float(ph.height[k]) < FLAT_M, "hit": k in touched(pv)})
    return rows


def summary(rows) -> dict:
    bins = defaultdict(lambda: [0, 0])
    for r in rows:
        key = f"{'flat' if r['flat'] else 'tall'}_{int(r['gap'] / BIN_M) * BIN_M * 100:.1f}cm"
        bins[key][0] += 1
        bins[key][1] += r["hit"]

    def rate(rs):
        return round(sum(r["hit"] for r in rs) / len(rs), 4) if rs else None

    return {"pairs": len(rows), "touch_rate": rate(rows),
            "touch_rate_tall": rate([r for r in rows if not r["flat"]]),
            "touch_rate_flat": rate([r for r in rows if r["flat"]]),
            "bins": {k: {"pairs": n, "touched": h} for k, (n, h) in sorted(bins.items())}}


def plot(rows, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from v2a_sim.files import atomic_path
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for flat, style in ((False, "o-"), (True, "s--")):
        rs = [r for r in rows if r["flat"] == flat]
        xs = sorted({int(r["gap"] / BIN_M) for r in rs})
        hits = [[r["hit"] for r in rs if int(r["gap"] / BIN_M) == x] for x in xs]
        ys = [sum(h) / len(h) for h in hits]
        ax.plot([(x + 0.5) * BIN_M * 100 for x in xs], ys, style,
                label=f"neighbour {'under' if flat else 'over'} {FLAT_M * 100:.0f} cm tall")
    ax.set_xlabel("footprint gap to the unlisted close neighbour (cm)")
    ax.set_ylabel("share touched")
    ax.set_ylim(0, 1)
    ax.legend()
    ax.set_title("move::down without its avoid: is the neighbour touched?", fontsize=10)
    fig.tight_layout()
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", help="a generated dataset (default: the small preset, generated once)")
    ap.add_argument("--split", default="val")
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--plot")
    a = ap.parse_args()
    from engine.errors import V2AError
    from v2a_sim.dataset.runner import cached
    from v2a_sim.control.verdict.compare import load_split
    try:
        if a.scenes < 1:
            raise V2AError(f"--scenes must be at least 1, not {a.scenes}")
        recs = load_split(a.data or cached(), a.split)[0][:a.scenes]
    except V2AError as e:
        print(f"avoid_touch: error: {e}", file=sys.stderr)
        sys.exit(2)
    rows = run(recs)
    if a.plot:
        plot(rows, a.plot)
    print(json.dumps(summary(rows)))


if __name__ == "__main__":
    main()
