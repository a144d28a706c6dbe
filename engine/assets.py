"""Where the project's data files are: the catalogue, the language and the arm.

In a checkout (and an editable install) they are the top-level ``assets/``
folder; an installed wheel carries the same files as the package data
``v2a_sim/assets`` (``setup.py`` maps one onto the other). Every reader finds
them through :func:`asset`; the env var ``V2A_ASSETS`` names another folder.
"""
from __future__ import annotations

import os
from pathlib import Path

_TOP = Path(__file__).resolve().parents[1]  # the checkout, or site-packages when installed


def checkout() -> Path | None:
    """The checkout's root folder when running from one, else None (an installed wheel)."""
    return _TOP if (_TOP / "assets").is_dir() and (_TOP / "pyproject.toml").is_file() else None


def assets_dir() -> Path:
    """The folder of the data files: ``V2A_ASSETS``, else the installed package data, else the checkout's."""
    env = os.environ.get("V2A_ASSETS")
    if env:
        return Path(env).expanduser()
    installed = _TOP / "v2a_sim" / "assets"
    if installed.is_dir():
        return installed
    return _TOP / "assets"


def asset(name: str) -> Path:
    """The path of one data file, e.g. ``asset("catalogue.json")``."""
    return assets_dir() / name
