"""A trained model with everything it needs to read inputs: vocabularies, featurizer, net.

``KINDS`` is the registry of model kinds. A checkpoint is a plain dict of
JSON-able values and tensors (``to_state``), written atomically and read with
``torch.load(..., weights_only=True)``.
"""
from __future__ import annotations

from pathlib import Path

import torch

from engine.errors import V2AError
from v2a_sim.files import atomic_path

from . import decode, features, nets, symbolic
from .vocab import PlanSpace, TokenVocab, WordVocab, program_tokens

KINDS = ("text_lstm", "mam", "neuro_symbolic")
FORMAT = "v2a-model/1"


class Bundle:
    def __init__(self, kind: str, config: dict, words: WordVocab, out, feat: features.Featurizer):
        if kind not in KINDS:
            raise V2AError(f"unknown model {kind!r}; valid: {', '.join(KINDS)}")
        self.kind, self.config, self.words, self.out, self.feat = kind, dict(config), words, out, feat
        self.source = features.SOURCES[config.get("scene_source", "gt")](feat)
        e, h = config["emb"], config["hidden"]
        if kind == "mam":
            self.net = nets.MAM(len(words), out, feat.dim, e, h, config["proj"])
        else:
            self.net = nets.TextSeq2Seq(len(words), len(out), e, h)
        self.mask = decode.grammar(out.invalid if isinstance(out, PlanSpace) else None)

    @classmethod
    def new(cls, kind: str, config: dict, train_texts, train_programs=None) -> Bundle:
        words = WordVocab.build(train_texts)
        if kind == "neuro_symbolic":
            out = TokenVocab.build(program_tokens(p) for p in train_programs)
        else:
            out = PlanSpace(config["max_objects"])
        return cls(kind, config, words, out, features.Featurizer())

    # ------------------------------------------------------------ inputs
    def encode(self, item, with_target: bool = True) -> tuple:
        text = self.words.encode(item.q["instruction"])
        scene = self.source(item.scene)
        if not with_target:
            return text, scene, None
        if self.kind == "neuro_symbolic":
            return text, scene, self.out.encode(program_tokens(item.q["program"]))
        return text, scene, self.out.encode(item.q["gt_plan"])

    def plans(self, ids: torch.Tensor, items: list, cache: dict) -> list:
        """Decoded id rows -> plan token lists (the neuro-symbolic kind executes and plans)."""
        rows = [self.out.decode(r.tolist()) for r in ids]
        if self.kind != "neuro_symbolic":
            return [r or ["INVALID"] for r in rows]
        return [symbolic.plan_from_tokens(r, it.scene, cache) for r, it in zip(rows, items)]

    def slots(self):
        """Object slots for factored greedy decoding (``config["factored"]``), else None."""
        if not isinstance(self.out, PlanSpace) or not self.config.get("factored", True):
            return None
        return (self.out.n_fixed, self.out.max_objects, 2)

    def predict(self, items: list, batch_size: int = 128) -> list:
        from .data import batches
        self.net.eval()
        out, cache = [], {}
        with torch.no_grad():
            for b in batches(items, lambda it: self.encode(it, False), batch_size, scene_dim=self.feat.dim):
                ids, _ = decode.run(self.net, b, self.mask, self.config["max_len"], slots=self.slots())
                out += self.plans(ids, b.items, cache)
        return out

    # ------------------------------------------------------------ files
    def to_state(self, extra: dict | None = None) -> dict:
        return {"format": FORMAT, "kind": self.kind, "config": self.config, "words": self.words.itos,
                "out": self.out.itos if isinstance(self.out, TokenVocab) else self.out.max_objects,
                "features": self.feat.to_dict(), "weights": self.net.state_dict(), "info": extra or {}}

    @classmethod
    def from_state(cls, st: dict) -> Bundle:
        if not isinstance(st, dict) or st.get("format") != FORMAT:
            raise V2AError("not a v2a model checkpoint")
        out = TokenVocab(st["out"]) if st["kind"] == "neuro_symbolic" else PlanSpace(st["out"])
        b = cls(st["kind"], st["config"], WordVocab(st["words"]), out,
                features.Featurizer.from_dict(st["features"]))
        b.net.load_state_dict(st["weights"])
        b.info = st.get("info", {})
        return b


def save(bundle: Bundle, path, extra: dict | None = None) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)  # written after training: never fail on the folder
    with atomic_path(path, ".pt") as tmp:
        torch.save(bundle.to_state(extra), tmp)


def load(path) -> Bundle:
    try:
        st = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise V2AError(f"no checkpoint {path}") from None
    except Exception as exc:  # a file torch cannot read as a safe checkpoint
        raise V2AError(f"cannot read checkpoint {path}: {str(exc).splitlines()[0]}") from None
    return Bundle.from_state(st)
