"""Firetwin: from a warehouse CAD drawing to a physics-checked fire-robot route.

The Python API (:mod:`firetwin.api`): ``firetwin.run``, ``firetwin.alarm``, ``firetwin.coverage``,
``firetwin.sweep``, ``firetwin.RoutePlanner`` and ``firetwin.Route`` return the objects the command line prints and
writes. They are loaded on first use, so that ``import firetwin`` (and the console script's start) stays light.
"""
from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

__all__ = ["Route", "RoutePlanner", "RunConfig", "__version__", "alarm", "coverage", "run", "sweep"]

_API = {"RoutePlanner": "firetwin.api", "alarm": "firetwin.api", "coverage": "firetwin.api", "run": "firetwin.api",
        "sweep": "firetwin.api", "Route": "firetwin.route", "RunConfig": "firetwin.config"}


def __getattr__(name: str) -> Any:
    """The API names, imported when first asked for."""
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'firetwin' has no attribute {name!r}")
