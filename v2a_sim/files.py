"""Atomic file writes: a temporary file beside the target, then ``os.replace``.

Every writer in the project goes through these two functions, so a killed job
never leaves a half-written file under the final name.
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from collections.abc import Iterator

from engine.errors import V2AError


@contextlib.contextmanager
def atomic_path(path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on a clean exit it replaces ``path``.

    For writers that want a file name (``torch.save``, ``np.savez``, ``fig.savefig``,
    a video encoder). ``suffix`` keeps the extension such writers read the format from.
    The parent folder must exist: a missing one is an error, never created.
    """
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise V2AError(f"cannot write {path}: folder {parent} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or ".tmp", dir=parent)
    except OSError as exc:
        raise V2AError(f"cannot write {path}: {exc.strerror or exc}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        raise V2AError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write(path, data: str | bytes, fsync: bool = False) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically; returns the path.

    ``fsync`` flushes the data to disk before the rename (for files a resumed job trusts).
    """
    with atomic_path(path, Path(path).suffix) as tmp, open(tmp, "wb") as fh:
        fh.write(data if isinstance(data, bytes) else data.encode("utf-8"))
        if fsync:
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)
