"""A run's folders and the in-process ``v2a`` call every stage goes through."""
from __future__ import annotations

import contextlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

from engine.errors import V2AError

from .settings import Settings


@dataclass(frozen=True)
class Context:
    settings: Settings
    out: Path        # results/NAME: small summaries, committed
    work: Path       # datasets, checkpoints, predictions: large, never committed
    workers: int = 1
    commands: list = field(default_factory=list)  # the v2a commands of the stage running now

    @property
    def data(self) -> Path:
        return self.work / "data"

    @property
    def preds(self) -> Path:
        return self._dir(self.work / "predictions")

    @property
    def ckpt(self) -> Path:
        return self._dir(self.work / "checkpoints")

    def stage_dir(self, name: str) -> Path:
        return self._dir(self.out / name)

    @staticmethod
    def _dir(p: Path) -> Path:
        p.mkdir(parents=True, exist_ok=True)
        return p

    def v2a(self, *args) -> dict | str:
        """Run one ``v2a`` command in this process; its JSON answer (or its text when it prints none).

        A failing command stops the stage with the command line and its own error message."""
        from v2a_sim.cli import main
        argv = [str(a) for a in args]
        self.commands.append("v2a " + " ".join(argv))
        buf, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(_Tee(err)):
            rc = main(argv)
        if rc:
            last = err.getvalue().strip().splitlines()[-1:] or ["(no message)"]
            raise V2AError(f"stage command failed (exit {rc}): v2a {' '.join(argv)}: {last[0]}")
        text = buf.getvalue()
        try:
            return json.loads(text)
        except json.JSONDecodeError:
            return text


class _Tee(io.TextIOBase):
    """Keep a command's stderr for the error message while still showing its progress bars."""

    def __init__(self, keep: io.StringIO):
        import sys
        self.keep, self.show = keep, sys.__stderr__

    def write(self, s: str) -> int:
        self.keep.write(s)
        if self.show is not None:
            self.show.write(s)
        return len(s)

    def flush(self) -> None:
        if self.show is not None:
            self.show.flush()
