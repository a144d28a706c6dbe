"""`make demo` keeps working in an out/demo/ left by an older catalogue version."""
import json

from v2a_sim import demo


def test_the_demo_dataset_folder_is_named_by_catalogue_version(tmp_path):
    from engine import catalogue
    old = tmp_path / "data"  # what demos before catalogue versions named their dataset
    old.mkdir()
    (old / "dataset.json").write_text(json.dumps({"version": "1.0", "seed": 0, "preset": "small", "catalogue": 1}))
    d = demo.data_dir(tmp_path)
    assert d != old and d.name.endswith(str(catalogue.load().version))
