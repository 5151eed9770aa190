"""The Python API: what the command line does, as functions returning the same typed results.

``firetwin.run``, ``firetwin.alarm``, ``firetwin.coverage`` and ``firetwin.sweep`` take a drawing and keyword
options (the :class:`firetwin.config.RunConfig` fields, validated at construction: an unknown or out-of-range
option is a :class:`basis.errors.ConfigError` naming it) and return the objects the CLI prints and writes
(:class:`reports.model.RunResult`, :class:`reports.coverage.ProbeResponse`, :class:`reports.coverage.CoverageResult`,
:class:`reports.sweep.SweepResult`). :class:`RoutePlanner` keeps the drawing, the grid, the body planner's grids and
the docks' cost field for repeated alarms (a warm alarm takes milliseconds).

Examples
--------
>>> import firetwin
>>> planner = firetwin.RoutePlanner(simulate=False)
>>> route = planner.route("P-017")
>>> route.goal.probe, route.length_m > 0, route.estimate_s > 0
('P-017', True, True)
>>> planner.alarm("p-017").estimated_response_s == route.dispatch_estimate_s   # addresses are case-insensitive
True
"""
from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from basis.errors import ConfigError
from firetwin.config import RunConfig

if TYPE_CHECKING:
    from cad_import import Layout
    from firetwin.route import Route, Sources
    from planner.costfield import CostField
    from reports.coverage import CoverageResult, ProbeResponse
    from reports.model import RunResult
    from reports.sweep import SweepResult

__all__ = ["RoutePlanner", "alarm", "config", "coverage", "run", "sweep"]

Drawing = str | os.PathLike[str] | None


def config(drawing: Drawing = None, *, base: RunConfig | None = None, **options: Any) -> RunConfig:
    """A validated :class:`RunConfig` of ``drawing`` and keyword options (RunConfig field names).

    Raises
    ------
    ConfigError
        An unknown option (names it and the accepted ones) or a value out of range.
    """
    fields = {f.name for f in dataclasses.fields(RunConfig)}
    unknown = sorted(set(options) - fields)
    if unknown:
        raise ConfigError(f"unknown option(s) {', '.join(unknown)} (RunConfig fields: {', '.join(sorted(fields))})")
    start = base if base is not None else RunConfig()
    if drawing is not None:
        options["drawing"] = Path(drawing)
    return dataclasses.replace(start, **options)


def run(drawing: Drawing = None, **options: Any) -> RunResult:
    """``firetwin run``: every method's route from the dock (or ``start_xy``) to a probe (or ``goal_xy``), the smoothed
    and the improved raw route driven in the twin (``simulate=False`` plans only); the result, no files written.

    Raises
    ------
    firetwin.pipeline.NoRouteError
        No route (its ``result`` is the FAILED result with the pinch point).
    ConfigError, cad_import.CadImportError
        Bad options or drawing.
    """
    from firetwin.pipeline import run_pipeline

    return run_pipeline(config(drawing, **options))


def alarm(address: str, drawing: Drawing = None, *, dock: str | None = None,
          from_pose: tuple[float, float] | tuple[float, float, float | None] | None = None,
          **options: Any) -> ProbeResponse:
    """``firetwin alarm ADDRESS``: the response to one probe's alarm (see :meth:`RoutePlanner.alarm`)."""
    return RoutePlanner(drawing, **options).alarm(address, dock=dock, from_pose=from_pose)


def coverage(drawing: Drawing = None, *, docks: str | Sequence[str] = "all", probes: Sequence[str] | str | None = None,
             sim: str = "worst:5", max_response_s: float | None = None, jobs: int | None = None,
             scheduler: str | None = None, **options: Any) -> CoverageResult:
    """``firetwin coverage``: every probe's route, the heat map and the gate verdict (see
    :func:`firetwin.coverage.coverage`)."""
    from firetwin.coverage import coverage as _coverage
    from firetwin.stages import load_stage

    cfg = config(drawing, **options)
    return _coverage(load_stage(cfg), cfg, docks=docks, probes=probes, sim=sim, max_response_s=max_response_s,
                     jobs=jobs, scheduler=scheduler)


def sweep(drawing: Drawing = None, *, cells_m: Sequence[float] = (0.60, 0.30, 0.20, 0.10, 0.05),
          safeties_m: Sequence[float] = (0.0, 0.10, 0.15), methods: str | Sequence[Any] | None = None,
          probes: str | Sequence[str] | None = None, simulate: bool = False, jobs: int | None = 1,
          scheduler: str | None = None, **options: Any) -> SweepResult:
    """``firetwin sweep``: every combination of cell size, safety distance, method and goal, one row each (see
    :func:`firetwin.sweep.sweep`)."""
    from firetwin.sweep import sweep as _sweep
    from planner.methods import METHODS

    base = config(None, **options)
    return _sweep(drawing, cells_m=cells_m, safeties_m=safeties_m, methods=methods if methods is not None else METHODS,
                  probes=probes, base=base, simulate=simulate, jobs=jobs, scheduler=scheduler)


class RoutePlanner:
    """The drawing, its grid, the body planner's grids and the docks' cost field, kept for repeated routes.

    Parameters
    ----------
    drawing : path, optional
        The DXF (default: the shipped reference warehouse).
    layout : Layout, optional
        An already imported drawing instead.
    **options
        :class:`RunConfig` fields (``cell_m``, ``safety_m``, ``simulate``, ...).
    """

    def __init__(self, drawing: Drawing = None, *, layout: Layout | None = None, **options: Any) -> None:
        from firetwin.stages import grid_stage, load_stage, prepare_body

        self.config = config(drawing, **options)
        self.layout = layout if layout is not None else load_stage(self.config)
        self.grid = grid_stage(self.layout, self.config).grid
        self.prepared = prepare_body(self.layout, self.grid, self.config)
        self._fields: dict[Sources, tuple[CostField, Any]] = {}

    def _sources_and_field(self, dock: str | Sequence[str] | None,
                           from_pose: tuple[float, float] | tuple[float, float, float | None] | None,
                           ) -> tuple[Sources, CostField, Any]:
        """The sources, their cost field and the body planner's grids with their route fields (kept per sources)."""
        from firetwin.route import sources_for, start_fields

        sources = sources_for(self.layout, dock=dock, from_pose=from_pose)
        if sources not in self._fields:
            if len(self._fields) >= 16:  # a robot on the move asks from new poses: keep the docks' fields only
                self._fields = {k: v for k, v in self._fields.items() if all(n is not None for n in k.names)}
            self._fields[sources] = start_fields(self.grid, sources, self.config, self.prepared)
        field, prepared = self._fields[sources]
        return sources, field, prepared

    def route(self, address: str, *, dock: str | Sequence[str] | None = None,
              from_pose: tuple[float, float] | tuple[float, float, float | None] | None = None) -> Route:
        """The route to probe ``address`` (case-insensitive) from its serving dock, the named dock(s) or a pose.

        Raises
        ------
        planner.approach.ProbeUnreachableError
            No approach point can be reached (the reason).
        ConfigError
            Unknown address or dock.
        """
        from firetwin.route import make_route

        if dock is not None and from_pose is not None:
            raise ConfigError("give either dock or from_pose, not both")
        sources, field, prepared = self._sources_and_field(dock, from_pose)
        return make_route(self.layout, self.grid, self.config, sources=sources, probe=address, field=field,
                          prepared=prepared)

    def alarm(self, address: str, *, dock: str | Sequence[str] | None = None,
              from_pose: tuple[float, float] | tuple[float, float, float | None] | None = None) -> ProbeResponse:
        """The response to probe ``address``'s alarm: the coverage row of its route (unreachable: a row with the
        reason), driven in the twin when the planner's config has ``simulate=True``."""
        from firetwin.dispatch import respond, run_twin_task, twin_task
        from firetwin.route import find_probe

        if dock is not None and from_pose is not None:
            raise ConfigError("give either dock or from_pose, not both")
        name, _xy = find_probe(self.layout, address)
        sources, field, prepared = self._sources_and_field(dock, from_pose)
        response, route = respond(name, layout=self.layout, grid=self.grid, config=self.config, sources=sources,
                                  field=field, prepared=prepared)
        if not self.config.simulate or route is None:
            return response
        return dataclasses.replace(response, sim=run_twin_task(twin_task(self.layout, self.config, route)))
