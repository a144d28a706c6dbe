"""Training configurations (registry by name) and the checkpoint format.

A checkpoint is one ``torch.save`` dict of plain types and tensors, loaded with
``weights_only=True``: {"format", "config", "vocab", "seg", "attr", "log"}.
It is written to a temporary file and moved into place (``os.replace``).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

from engine.errors import V2AError
from v2a_sim.files import atomic_path

FORMAT = "v2a-vision-1"


@dataclass(frozen=True)
class Config:
    seg_width: int = 16
    attr_width: int = 32
    crop: int = 64
    seg_epochs: int = 12
    attr_epochs: int = 20
    seg_batch: int = 8
    attr_batch: int = 64
    seg_lr: float = 2e-3
    attr_lr: float = 1e-3
    seed: int = 0
    train_limit: int | None = None  # scenes of train used (None: all rendered)
    detector_samples: bool = True  # also train attributes on the SegNet's own masks
    threads: int = 1  # 1 beats 2 on a shared 2-core machine (measured: 2-4x)


CONFIGS = {
    # <= 15 min on the shared 2-core machine: 600 train scenes at 240x160 (the run reported,
    # 10 min 21 s; 300 scenes x 8 + 8 epochs took 11 min 44 s and scored 5 points lower).
    "short": Config(seg_epochs=5, attr_epochs=6, train_limit=600),
    # <= 60 min on the 2-core machine: ~600 train scenes at 240x160.
    "small": Config(seg_epochs=15, attr_epochs=20, train_limit=600),
    # 1,500 train scenes at 240x160 (more scenes beat more epochs at an equal budget: short vs.
    # the 300-scene run). Measured: 33 min of CPU (one thread), 65.7 min wall on the 2-core
    # machine while others' jobs kept the load at 4-6 (docs/vision.md); test 90.8 %.
    "medium": Config(seg_epochs=10, attr_epochs=8, train_limit=1500),
    # The full configuration: the original ResNet-34 width, 480x320 renders, all train scenes.
    "full": Config(seg_width=32, attr_width=64, crop=96, seg_epochs=40, attr_epochs=40),
    # Seconds, for tests.
    "tiny": Config(seg_width=8, attr_width=8, crop=32, seg_epochs=3, attr_epochs=3, seg_batch=4,
                   attr_batch=16, seg_lr=5e-3, attr_lr=3e-3),
}


def get(name: str, **overrides) -> Config:
    if name not in CONFIGS:
        raise V2AError(f"unknown vision config {name!r} (choose from {', '.join(CONFIGS)})")
    return replace(CONFIGS[name], **{k: v for k, v in overrides.items() if v is not None})


def save(path, payload: dict) -> None:
    import torch
    Path(path).parent.mkdir(parents=True, exist_ok=True)  # after hours of training: never fail on the folder
    with atomic_path(path, ".pt") as tmp:
        torch.save(payload, tmp)


def load(path) -> dict:
    import torch
    path = Path(path)
    if not path.is_file():
        raise V2AError(f"no checkpoint at {path}")
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # unpickling errors vary by torch version
        raise V2AError(f"{path} is not a vision checkpoint: {str(exc).splitlines()[0][:200]}") from None
    if not isinstance(ck, dict) or ck.get("format") != FORMAT:
        raise V2AError(f"{path} is not a vision checkpoint (format {FORMAT})")
    return ck


def as_dict(cfg: Config) -> dict:
    return asdict(cfg)


def from_dict(d: dict) -> Config:
    return Config(**d)
