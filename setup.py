"""Packaging that ``pyproject.toml`` cannot say: the top-level ``assets/`` folder
(catalogue, language, arm) goes into the wheel as the package data ``v2a_sim/assets``
(``engine.assets`` finds it there when installed, and at the top level in a checkout)."""
from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["engine*", "v2a_sim*", "models*"]) + ["v2a_sim.assets"],
    package_dir={"v2a_sim.assets": "assets"},
    package_data={"v2a_sim.assets": ["*.json", "*.xml"]},
)
