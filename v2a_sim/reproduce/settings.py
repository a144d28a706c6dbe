"""What a preset runs: sizes, seeds and the training configurations of each stage."""
from __future__ import annotations

from dataclasses import dataclass

from engine.errors import V2AError, choices


@dataclass(frozen=True)
class Settings:
    preset: str
    seed: int
    model_config: str          # models/configs.py name for Text LSTM, MAM, neuro-symbolic
    mam_seeds: tuple           # MAM is trained once per seed, reported as mean and spread
    vision_config: str         # v2a vision train --config
    render_size: tuple         # (width, height) of the rendered training images
    compare_limit: int | None  # valid instructions per split rolled out by v2a compare (None: all)
    eval_splits: tuple = ("test", "benchmark")

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.__dict__.items()}


PRESETS = {
    "small": Settings("small", 0, "tiny", (0, 1, 2), "tiny", (120, 80), None),
    "medium": Settings("medium", 0, "small", (0, 1, 2), "small", (240, 160), None),
    "paper": Settings("paper", 0, "paper_small", (0, 1, 2), "medium", (240, 160), 1000),
}


def get(preset: str, seed: int | None = None) -> Settings:
    if preset not in PRESETS:
        raise V2AError(f"unknown preset {preset!r}; valid: {choices(PRESETS)}")
    s = PRESETS[preset]
    return s if seed is None else Settings(**{**s.__dict__, "seed": seed})
