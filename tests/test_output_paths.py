"""Commands that write after a long job check their output folder first: a missing one is an error, never created."""
from __future__ import annotations

import pytest

from v2a_sim.cli import main


@pytest.mark.parametrize("argv", [
    ["train", "--model", "mam", "--data", "{tmp}/data", "--out", "{tmp}/no/such/m.pt", "--config", "tiny"],
    ["vision", "train", "--data", "{tmp}/data", "--out", "{tmp}/no/such/v.pt"],
])
def test_missing_output_folder_is_an_error_before_the_work(argv, tmp_path, capsys):
    rc = main([a.format(tmp=tmp_path) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "does not exist" in err[0]
    assert not (tmp_path / "no").exists()
