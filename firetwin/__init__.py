"""Firetwin: from a warehouse CAD drawing to a physics-checked fire-robot route.

The Python API (:mod:`firetwin.api`): ``firetwin.run``, ``firetwin.alarm``, ``firetwin.coverage``,
``firetwin.sweep``, ``firetwin.RoutePlanner`` and ``firetwin.Route`` return the objects the command line prints and
writes. They are loaded on first use, so that ``import firetwin`` (and the console script's start) stays light.
"""
from __future__ import annotations

import types
from typing import Any

__version__ = "0.1.0"

__all__ = ["Route", "RoutePlanner", "RunConfig", "__version__", "alarm", "coverage", "run", "sweep"]

_API = {"RoutePlanner": "firetwin.api", "alarm": "firetwin.api", "coverage": "firetwin.api", "run": "firetwin.api",
        "sweep": "firetwin.api", "Route": "firetwin.route", "RunConfig": "firetwin.config"}


#: API functions that share their name with a module of the package (``firetwin.coverage``, ``firetwin.sweep``)
_MODULE_NAMED = ("coverage", "sweep")


class ApiModule(types.ModuleType):
    """A module of the package that shares its name with an API function, and calls it.

    Importing ``firetwin.coverage`` (the module) makes it the package's attribute ``coverage``, where the API
    function was (Python sets a package's attribute to each submodule it imports): a second
    ``firetwin.coverage(...)`` then called a module. The module itself calls the API function, so that
    ``firetwin.coverage(...)``, ``firetwin.sweep.StartFields`` and ``import firetwin.coverage as C`` all work in
    any order; ``inspect.signature`` gives the function's (``__signature__``; no ``__wrapped__``, which would make
    tools that unwrap what they find, such as doctest's finder, import the API while they look).
    """

    def _function(self) -> Any:
        from firetwin import api

        return getattr(api, self.__name__.rpartition(".")[2])

    @property
    def __signature__(self) -> Any:
        import inspect

        return inspect.signature(self._function())

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self._function()(*args, **kwargs)


def __getattr__(name: str) -> Any:
    """The API names, imported when first asked for."""
    if name in _API:
        import importlib

        if name in _MODULE_NAMED:  # the module, which calls the function (ApiModule): one object either way
            return importlib.import_module(f"firetwin.{name}")
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'firetwin' has no attribute {name!r}")
