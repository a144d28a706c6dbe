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
# The grammar's bounds: an index is 1..INDEX_DIGITS ASCII digits (no leading zero), a token at most
# TOKEN_MAX characters, a plan at most PLAN_MAX tokens. Every reader of plans (check, rollout,
# evaluate, the environment) goes through parse_token / split, so they agree on what parses.
INDEX_DIGITS = 4
TOKEN_MAX = 32
PLAN_MAX = 10_000


def _show(tok: str) -> str:
    """A token as an error message quotes it: repr, cut to 40 characters."""
    r = repr(tok)
    return r if len(r) <= 40 else r[:36] + "...'"


def index_of(tail: str):
    """The object index an indexed token's tail spells (ASCII digits only), else None."""
    if 0 < len(tail) <= INDEX_DIGITS and tail.isascii() and tail.isdigit() and (tail == "0" or tail[0] != "0"):
        return int(tail)
    return None


def vocabulary(n_objects: int) -> tuple:
    """Every token valid in a scene of n objects, INVALID last."""
    idx = [f"{h}::{i}" for h in ("avoid", "move") for i in range(n_objects)]
    return tuple(sorted(_FIXED)) + tuple(idx) + (INVALID,)


def parse_token(tok, position: int = 0, n_objects: int | None = None) -> tuple:
    """One token to (op, arg); ParseError naming the token and its position."""
    if type(tok) is not str:
        kind = "null" if tok is None else type(tok).__name__  # never str(tok): it may nest 1000 deep
        raise ParseError(f"token {position} is {kind}, not a string", f"<{kind}>", position)
    hit = _FIXED.get(tok)
    if hit is not None:
        return hit
    if len(tok) > TOKEN_MAX:
        raise ParseError(f"token {position} {_show(tok)} is longer than {TOKEN_MAX} characters; "
                         f"valid forms: {', '.join(FORMS)}", tok[:TOKEN_MAX], position)
    head, sep, tail = tok.partition("::")
    i = index_of(tail) if sep and head in _INDEXED else None
    if i is not None:
        if n_objects is not None and i >= n_objects:
            raise ParseError(f"token {position} {tok!r}: object {i} is out of range "
                             f"(the scene has {n_objects} objects, 0..{n_objects - 1})", tok, position)
        return (_INDEXED[head], i)
    if tok == INVALID:
        raise ParseError(f"token {position} {tok!r}: INVALID may only be the whole plan", tok, position)
    raise ParseError(f"token {position} {_show(tok)} is not a plan token; valid forms: {', '.join(FORMS)}",
                     tok, position)


def split(plan) -> list:
    """A plan as given (JSON list, JSON text or space-separated string) to a token list."""
    if isinstance(plan, str):
        text = plan.strip()
        if text.startswith("["):
            try:
                plan = json.loads(text)
            except RecursionError:
                raise ParseError("plan is not a JSON list: it is nested too deeply") from None
            except ValueError as exc:
                raise ParseError(f"plan is not a JSON list: {exc}") from None
        else:
            plan = text.split()
            if len(plan) > PLAN_MAX:
                raise ParseError(f"the plan has {len(plan)} tokens; at most {PLAN_MAX} are read")
            return plan
    if not isinstance(plan, (list, tuple)):
        raise ParseError(f"a plan is a list of tokens, not {type(plan).__name__}")
    if len(plan) > PLAN_MAX:
        raise ParseError(f"the plan has {len(plan)} tokens; at most {PLAN_MAX} are read")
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
