"""Published tables come from committed run summaries: a README block that differs from its summary fails."""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from v2a_sim.reproduce import readme

ROOT = Path(__file__).resolve().parent.parent


def test_every_generated_block_matches_its_summary():
    sys.path.insert(0, str(ROOT / "tools"))
    import readme_tables
    docs = readme_tables.documents()
    stale = [(d.name, *b) for d in docs for b in readme.stale(d, ROOT / "results")]
    assert stale == [], "run python tools/readme_tables.py"


def test_a_changed_figure_is_caught(tmp_path):
    runs = sorted((ROOT / "results").glob("*/summary.json"))
    if not runs:
        pytest.skip("no committed results/ summary yet")
    run = runs[0].parent.name
    shutil.copytree(ROOT / "results", tmp_path / "results")
    doc = tmp_path / "README.md"
    doc.write_text(f"x\n<!-- results:{run}:dataset -->\nold\n<!-- /results -->\n")
    assert readme.stale(doc, tmp_path / "results") == [(run, "dataset")]
    doc.write_text(readme.regenerate(doc.read_text(), tmp_path / "results"))
    assert readme.stale(doc, tmp_path / "results") == []
    s = json.loads((tmp_path / "results" / run / "summary.json").read_text())
    s["stages"]["generate"]["figures"]["counts"]["test"]["valid"] += 1
    (tmp_path / "results" / run / "summary.json").write_text(json.dumps(s))
    assert readme.stale(doc, tmp_path / "results") == [(run, "dataset")]
