"""The tables of a run's summary, as Markdown: the same text goes to summary.md and the README."""
from __future__ import annotations

HEAD = "| run | SR | VSR | ISR | HSR | E | A_acc |"
RULE = "|---|---:|---:|---:|---:|---:|---:|"


def _pct(v) -> str:
    return "—" if v is None else f"{100 * v:.1f}"


def _row(label: str, r: dict) -> str:
    e = r.get("E_score")
    return (f"| {label} | {_pct(r.get('SR'))} | {_pct(r.get('VSR'))} | {_pct(r.get('ISR'))} | "
            f"{_pct(r.get('HSR'))} | {'—' if e is None else f'{e:.2f}'} | {_pct(r.get('A_acc'))} |")


def _figures(summary: dict, stage: str) -> dict:
    return (summary.get("stages", {}).get(stage) or {}).get("figures") or {}


def table6(summary: dict) -> str:
    lines = [HEAD, RULE]
    for stage in ("baselines", "learned", "inferred"):
        for label, r in _figures(summary, stage).get("rows", {}).items():
            lines.append(_row(label, r))
    for split, m in _figures(summary, "learned").get("mam_mean", {}).items():
        mean = {k: v["mean"] for k, v in m.items() if isinstance(v, dict)}
        lines.append(_row(f"MAM, mean of {m['seeds']} seeds ({split})", mean))
    return "\n".join(lines)


def table5(summary: dict) -> str:
    """Attribute accuracy (%) and position error (m): end to end and on ground-truth masks, per split."""
    t5 = _figures(summary, "vision").get("table5") or {}
    if not t5:
        return ""
    from v2a_sim.vision.labels import ATTRS
    rows = (*ATTRS, "overall")
    cols = [(s, mode) for s in t5 for mode in ("end_to_end", "gt_masks")]
    lines = ["| attribute | " + " | ".join(f"{s} ({m.replace('_', ' ')})" for s, m in cols) + " |",
             "|---|" + "---:|" * len(cols)]
    for r in rows:
        lines.append(f"| {r} | " + " | ".join(_pct(t5[s][m].get(r)) for s, m in cols) + " |")
    lines.append("| position error (m) | " + " | ".join(_num(t5[s][m].get("position_m")) for s, m in cols) + " |")
    return "\n".join(lines)


def _num(v) -> str:
    return "—" if v is None else f"{v:.3f}" if isinstance(v, float) else str(v)


def agreement(summary: dict) -> str:
    f = _figures(summary, "agreement")
    lines = ["| split | ground-truth plans | agree | corrupted plans | agree |", "|---|---:|---:|---:|---:|"]
    for split, r in f.items():
        lines.append(f"| {split} | {r['gt']} | {_num(r['agreement_gt'])} | {r['corrupt']} | "
                     f"{_num(r['agreement_corrupt'])} |")
    return "\n".join(lines)


def dataset(summary: dict) -> str:
    f = _figures(summary, "generate")
    lines = ["| split | scenes | instructions | valid |", "|---|---:|---:|---:|"]
    for split, c in (f.get("counts") or {}).items():
        lines.append(f"| {split} | {c['scenes']} | {c['instructions']} | {c['valid']} |")
    return "\n".join(lines)


def table6_physical(summary: dict) -> str:
    """Table 6 with each rate symbolic / physical (the same predictions, judged by the engine and the twin)."""
    rows = _figures(summary, "physical").get("rows", {})
    if not rows:
        return ""
    lines = ["| run | SR sym / phys | VSR sym / phys | ISR | HSR sym / phys | agreement (valid, rolled out) |",
             "|---|---:|---:|---:|---:|---:|"]
    for label, r in rows.items():
        s, p = r["symbolic"], r["physical"]
        lines.append(f"| {label} | {_pct(s['SR'])} / {_pct(p['SR'])} | {_pct(s['VSR'])} / {_pct(p['VSR'])} | "
                     f"{_pct(s['ISR'])} | {_pct(s['HSR'])} / {_pct(p['HSR'])} | "
                     f"{_pct(r['agreement_valid_rolled_out'])} |")
    return "\n".join(lines)


TABLES = {"dataset": dataset, "table6": table6, "table6_physical": table6_physical, "table5": table5,
          "agreement": agreement}


def provenance(summary: dict) -> str:
    run = summary["run"]
    s, m = run["settings"], run["machine"]
    return (f"Preset {s['preset']}, seed {s['seed']}, catalogue v{run['catalogue']}; "
            f"{m['cores']} cores ({m['cpu']}); {run['wall_s'] / 60:.1f} min of stage wall time; "
            f"remake with `v2a reproduce --preset {s['preset']} --out results/{s['preset']}`.")


def markdown(summary: dict) -> str:
    parts = [f"# Reproduction run: preset {summary['run']['settings']['preset']}", "", provenance(summary), ""]
    for name, fn in TABLES.items():
        text = fn(summary)
        if text and text.count("\n") > 1:
            parts += [f"## {name}", "", text, ""]
    wall = [f"| {n} | {s['wall_s']} |" for n, s in summary["stages"].items()]
    parts += ["## stages", "", "| stage | wall s |", "|---|---:|", *wall, ""]
    return "\n".join(parts)
