"""Whole-warehouse fire response: every probe's route from its dock, the heat map, the gate (``firetwin coverage``).

One multi-source Dijkstra from the dock(s) gives the travel cost to every cell (:mod:`planner.costfield`, the heat
map); each probe's route is :func:`firetwin.route.make_route` on it (the one route of ``run --probe`` and ``alarm``).
The selected routes are driven in the twin through :func:`firetwin.executor.run_tasks` (in-process, a local
process pool or a Dask cluster: identical results).

The gate never passes a probe the twin would fail: with ``max_response_s``, every probe whose estimate lies in the
band where the twin's time could fall on the other side of the limit (:data:`TWIN_OVER_ESTIMATE`), and every probe
whose planned route keeps the body less than the safety distance plus the twin's tracking allowance from the
obstacles (:func:`firetwin.verdict.tracking_allowance_m`), is driven as well; with ``sim="none"`` such a probe fails
as undecided, naming the fix.
"""
from __future__ import annotations

import dataclasses
import math
import re
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

import planner
from basis.errors import ConfigError
from firetwin import ApiModule
from firetwin.config import RunConfig
from firetwin.dispatch import (
    Sources,
    find_probe,
    respond,
    run_twin_task,
    source_field,
    sources_for,
    twin_task,
    with_bound,
)
from firetwin.executor import run_tasks
from firetwin.route import BOUND_MAX_VERTICES, bound_affordable, bound_of
from firetwin.verdict import (
    TIMED_TWIN_OVER_ESTIMATE,
    TWIN_OVER_ESTIMATE,
    clearance_undecided,
    coverage_verdict,
    undecided,
)
from planner.body import with_sources
from reports.coverage import CoverageResult, HeatMap, ProbeResponse, ProbeSim
from reports.preview import geometry_rings

if TYPE_CHECKING:
    from cad_import import Layout

__all__ = ["CoverageResult", "SimSelection", "TWIN_OVER_ESTIMATE", "coverage", "coverage_verdict", "parse_sim",
           "select_simulated", "undecided"]

#: ``progress(done, total)`` of the twin runs
ProgressCallback = Callable[[int, int], None]



@dataclasses.dataclass(frozen=True, slots=True)
class SimSelection:
    """Which probes the twin drives: ``mode`` ``"none"``, ``"all"`` or ``"worst"`` (the ``count`` slowest by estimate)."""

    mode: str
    count: int = 0

    @property
    def text(self) -> str:
        """The option as written: ``none``, ``all`` or ``worst:N``."""
        return f"worst:{self.count}" if self.mode == "worst" else self.mode


def parse_sim(text: str | SimSelection) -> SimSelection:
    """``"none"``, ``"all"`` or ``"worst:N"`` (N >= 1).

    >>> parse_sim("worst:5")
    SimSelection(mode='worst', count=5)

    Raises
    ------
    ConfigError
        Naming ``--sim`` and the accepted forms.
    """
    if isinstance(text, SimSelection):
        return text
    value = str(text).strip().lower()
    if value in ("none", "all"):
        return SimSelection(value)
    match = re.fullmatch(r"worst:(\d+)", value)
    if match and int(match.group(1)) >= 1:
        return SimSelection("worst", int(match.group(1)))
    raise ConfigError(f"--sim: {text!r} is not a selection (use none, all or worst:N, e.g. worst:5)")


def select_simulated(responses: Sequence[ProbeResponse], selection: SimSelection,
                     max_response_s: float | None = None, config: RunConfig | None = None) -> list[int]:
    """Indices of the reachable responses the twin drives: none, all, or the N slowest by estimate (ties by
    address); with a twin, also every probe the estimate cannot decide under the limit (with ``config``: under
    ``--max-time`` and the ``--fail-on time`` conditions too; :func:`undecided`) and, with ``config``, every probe
    whose planned body clearance cannot decide the safety distance (:func:`firetwin.verdict.clearance_undecided`:
    within the twin's tracking allowance of it)."""
    reachable = [i for i, r in enumerate(responses) if r.reachable]
    if selection.mode == "none":
        return []
    if selection.mode == "all":
        return reachable
    ranked = sorted(reachable, key=lambda i: (-(responses[i].estimated_response_s or 0.0), responses[i].address))
    chosen = set(ranked[: selection.count])
    chosen.update(i for i in reachable if undecided(responses[i], max_response_s, config)
                  or (config is not None and clearance_undecided(responses[i], config)))
    return sorted(chosen)


def _probe_list(layout: Layout, probes: Sequence[str] | str | None) -> list[str]:
    if not layout.probes:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no probes")
    if probes is None:
        return sorted(layout.probes)
    names = [p.strip() for p in (probes.split(",") if isinstance(probes, str) else probes) if p.strip()]
    if not names:
        raise ConfigError("--probes: no address given")
    try:
        return sorted({find_probe(layout, name)[0] for name in names})  # as drawn; unknown ones name the closest
    except ConfigError as error:
        raise ConfigError(f"--probes: {error}") from None


# long function: over 80 lines only through its docstring (72 lines of code)
def coverage(
    layout: Layout,
    config: RunConfig,
    *,
    docks: str | Sequence[str] = "all",
    probes: Sequence[str] | str | None = None,
    sim: str | SimSelection = "worst:5",
    max_response_s: float | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress: ProgressCallback | None = None,
    grid: planner.OccupancyGrid | None = None,
) -> CoverageResult:
    """Every probe's response from the dock(s), the heat map and the verdict.

    Parameters
    ----------
    layout : Layout
        The drawing.
    config : RunConfig
        Planning and twin parameters (``config.simulate`` is ignored: ``sim`` decides).
    docks : "all", a dock name or a sequence of names
        The docks that serve; each probe is served by the one that reaches it first.
    probes : sequence of addresses, comma-separated string, or None (every probe)
    sim : "none", "all" or "worst:N"
        Which reachable probes the twin drives (default the five slowest by estimate).
    max_response_s : float, optional
        The gate: a probe slower than this (simulated where simulated, estimated otherwise) fails.
    jobs, scheduler : see :func:`firetwin.executor.run_tasks`
        Where the twin runs.
    progress : callable, optional
        ``progress(done, total)`` of the twin runs.
    grid : OccupancyGrid, optional
        The planning grid when already built (:func:`firetwin.stages.grid_stage`).

    Raises
    ------
    ConfigError
        Unknown dock or probe address, bad ``sim`` or ``max_response_s``, no dock or probe in the drawing.
    """
    from firetwin.stages import grid_stage, prepare_body, run_params

    selection = parse_sim(sim)
    if max_response_s is not None and not (math.isfinite(max_response_s) and max_response_s > 0):
        raise ConfigError(f"--max-response: {max_response_s!r} must be a positive number of seconds")
    addresses = _probe_list(layout, probes)
    sources = sources_for(layout, dock=None if docks == "all" else docks)
    timings: dict[str, float] = {}
    if grid is None:
        built = grid_stage(layout, config)
        grid, timings["grid"] = built.grid, built.time_s
    t0 = time.perf_counter()
    field = source_field(grid, sources, config)
    timings["field"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    # the body's fields of the docks, once: every probe's route is read back from them (planner.body.with_sources)
    prepared = with_sources(prepare_body(layout, grid, config), sources.xy, moves=config.moves, travel=field)
    planned = [respond(a, layout=layout, grid=grid, config=config, sources=sources, field=field, prepared=prepared,
                       bound=False) for a in addresses]
    timings["routes"] = time.perf_counter() - t0
    bounded = bound_affordable(layout)
    if bounded:  # the lower bound beside every response (one visibility graph, then a few ms per probe)
        t0 = time.perf_counter()
        planned = [(with_bound(row, bound_of(layout, route, config)) if route is not None else row, route)
                   for row, route in planned]
        timings["bounds"] = time.perf_counter() - t0
    responses = [p[0] for p in planned]
    chosen = select_simulated(responses, selection, max_response_s, config)
    if chosen:
        tasks = [twin_task(layout, config, route) for i in chosen if (route := planned[i][1]) is not None]
        t0 = time.perf_counter()
        sims: list[ProbeSim] = run_tasks(run_twin_task, tasks, jobs=jobs, scheduler=scheduler, progress=progress)
        timings["twin"] = time.perf_counter() - t0
        for i, result in zip(chosen, sims):
            responses[i] = dataclasses.replace(responses[i], sim=result)
    snap = float(np.max(field.source_snap_m)) if len(field.source_snap_m) else 0.0
    verdict = coverage_verdict(responses, config, max_response_s=max_response_s, dock_snap_m=snap)
    used = {name: layout.docks[name] for name in sources.names if name is not None}
    notes = coverage_notes(bounded)
    return CoverageResult(
        drawing=str(layout.source or config.drawing_path),
        params={
            **run_params(config, grid),
            "algorithm": "dijkstra (cost field) + A*",
            "simulate": selection.text != "none",
            "docks": ", ".join(n for n in sources.names if n is not None),
            "sim": selection.text,
            "max_response_s": max_response_s,
            "probes": len(addresses),
        },
        docks=used,
        probes=tuple(responses),
        verdict=verdict,
        heat=HeatMap(cost_m=field.cost, origin_xy=grid.origin_xy, cell_m=grid.cell_m),
        bounds_m=tuple(float(v) for v in layout.bounds),  # type: ignore[arg-type]
        obstacles=geometry_rings(layout.obstacles),
        timings_s=timings,
        notes=notes,
        units=str(layout.units),
        repairs=tuple(getattr(getattr(layout, "integrity", None), "repairs", ())),
    )


def coverage_notes(bounded: bool) -> tuple[str, ...]:
    """The notes of a coverage result (what its figures mean); ``bounded``: whether the lower bounds were computed."""
    low, high = TWIN_OVER_ESTIMATE
    tlow, thigh = TIMED_TWIN_OVER_ESTIMATE
    return (
        "each probe is served from the free cell within the approach radius with the shortest estimated response "
        "time where the body can turn to face the probe keeping the safety distance; the rotations in place (from "
        "the dock heading, and to face the probe) are counted in the turning angle and the times",
        "the heat map is the travel distance along the improved 8-way grid path from the serving dock "
        "(one multi-source Dijkstra); each route is the one route of `firetwin run --probe` and `alarm`",
        "simulated time = the twin's arrival time + the final rotation in place from the twin's final pose; its body "
        "clearance is measured on footprint samples every degree",
        f"with --max-response, every probe whose estimate cannot decide the limit (the twin takes {tlow:g}-{thigh:g}x "
        f"the timed route's estimate, {low:g}-{high:g}x the paper's route's) is driven in the twin as well",
        "every probe whose planned route keeps the body less than the safety distance plus the twin's tracking "
        "allowance from the obstacles (the most the twin's follower was measured to lose against the plan), or whose "
        "timed route swings its yaw rate more than the allowance was measured for, and every probe of a robot or a "
        "--dt the allowance and the estimate were not measured for, is driven in the twin as well (without the twin "
        "it is undecided)",
        "the robot is dispatched on the timed route (the smoothed route driven for time: arcs whose swept footprint "
        "keeps the safety distance plus the tracking margin, the time-optimal speed profile); the estimate of the "
        "paper's route, driven by the paper's follower, is the comparison column",
        "the lower bound of a response is the rest-to-rest trapezoid at v_max / a_max over the exact any-angle "
        "shortest path of the centre at half the width + safety" + ("" if bounded else
        f" (not computed: the drawing has more than {BOUND_MAX_VERTICES} obstacle vertices, and the exact "
        "visibility graph grows with their square)"),
    )


def served_sources(layout: Layout, docks: str | Sequence[str] = "all") -> Sources:
    """The docks that serve in ``coverage`` (for callers that keep the cost field, e.g. an alarm service)."""
    return sources_for(layout, dock=None if docks == "all" else docks)


# ``firetwin.coverage`` is this module and the API function (firetwin.api.coverage): the module calls the function
sys.modules[__name__].__class__ = ApiModule
