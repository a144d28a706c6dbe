"""An evaluation report as Markdown and as a Figure-5-style bar chart."""
from __future__ import annotations

from v2a_sim.files import atomic_path, atomic_write

HEADLINE = ("SR", "VSR", "ISR", "HSR")


def pct(x) -> str:
    return "—" if x is None else f"{100.0 * x:.1f}"


def ratio(x) -> str:
    return "—" if x is None else f"{x:.2f}"


def headline_row(label: str, r: dict) -> str:
    """One Table-6 row: SR VSR ISR HSR in %, E as a ratio, A_acc in %."""
    cells = [pct(r[k]) for k in HEADLINE] + [ratio(r["E_score"]), pct(r["A_acc"])]
    return f"| {label} | " + " | ".join(cells) + " |"


TABLE_HEAD = "| | SR | VSR | ISR | HSR | E | A_acc |\n|---|---:|---:|---:|---:|---:|---:|"


def markdown(r: dict, title: str = "") -> str:
    """The whole report: headline, counts, issues, per task, per template."""
    out = [f"# {title or 'V2A evaluation'}: split `{r['split']}`", "",
           f"{r['n']} instructions ({r['n_valid']} valid, {r['n_invalid']} invalid); "
           f"{r['predictions']['matched']} have a prediction. Rates in %, E is a ratio (1.00 best).", "",
           TABLE_HEAD, headline_row("this run", r), ""]
    out += _issues(r) + _per_task(r) + _per_template(r)
    return "\n".join(out) + "\n"


def _issues(r: dict) -> list:
    lines = ["## Prediction problems", ""]
    for kind, v in r["issues"].items():
        first = ", ".join(str(x["id"] if isinstance(x, dict) and x.get("id") else
                              (f"line {x['line']}" if isinstance(x, dict) else x)) for x in v["first"])
        lines.append(f"- {kind}: {v['count']}" + (f" (first: {first})" if v["count"] else ""))
    c = r["counts"]
    lines += ["", f"Valid instructions by outcome: {_fmt(c['status_valid'])}.",
              f"Invalid instructions by outcome: {_fmt(c['status_invalid'])}.",
              f"Engine errors on valid instructions: {_fmt(c['engine_errors']) or 'none'}.", ""]
    return lines


def _fmt(d: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in d.items())


def _per_task(r: dict) -> list:
    lines = ["## Per task (paper Figure 5)", "",
             "| id | task | valid n | VSR | invalid n | ISR | SR |", "|---:|---|---:|---:|---:|---:|---:|"]
    for t in r["per_task"]:
        lines.append(f"| {t['task_id']} | {t['task']} | {t['n_valid']} | {pct(t['VSR'])} | "
                     f"{t['n_invalid']} | {pct(t['ISR'])} | {pct(t['SR'])} |")
    return lines + [""]


def _per_template(r: dict) -> list:
    lines = ["## Per template", "", "| template | task | n | SR | valid n | VSR | invalid n | ISR |",
             "|---:|---|---:|---:|---:|---:|---:|---:|"]
    for t in r["per_template"]:
        lines.append(f"| {t['template_id']} | {t['task']} | {t['n']} | {pct(t['SR'])} | {t['n_valid']} | "
                     f"{pct(t['VSR'])} | {t['n_invalid']} | {pct(t['ISR'])} |")
    return lines + [""]


def write_text(path, text: str) -> None:
    atomic_write(path, text)


def plot(r: dict, path, title: str = "") -> None:
    """Per-task success rate, valid and invalid instructions side by side (Figure 5)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = r["per_task"]
    xs = range(len(rows))
    val = [100.0 * (t["VSR"] or 0.0) for t in rows]
    inv = [100.0 * (t["ISR"] or 0.0) for t in rows]
    fig, ax = plt.subplots(figsize=(12, 5.0), dpi=100)
    ax.bar([x - 0.2 for x in xs], val, 0.4, label="valid", color="#3b75af")
    ax.bar([x + 0.2 for x in xs], inv, 0.4, label="invalid", color="#ef8636")
    for x, t in zip(xs, rows):  # an empty group has no rate: say so rather than draw a 0
        for dx, n in ((-0.2, t["n_valid"]), (0.2, t["n_invalid"])):
            if n == 0:
                ax.text(x + dx, 1.0, "n/a", ha="center", va="bottom", fontsize=8, rotation=90, color="dimgray")
    ax.set_xticks(list(xs), [f"{t['task_id']} {t['task']}" for t in rows], rotation=60, ha="right",
                  fontsize=8)
    ax.set_ylabel("success rate [%]")
    ax.set_ylim(0, 105)
    ax.set_title(title or f"Success rate per task, split {r['split']} "
                 f"(SR {pct(r['SR'])}, VSR {pct(r['VSR'])}, ISR {pct(r['ISR'])}, HSR {pct(r['HSR'])})")
    save_figure(fig, path)


def save_figure(fig, path) -> None:
    """Legend, grid and layout of a per-task bar chart, then the PNG written atomically; the figure is closed."""
    import matplotlib.pyplot as plt
    fig.axes[0].legend(loc="upper right")
    fig.axes[0].grid(axis="y", alpha=0.3)
    fig.tight_layout()
    try:
        with atomic_path(path, ".png") as tmp:
            fig.savefig(tmp, format="png")  # an OSError here is atomic_path's V2AError naming the file
    finally:
        plt.close(fig)
