"""Vocabularies: instruction words, plan tokens (with object slots), program tokens.

Everything here is plain data (lists of strings, ints) so a checkpoint can store
it as JSON and load it with ``torch.load(..., weights_only=True)``.

Plan token space (shared by the Text LSTM and MAM)::

    0 <pad>  1 <eos>  2 <bos>  3.. the engine's fixed tokens  INVALID
    then move::0 .. move::M-1, then avoid::0 .. avoid::M-1   (M = max objects)

MAM scores the object slots with a pointer over the scene encoder's outputs;
the Text LSTM treats them as ordinary words (it never sees the scene).
"""
from __future__ import annotations

import re
from collections import Counter

from engine import tokens as tok_mod

PAD, EOS, BOS, UNK = 0, 1, 2, 3
_WORD = re.compile(r"[a-z0-9]+")


def words(text: str) -> list:
    """Lower-cased alphanumeric words of an instruction (punctuation dropped)."""
    return _WORD.findall(text.lower())


class WordVocab:
    """Instruction words -> ids; 0 pad, 1 eos, 2 bos, 3 unknown."""

    def __init__(self, itos: list):
        self.itos = list(itos)
        self.stoi = {w: i for i, w in enumerate(self.itos)}

    @classmethod
    def build(cls, texts, min_count: int = 1) -> WordVocab:
        c = Counter(w for t in texts for w in words(t))
        kept = sorted(w for w, n in c.items() if n >= min_count)
        return cls(["<pad>", "<eos>", "<bos>", "<unk>"] + kept)

    def encode(self, text: str) -> list:
        return [self.stoi.get(w, UNK) for w in words(text)] or [UNK]

    def __len__(self) -> int:
        return len(self.itos)


class PlanSpace:
    """Plan tokens <-> ids, with ``max_objects`` move/avoid slots."""

    def __init__(self, max_objects: int = 10):
        self.max_objects = int(max_objects)
        fixed = [t for t in tok_mod.vocabulary(0) if t != tok_mod.INVALID]
        self.itos = ["<pad>", "<eos>", "<bos>"] + fixed + [tok_mod.INVALID]
        self.n_fixed = len(self.itos)  # ids below this are not object slots
        self.itos += [f"move::{i}" for i in range(self.max_objects)]
        self.itos += [f"avoid::{i}" for i in range(self.max_objects)]
        self.stoi = {t: i for i, t in enumerate(self.itos)}
        self.invalid = self.stoi[tok_mod.INVALID]

    def __len__(self) -> int:
        return len(self.itos)

    def move_id(self, i: int) -> int:
        return self.n_fixed + i

    def avoid_id(self, i: int) -> int:
        return self.n_fixed + self.max_objects + i

    def object_of(self, tid: int) -> int:
        """Object index of an object slot id, -1 for any other id."""
        if tid < self.n_fixed:
            return -1
        return (tid - self.n_fixed) % self.max_objects

    def encode(self, plan: list) -> list:
        """Plan tokens -> ids ending with <eos>; KeyError for a token out of range."""
        return [self.stoi[t] for t in plan] + [EOS]

    def decode(self, ids) -> list:
        return _until_eos(self.itos, ids)


# ---------------------------------------------------------------- programs
def program_tokens(program: list) -> list:
    """A CLEVR-style program (dataset schema) as postfix tokens.

    Inputs are implied by a stack machine: ``scene`` pushes, ``filter_*``,
    ``unique`` and ``relate`` pop one and push, a task node pops its targets.
    A node with side inputs is one token ``function:side1:side2``.
    """
    return [":".join([n["function"], *map(str, n.get("side_inputs", []))]) for n in program]


def program_from_tokens(toks: list, arity) -> list:
    """Postfix tokens back to program nodes; ValueError when the stack does not add up.

    ``arity(function)`` gives the number of targets of a task node (None: not a task).
    """
    prog, stack = [], []
    for t in toks:
        fn, *side = t.split(":")
        k = len(prog)
        if fn == "scene":
            ins = []
        elif fn.startswith("filter_") or fn in ("unique", "relate"):
            if not stack:
                raise ValueError(f"{fn} with an empty stack")
            ins = [stack.pop()]
        else:
            n = arity(fn)
            if n is None or len(stack) < n:
                raise ValueError(f"task node {fn!r} lacks inputs")
            ins = stack[len(stack) - n:]
            del stack[len(stack) - n:]
        prog.append({"function": fn, "inputs": ins, "side_inputs": side})
        stack.append(k)
    if len(stack) != 1:
        raise ValueError("a program must reduce to one task node")
    return prog


class TokenVocab:
    """Output tokens of a seq2seq that are plain strings (program tokens)."""

    def __init__(self, itos: list):
        self.itos = list(itos)
        self.stoi = {t: i for i, t in enumerate(self.itos)}

    @classmethod
    def build(cls, seqs) -> TokenVocab:
        return cls(["<pad>", "<eos>", "<bos>", "<unk>"] + sorted({t for s in seqs for t in s}))

    def __len__(self) -> int:
        return len(self.itos)

    def encode(self, toks: list) -> list:
        return [self.stoi.get(t, UNK) for t in toks] + [EOS]

    def decode(self, ids) -> list:
        return _until_eos(self.itos, ids)


def _until_eos(itos, ids) -> list:
    """Ids to their strings, stopping before the first <eos>."""
    out = []
    for i in ids:
        if i == EOS:
            break
        out.append(itos[i])
    return out
