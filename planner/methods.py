"""The one table of route methods: the paper's table 1 and 2 rows and the timed route, read by the pipeline, the
reports and the CLI.

Each :class:`RouteMethod` says how its path is made (neighbourhood and smoothing), whether the twin drives it and
whether it is driven for time (:mod:`planner.timed`). The keys are the stable names of ``result.json``
(``paths.<key>``), the CLI (``--methods``) and the report. :data:`METHODS` are the paper's rows (the paper
comparison and the sweep's ``all``); :data:`ROUTE_METHODS` adds the timed route, which ``run`` drives beside them.

>>> [m.key for m in METHODS]
['astar4', 'astar8', 'astar8safe', 'smoothed']
>>> [m.key for m in ROUTE_METHODS]
['astar4', 'astar8', 'astar8safe', 'smoothed', 'timed']
>>> route_method("smoothed").smoothing
<Smoothing.INFLECTION_FLOYD: 'inflection-floyd'>
"""
from __future__ import annotations

from dataclasses import dataclass

from basis.errors import ConfigError
from planner.types import Moves, Smoothing


@dataclass(frozen=True, slots=True)
class RouteMethod:
    """One planning method of the comparison.

    Attributes
    ----------
    key : str
        Stable name (``result.json`` ``paths.<key>``, CLI ``--methods``).
    label : str
        Display name in the report.
    moves : Moves
        Neighbourhood of the grid search.
    smoothing : Smoothing
        Smoothing applied to the searched cell path.
    driven : bool
        Whether the twin drives this method's route in ``firetwin run``.
    timed : bool
        Whether the route is driven for time: the smoothed polyline with arcs, rotations only where no arc fits and
        the time-optimal speed profile (:func:`planner.timed.timed_route`, :class:`twin.controller.TimedFollower`).
    """

    key: str
    label: str
    moves: Moves
    smoothing: Smoothing
    driven: bool
    timed: bool = False


ASTAR4 = RouteMethod("astar4", "Conventional 4-way A*", Moves.FOUR, Smoothing.NONE, False)
ASTAR8 = RouteMethod("astar8", "Conventional 8-way A*", Moves.EIGHT, Smoothing.NONE, False)
ASTAR8SAFE = RouteMethod("astar8safe", "Improved 8-way A*", Moves.EIGHT_SAFE, Smoothing.NONE, True)
SMOOTHED = RouteMethod(
    "smoothed", "Improved 8-way A* + inflection-first Floyd", Moves.EIGHT_SAFE, Smoothing.INFLECTION_FLOYD, True
)

#: the smoothed route driven for time (issue 19): the same planned polyline as SMOOTHED
TIMED = RouteMethod(
    "timed", "Smoothed route driven for time (arcs + speed profile)", Moves.EIGHT_SAFE, Smoothing.INFLECTION_FLOYD,
    True, timed=True,
)

#: the paper's rows, in table order
METHODS: tuple[RouteMethod, ...] = (ASTAR4, ASTAR8, ASTAR8SAFE, SMOOTHED)
#: the keys of the paper's rows, in table order
METHOD_KEYS: tuple[str, ...] = tuple(m.key for m in METHODS)
#: every method ``firetwin run`` plans and reports, in table order: the paper's rows and the timed route
ROUTE_METHODS: tuple[RouteMethod, ...] = (*METHODS, TIMED)
#: their keys
ROUTE_METHOD_KEYS: tuple[str, ...] = tuple(m.key for m in ROUTE_METHODS)
#: the method whose route the verdict judges
MAIN_METHOD = SMOOTHED
#: the driven raw route shown beside the main one
RAW_METHOD = ASTAR8SAFE
#: the route alarm and coverage dispatch (driven for time; the paper's smoothed route stays a column)
DISPATCH_METHOD = TIMED


def route_method(key: str, *, parameter: str = "method") -> RouteMethod:
    """The method with this key.

    Raises
    ------
    ConfigError
        For an unknown key (lists the known ones).
    """
    for method in ROUTE_METHODS:
        if method.key == key:
            return method
    raise ConfigError(f"{parameter}: unknown method {key!r} (use one of {', '.join(ROUTE_METHOD_KEYS)})")


def parse_methods(text: str, *, parameter: str = "--methods") -> tuple[RouteMethod, ...]:
    """Comma-separated method keys (``all`` for the paper's rows), in table order, each once.

    >>> [m.key for m in parse_methods("smoothed,astar4")]
    ['astar4', 'smoothed']
    >>> [m.key for m in parse_methods("timed,smoothed")]
    ['smoothed', 'timed']
    """
    keys = [part.strip() for part in str(text).split(",") if part.strip()]
    if not keys:
        raise ConfigError(f"{parameter}: no method given (use one of {', '.join(METHOD_KEYS)} or all)")
    if keys == ["all"]:
        return METHODS
    chosen = {route_method(k, parameter=parameter).key for k in keys}
    return tuple(m for m in ROUTE_METHODS if m.key in chosen)
