"""Regenerate the README's result tables from ``results/*/summary.json`` (``--check``: only say if stale).

    python tools/readme_tables.py            # rewrite README.md and docs/*.md blocks in place
    python tools/readme_tables.py --check    # exit 1 when a block differs from its summary
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from v2a_sim.files import atomic_write  # after the checkout is on the path
from v2a_sim.reproduce import readme


def documents() -> list:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    results = ROOT / "results"
    bad = []
    for doc in documents():
        if a.check:
            bad += [f"{doc.name}: {run}/{table}" for run, table in readme.stale(doc, results)]
        else:
            text = doc.read_text()
            new = readme.regenerate(text, results)
            if new != text:
                atomic_write(doc, new)
                print(f"updated {doc.relative_to(ROOT)}")
    if bad:
        print("stale result tables (run python tools/readme_tables.py):", ", ".join(bad))
        return 1
    return 0


if __name__ == "__main__":
    from engine.errors import V2AError
    try:
        sys.exit(main())
    except V2AError as exc:
        print(f"readme_tables: error: {exc}", file=sys.stderr)
        sys.exit(2)
