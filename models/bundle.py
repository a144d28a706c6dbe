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
    def from_state(cls, st: dict, where: str = "checkpoint") -> Bundle:
        """A Bundle from a checkpoint's dict; every entry is checked first (V2AError naming it)."""
        _check_state(st, where)
        out = TokenVocab(st["out"]) if st["kind"] == "neuro_symbolic" else PlanSpace(st["out"])
        try:
            feat = features.Featurizer.from_dict(st["features"])
            b = cls(st["kind"], st["config"], WordVocab(st["words"]), out, feat)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            raise V2AError(f"{where}: entry 'config' or 'features' does not build a {st['kind']} model "
                           f"({type(exc).__name__}: {_first_line(exc)})") from None
        try:
            b.net.load_state_dict(st["weights"])
        except (RuntimeError, KeyError, TypeError, ValueError) as exc:
            raise V2AError(f"{where}: entry 'weights' does not fit the model its config describes "
                           f"({_first_line(exc)})") from None
        b.info = st.get("info", {})
        return b


CONFIG_INTS = {"emb": (1, 4096), "hidden": (1, 4096), "proj": (1, 4096), "max_len": (1, 1024),
               "max_objects": (1, 64)}


def _first_line(exc) -> str:
    lines = str(exc).strip().splitlines()
    return lines[0][:200] if lines else type(exc).__name__


def _check_state(st, where: str) -> None:
    """The checkpoint boundary: the format tag, then each entry's type and range."""
    if not isinstance(st, dict) or st.get("format") != FORMAT:
        raise V2AError(f"{where} is not a v2a model checkpoint (format {FORMAT!r})")
    missing = [k for k in ("kind", "config", "words", "out", "features", "weights") if k not in st]
    if missing:
        raise V2AError(f"{where} lacks entry {', '.join(missing)}")
    if st["kind"] not in KINDS:
        raise V2AError(f"{where}: entry 'kind' must be one of {', '.join(KINDS)}, not {str(st['kind'])[:40]!r}")
    cfg = st["config"]
    if not isinstance(cfg, dict):
        raise V2AError(f"{where}: entry 'config' must be a dict")
    for key, (lo, hi) in CONFIG_INTS.items():
        v = cfg.get(key)
        if key == "proj" and st["kind"] != "mam" and v is None:
            continue
        if type(v) is not int or not lo <= v <= hi:
            raise V2AError(f"{where}: entry 'config' field {key!r} must be an integer in {lo}..{hi}")
    if cfg.get("scene_source", "gt") not in features.SOURCES:
        raise V2AError(f"{where}: entry 'config' field 'scene_source' must be one of {', '.join(features.SOURCES)}")
    if not isinstance(st["words"], list) or not all(isinstance(w, str) for w in st["words"]) or not st["words"]:
        raise V2AError(f"{where}: entry 'words' must be a non-empty list of strings")
    out = st["out"]
    if st["kind"] == "neuro_symbolic":
        if not isinstance(out, list) or not out or not all(isinstance(t, str) for t in out):
            raise V2AError(f"{where}: entry 'out' must be a non-empty list of program tokens")
    elif type(out) is not int or not 1 <= out <= 64:
        raise V2AError(f"{where}: entry 'out' must be the number of object slots (1..64)")
    vals = st["features"].get("values") if isinstance(st["features"], dict) else None
    if not isinstance(vals, dict) or set(vals) != set(features.CATEGORICAL) \
            or not all(isinstance(v, list) and all(isinstance(x, str) for x in v) for v in vals.values()):
        raise V2AError(f"{where}: entry 'features' must hold 'values': attribute -> list of strings "
                       f"for {', '.join(features.CATEGORICAL)}")
    w = st["weights"]
    if not isinstance(w, dict) or not all(isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in w.items()):
        raise V2AError(f"{where}: entry 'weights' must map parameter names to tensors")
    if "info" in st and not isinstance(st["info"], dict):
        raise V2AError(f"{where}: entry 'info' must be a dict")


def save(bundle: Bundle, path, extra: dict | None = None) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)  # written after training: never fail on the folder
    with atomic_path(path, ".pt") as tmp:
        torch.save(bundle.to_state(extra), tmp)


def load(path) -> Bundle:
    """Read a checkpoint (``weights_only``: no pickled code runs); V2AError of one line otherwise."""
    import warnings
    if not Path(path).is_file():
        raise V2AError(f"no checkpoint {path}")
    try:
        with warnings.catch_warnings():  # torch warns on some bad files before it raises: one line only
            warnings.simplefilter("ignore")
            st = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a file torch cannot read as a safe checkpoint
        raise V2AError(f"cannot read checkpoint {path}: {_first_line(exc)}") from None
    return Bundle.from_state(st, f"checkpoint {path}")
