"""The databases shipped inside the package (``resources/databases``).

Opening a shipped database gives an *untitled copy*: its ``path`` is None,
so that Save asks where and the installed file is never overwritten.
"""
from __future__ import annotations

import os
from importlib import resources as _res

FELINE = "feline_fiber_types.json"
HUMAN = "human_fiber_types.json"
SAMPLE_MUSCLES = "sample_muscles.json"


def folder() -> str:
    """The folder of the shipped databases."""
    return str(_res.files("resources") / "databases")


def path(name: str) -> str:
    """Full path of shipped database *name* (e.g. ``HUMAN``)."""
    p = os.path.join(folder(), name)
    if not os.path.isfile(p):
        raise FileNotFoundError(f"no shipped database {name!r} in {folder()}")
    return p


def names() -> list[str]:
    return sorted(n for n in os.listdir(folder()) if n.endswith(".json"))


def is_shipped(p) -> bool:
    """True when *p* is one of the installed databases."""
    if not p:
        return False
    try:
        return os.path.samefile(os.path.dirname(os.path.abspath(p)), folder())
    except OSError:
        return False


def open_untitled(name: str):
    """Load shipped database *name* as an untitled copy (``path`` None).

    A muscle database keeps its fiber-type database's real path, so that a
    later save stores where its fiber types are.
    """
    from .io import load
    db = load(path(name))
    db.path = None
    return db
