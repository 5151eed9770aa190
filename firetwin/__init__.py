"""Firetwin: from a warehouse CAD drawing to a physics-checked fire-robot route.

The top-level package holds what every stage shares (the error base, length parsing) and the command line.
It imports nothing heavy at import time, so ``planner`` and ``cad_import`` can use :mod:`firetwin.errors`.
"""
from __future__ import annotations

__version__ = "0.1.0"
