"""The plan language (spec section 2): tokens, parsing, formatting."""
from __future__ import annotations

import json

from .errors import ParseError

DIRS = ("left", "right", "front", "behind")
GRIPS = ("soft", "hard", "attach")
PROPERTIES = ("weight", "stiffness", "roughness", "elasticity")
BARE = ("release", "open", "close", "shake", "rotate", "flip", "press_button", "fill")
INVALID = "INVALID"

# token -> (op, arg) for every token that takes no object index
_FIXED = {"move::up": ("move_up", None), "move::down": ("move_down", None)}
_FIXED.update({f"move::{d}": ("move_dir", d) for d in DIRS})
_FIXED.update({f"grasp::{g}": ("grasp", g) for g in GRIPS})
_FIXED.update({f"measure::{p}": ("measure", p) for p in PROPERTIES})
_FIXED.update({b: (b, None) for b in BARE})
_INDEXED = {"avoid": "avoid", "move": "move_to"}
FORMS = sorted(_FIXED) + ["avoid::<i>", "move::<i>", INVALID]


def vocabulary(n_objects: int) -> tuple:
    """Every token valid in a scene of n objects, INVALID last."""
    idx = [f"{h}::{i}" for h in ("avoid", "move") for i in range(n_objects)]
    return tuple(sorted(_FIXED)) + tuple(idx) + (INVALID,)


def parse_token(tok, position: int = 0, n_objects: int | None = None) -> tuple:
    """One token to (op, arg); ParseError naming the token and its position."""
    if not isinstance(tok, str):
        raise ParseError(f"token {position} is {type(tok).__name__}, not a string", str(tok), position)
    hit = _FIXED.get(tok)
    if hit is not None:
        return hit
    head, sep, tail = tok.partition("::")
    if sep and head in _INDEXED and tail.isdigit() and (tail == "0" or not tail.startswith("0")):
        i = int(tail)
        if n_objects is not None and i >= n_objects:
            raise ParseError(f"token {position} {tok!r}: object {i} is out of range "
                             f"(the scene has {n_objects} objects, 0..{n_objects - 1})", tok, position)
        return (_INDEXED[head], i)
    if tok == INVALID:
        raise ParseError(f"token {position} {tok!r}: INVALID may only be the whole plan", tok, position)
    raise ParseError(f"token {position} {tok!r} is not a plan token; valid forms: {', '.join(FORMS)}",
                     tok, position)


def split(plan) -> list:
    """A plan as given (JSON list, JSON text or space-separated string) to a token list."""
    if isinstance(plan, str):
        text = plan.strip()
        if text.startswith("["):
            try:
                plan = json.loads(text)
            except ValueError as exc:
                raise ParseError(f"plan is not a JSON list: {exc}") from None
        else:
            return text.split()
    if not isinstance(plan, (list, tuple)):
        raise ParseError(f"a plan is a list of tokens, not {type(plan).__name__}")
    return list(plan)


def parse(plan, n_objects: int | None = None) -> tuple:
    """Parse a whole plan. Returns () for the plan ``INVALID``."""
    toks = split(plan)
    if toks == [INVALID]:
        return ()
    if not toks:
        raise ParseError("the plan is empty; write INVALID for an impossible instruction")
    return tuple(parse_token(t, k, n_objects) for k, t in enumerate(toks))


def is_invalid(plan) -> bool:
    try:
        return split(plan) == [INVALID]
    except ParseError:
        return False


def fmt(op: str, arg) -> str:
    """(op, arg) back to its token."""
    if op == "move_to":
        return f"move::{arg}"
    if op == "avoid":
        return f"avoid::{arg}"
    if op == "move_up":
        return "move::up"
    if op == "move_down":
        return "move::down"
    if op == "move_dir":
        return f"move::{arg}"
    if op in ("grasp", "measure"):
        return f"{op}::{arg}"
    return op
