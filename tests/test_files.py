"""The atomic writers: the final name holds the whole new content or the old one, never a part."""
import os

import pytest

from engine.errors import V2AError
from v2a_sim.files import atomic_path, atomic_write


def test_write_replaces_whole_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "a.json"
    atomic_write(p, "old")
    atomic_write(p, b"new")
    assert p.read_bytes() == b"new"
    assert os.listdir(tmp_path) == ["a.json"]


def test_failed_writer_keeps_the_old_file(tmp_path):
    p = tmp_path / "a.txt"
    atomic_write(p, "old")
    with pytest.raises(RuntimeError), atomic_path(p) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert p.read_text() == "old"
    assert os.listdir(tmp_path) == ["a.txt"]


def test_missing_folder_is_an_error_not_created(tmp_path):
    with pytest.raises(V2AError, match="does not exist"):
        atomic_write(tmp_path / "no" / "a.txt", "x")
    assert not (tmp_path / "no").exists()


def test_suffix_kept_for_format_sniffing_writers(tmp_path):
    with atomic_path(tmp_path / "v.mp4", ".mp4") as tmp:
        assert tmp.suffix == ".mp4" and tmp.parent == tmp_path
        tmp.write_bytes(b"x")
    assert (tmp_path / "v.mp4").read_bytes() == b"x"


def test_fsync_write(tmp_path):
    p = atomic_write(tmp_path / "s.jsonl", "a\n", fsync=True)
    assert p.read_text() == "a\n" and os.listdir(tmp_path) == ["s.jsonl"]
