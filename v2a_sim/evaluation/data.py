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

from engine import scene as scene_mod
from engine.errors import V2AError
from engine.tokens import PLAN_MAX, TOKEN_MAX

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


def read_jsonl(path: Path, what: str, numbered: bool = False) -> list:
    """Every record of a JSONL file; V2AError naming the file and line when it is bad.

    A line nested too deep to parse is a bad line too (NaN is read; the field checks refuse it).
    ``numbered``: (line number, record) pairs."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise V2AError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise V2AError(f"{what} {path} is not UTF-8 text") from None
    out = []
    for k, line in enumerate(text.splitlines(), 1):
        if line.strip():
            rec = scene_mod.loads(line, f"{what} {path} line {k}")
            out.append((k, rec) if numbered else rec)
    return out


_SPLIT_CHARS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")


def split_name(split: str) -> str:
    """--split S: a plain folder name (letters, digits, _ and -), never a path."""
    if not split or len(split) > 64 or not _SPLIT_CHARS.issuperset(split):
        raise V2AError(f"--split must be a split name like test, got {split[:40]!r}")
    return split


def _bad(path, line: int, key: str, why: str) -> V2AError:
    return V2AError(f"{path} line {line}: field {key!r} {why}")


_DEFAULTS = {"id": "", "scene_index": 0, "task": "", "template_id": 0, "valid": True, "targets": [0],
             "params": {}, "gt_plan": ["INVALID"]}  # what an absent optional key is checked as


def check_instruction(r, path, line: int, n_objects: int | None = None, keys=INSTRUCTION_KEYS) -> None:
    """One instruction record: the ``keys`` (spec section 6's), each of its type when present."""
    if type(r) is not dict:
        raise V2AError(f"{path} line {line} is not a JSON object")
    missing = [key for key in keys if key not in r]
    if missing:
        raise V2AError(f"{path} line {line} lacks {', '.join(missing)}")
    r = {k: r.get(k, _DEFAULTS[k]) for k in INSTRUCTION_KEYS} | {k: v for k, v in r.items()
                                                                   if k not in INSTRUCTION_KEYS}
    if type(r["id"]) not in (str, int):
        raise _bad(path, line, "id", "must be a string or an integer")
    if type(r["scene_index"]) is not int or r["scene_index"] < 0:
        raise _bad(path, line, "scene_index", "must be a non-negative integer")
    if type(r["task"]) is not str:
        raise _bad(path, line, "task", "must be a task name")
    if type(r["template_id"]) not in (str, int):
        raise _bad(path, line, "template_id", "must be a string or an integer")
    if type(r["valid"]) is not bool:
        raise _bad(path, line, "valid", "must be true or false")
    tg = r["targets"]
    if type(tg) is not list or not tg or len(tg) > 2 or not all(type(i) is int and i >= 0 for i in tg) \
            or (n_objects is not None and max(tg) >= n_objects):
        raise _bad(path, line, "targets", "must be 1 or 2 object indices of the scene"
                   + (f" (0..{n_objects - 1})" if n_objects else ""))
    if type(r["params"]) is not dict or not all(type(v) in (str, int, bool) for v in r["params"].values()):
        raise _bad(path, line, "params", "must be a JSON object of strings or integers")
    gt = r["gt_plan"]
    if type(gt) is not list or not gt or not all(type(t) is str for t in gt):
        raise _bad(path, line, "gt_plan", "must be a non-empty list of plan tokens")
    if "instruction" in r and type(r["instruction"]) is not str:
        raise _bad(path, line, "instruction", "must be a string")


def load_split(data_dir, split: str, scenes: bool = True, keys=INSTRUCTION_KEYS) -> Split:
    """Read one split; ``scenes=False`` skips scenes.jsonl (baselines that never look).

    Every record is checked (scene records as the engine reads them); the first bad one is a
    V2AError naming the file, the line and the field."""
    root = Path(data_dir)
    if not root.is_dir():
        raise V2AError(f"no dataset directory {root}")
    folder = root / split_name(split)
    if not folder.is_dir():
        have = sorted(p.name for p in root.iterdir() if (p / "instructions.jsonl").is_file())
        raise V2AError(f"dataset {root} has no split {split!r}; it has: {', '.join(have) or 'none'}")
    by_index, sizes = {}, {}
    if scenes:
        path = folder / "scenes.jsonl"
        for k, r in read_jsonl(path, "scenes", numbered=True):
            idx = r.get("index", k - 1) if type(r) is dict else k - 1
            if type(idx) is not int or idx < 0:
                raise V2AError(f"{path} line {k}: field 'index' must be a non-negative integer")
            sizes[idx] = len(scene_mod.from_record(r, where=f"{path} line {k}: ", max_objects=scene_mod.MAX_OBJECTS))
            by_index[idx] = r
    path = folder / "instructions.jsonl"
    insts = []
    for k, r in read_jsonl(path, "instructions", numbered=True):
        n = None
        if scenes and type(r) is dict and type(r.get("scene_index")) is int:
            if r["scene_index"] not in sizes:
                raise V2AError(f"{path} line {k}: field 'scene_index' names scene {r['scene_index']}, "
                               f"which {folder / 'scenes.jsonl'} lacks")
            n = sizes[r["scene_index"]]
        check_instruction(r, path, k, n, keys)
        insts.append(r)
    return Split(split, by_index, insts, _meta(root))


def _meta(root: Path) -> dict:
    p = root / "dataset.json"
    if not p.is_file():
        return {}
    try:
        meta = scene_mod.read_json(p, "dataset file")
    except V2AError as exc:
        raise V2AError(str(exc)) from None
    if type(meta) is not dict:
        raise V2AError(f"{p} must hold a JSON object (seed, version, counts), not a list or a value")
    return meta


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
        return "" if len(plan) <= PLAN_MAX * TOKEN_MAX else "'plan' is too long"
    if not isinstance(plan, list):
        return f"'plan' is a list of tokens or a string, not {'missing' if plan is None else type(plan).__name__}"
    if not all(isinstance(t, str) for t in plan):
        return "'plan' holds a token that is not a string"
    if len(plan) > PLAN_MAX:
        return f"'plan' has {len(plan)} tokens; at most {PLAN_MAX} are read"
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
            yield k, scene_mod.loads(line, "line")
        except V2AError as exc:
            yield k, _Unreadable(str(exc).removeprefix("line "))


def write_predictions(path, rows) -> int:
    """Write ``{"id", "plan"}`` rows as JSONL, atomically (the folder must exist). Returns the count."""
    from v2a_sim.files import atomic_write
    lines = [json.dumps({"id": pid, "plan": list(plan)}) + "\n" for pid, plan in rows]
    atomic_write(path, "".join(lines))
    return len(lines)
