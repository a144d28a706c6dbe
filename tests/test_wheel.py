"""The built wheel works away from the checkout: it carries assets/ (catalogue, language, arm).

Builds the wheel from a copy of the sources, installs it into a fresh folder
outside the checkout and runs ``v2a plan`` and ``v2a rollout`` from there, so
nothing can be read from the checkout by accident.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import obj

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "setup.py", "README.md", "assets", "engine", "v2a_sim", "models")

pytestmark = pytest.mark.slow


def _run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=600, **kw)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    pytest.importorskip("setuptools", minversion="77")
    work = tmp_path_factory.mktemp("wheel")
    src = work / "src"
    src.mkdir()
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        elif p.is_file():
            shutil.copy2(p, src / name)
    r = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
              "-w", str(work / "dist"), str(src)])
    assert r.returncode == 0, r.stderr
    wheels = list((work / "dist").glob("v2a_sim-*.whl"))
    assert len(wheels) == 1
    target = work / "target"
    r = _run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheels[0])])
    assert r.returncode == 0, r.stderr
    env = {k: v for k, v in os.environ.items() if not k.startswith("V2A_")}
    env["PYTHONPATH"] = str(target)
    env.setdefault("MUJOCO_GL", "egl")
    cwd = work / "elsewhere"
    cwd.mkdir()
    (cwd / "scene.json").write_text(json.dumps({"image_filename": "wheel.png", "objects": [obj("mug1", 0.45, -0.1)]}))
    return target, env, cwd


def test_the_wheel_carries_the_assets(installed):
    target, _, _ = installed
    assert sorted(p.name for p in (target / "v2a_sim" / "assets").iterdir()) == [
        "catalogue.json", "language.json", "panda.xml"]


def test_installed_imports_come_from_the_target(installed):
    target, env, cwd = installed
    r = _run([sys.executable, "-c", "import engine.assets as a, v2a_sim; print(v2a_sim.__file__); "
              "print(a.asset('catalogue.json')); print(a.checkout())"], env=env, cwd=cwd)
    assert r.returncode == 0, r.stderr
    mod, cat, root = r.stdout.split()
    assert Path(mod).is_relative_to(target) and Path(cat).is_relative_to(target) and root == "None"


def test_installed_plan_and_rollout(installed):
    _, env, cwd = installed
    base = [sys.executable, "-m", "v2a_sim.cli"]
    task = ["--scene", "scene.json", "--task", "pick_up", "--targets", "0"]
    r = _run([*base, "plan", *task], env=env, cwd=cwd)
    assert r.returncode == 0, r.stderr
    plan = json.loads(r.stdout)
    assert plan["valid"] and plan["plan"][:2] == ["move::0", "move::down"] and plan["plan"][-1] == "move::up"
    r = _run([*base, "rollout", *task, "--plan", " ".join(plan["plan"])], env=env, cwd=cwd)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["symbolic"]["success"] and out["physical"]["success"] and out["agree"]
    assert len(out["steps"]) == len(plan["plan"])
