"""Reading a dataset split and a predictions file for evaluation.

Dataset layout (spec section 6): ``DIR/<split>/scenes.jsonl`` (one scene record
a line, with its ``index``), ``DIR/<split>/instructions.jsonl`` and
``DIR/dataset.json``. A file that cannot be read, or a record that is not what
the layout promises, is bad input: :class:`engine.errors.V2AError`, one line.

Predictions are JSONL of ``{"id": ..., "plan": [...]}`` (``plan`` may also be
one space-separated string). A bad *prediction* is never an error here: it is
recorded in :class:`Predictions` and judged a failure by the metrics.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

from engine.errors import V2AError

INSTRUCTION_KEYS = ("id", "scene_index", "task", "template_id", "valid", "targets", "params", "gt_plan")


class Split(NamedTuple):
    name: str
    scenes: dict  # scene index -> scene record (dict, as read)
    instructions: list  # instruction records (dicts), file order
    meta: dict  # dataset.json ({} when absent)


class Predictions(NamedTuple):
    plans: dict  # id -> (line, plan as written: list or str, or None when malformed); first wins
    duplicates: list  # ids seen more than once (each listed once, file order)
    malformed: list  # (line, id or None, reason) of lines that are no usable {"id", "plan"}
    lines: int  # non-blank lines read


def read_jsonl(path: Path, what: str) -> list:
    """Every record of a JSONL file; V2AError naming the file and line when it is bad."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise V2AError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise V2AError(f"{what} {path} is not UTF-8 text") from None
    out = []
    for k, line in enumerate(text.splitlines(), 1):
        if line.strip():
            try:
                out.append(json.loads(line))
            except ValueError as exc:
                raise V2AError(f"{what} {path} line {k} is not JSON: {exc}") from None
    return out


def load_split(data_dir, split: str, scenes: bool = True) -> Split:
    """Read one split; ``scenes=False`` skips scenes.jsonl (baselines that never look)."""
    root = Path(data_dir)
    if not root.is_dir():
        raise V2AError(f"no dataset directory {root}")
    folder = root / split
    if not folder.is_dir():
        have = sorted(p.name for p in root.iterdir() if (p / "instructions.jsonl").is_file())
        raise V2AError(f"dataset {root} has no split {split!r}; it has: {', '.join(have) or 'none'}")
    insts = read_jsonl(folder / "instructions.jsonl", "instructions")
    for k, r in enumerate(insts, 1):
        missing = [key for key in INSTRUCTION_KEYS if not isinstance(r, dict) or key not in r]
        if missing:
            raise V2AError(f"{folder / 'instructions.jsonl'} record {k} lacks {', '.join(missing)}")
    recs = read_jsonl(folder / "scenes.jsonl", "scenes") if scenes else []
    by_index = {}
    for k, r in enumerate(recs):
        by_index[r.get("index", k) if isinstance(r, dict) else k] = r
    return Split(split, by_index, insts, _meta(root))


def _meta(root: Path) -> dict:
    p = root / "dataset.json"
    if not p.is_file():
        return {}
    try:
        meta = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise V2AError(f"cannot read {p}: {exc}") from None
    return meta if isinstance(meta, dict) else {}


def parse_predictions(records) -> Predictions:
    """Predictions from parsed JSON values (or ``(line, error)`` pairs for unreadable lines)."""
    plans, dups, seen_dup, bad = {}, [], set(), []
    n = 0
    for line, rec in records:
        n += 1
        pid = _record_id(rec)
        reason = _record_problem(rec) if pid is not None else _no_id(rec)
        if pid is not None and pid in plans:
            if pid not in seen_dup:
                seen_dup.add(pid)
                dups.append(pid)
            continue
        if reason:
            bad.append((line, pid, reason))
        if pid is not None:
            plans[pid] = (line, None if reason else rec["plan"])
    return Predictions(plans, dups, bad, n)


def _record_id(rec):
    if isinstance(rec, dict) and isinstance(rec.get("id"), (str, int)) and not isinstance(rec["id"], bool):
        return str(rec["id"])
    return None


def _no_id(rec) -> str:
    if isinstance(rec, _Unreadable):
        return rec.reason
    if not isinstance(rec, dict):
        return f"a prediction is a JSON object, not {type(rec).__name__}"
    return "no 'id' (a string)"


def _record_problem(rec: dict) -> str:
    """Why a record that has an id is no usable prediction ("" when it is)."""
    plan = rec.get("plan")
    if isinstance(plan, str):
        return ""
    if not isinstance(plan, list):
        return f"'plan' is a list of tokens or a string, not {'missing' if plan is None else type(plan).__name__}"
    if not all(isinstance(t, str) for t in plan):
        return "'plan' holds a token that is not a string"
    return ""


class _Unreadable(NamedTuple):
    reason: str


def load_predictions(path) -> Predictions:
    """Read a predictions JSONL file; only an unreadable *file* is an error."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise V2AError(f"cannot read predictions {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise V2AError(f"predictions {path} is not UTF-8 text") from None
    return parse_predictions(_lines(text))


def _lines(text: str):
    for k, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            yield k, json.loads(line)
        except ValueError as exc:
            yield k, _Unreadable(f"not JSON: {exc}")


def write_predictions(path, rows) -> int:
    """Write ``{"id", "plan"}`` rows as JSONL, atomically. Returns the count."""
    import os
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    n = 0
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            for pid, plan in rows:
                f.write(json.dumps({"id": pid, "plan": list(plan)}) + "\n")
                n += 1
        os.replace(tmp, path)
    except OSError as exc:
        raise V2AError(f"cannot write {path}: {exc.strerror or exc}") from None
    return n
