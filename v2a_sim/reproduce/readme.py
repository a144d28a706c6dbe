"""README tables generated from committed run summaries, so published figures cannot go stale.

A block in a Markdown file

    <!-- results:medium:table6 -->
    ...generated...
    <!-- /results -->

holds table ``table6`` of ``results/medium/summary.json`` and the line that says which run made it.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

from engine.errors import V2AError

from .summary import TABLES, provenance

BLOCK = re.compile(r"^(<!-- results:([\w.-]+):(\w+) -->\n)(.*?)^(<!-- /results -->)", re.S | re.M)


def render(run: str, table: str, results: Path) -> str:
    path = results / run / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise V2AError(f"cannot read {path}: {exc}") from None
    if table not in TABLES:
        raise V2AError(f"unknown table {table!r} in a results block; valid: {', '.join(TABLES)}")
    return f"{TABLES[table](summary)}\n\n*{provenance(summary)}*\n"


def regenerate(text: str, results: Path) -> str:
    return BLOCK.sub(lambda m: m.group(1) + render(m.group(2), m.group(3), results) + m.group(5), text)


def stale(path: Path, results: Path) -> list:
    """The (run, table) blocks of ``path`` whose text differs from what the summaries give."""
    text = path.read_text()
    return [(m.group(2), m.group(3)) for m in BLOCK.finditer(text)
            if m.group(4) != render(m.group(2), m.group(3), results)]
