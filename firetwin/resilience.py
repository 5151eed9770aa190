"""Single points of failure in the floor plan (``firetwin resilience``): block each passage in turn (N-1).

The passages of the travel grid (:func:`planner.passages.find_passages`) are blocked one at a time. A blockage is a
cut across the passage (the worst of its cuts counts: a passage between two crossings is cut near each end in turn,
so a probe inside it is then served from the other end). For each cut, one cost field of the docks on the grid with
the cut's cells blocked (:func:`planner.costfield.cost_field` through :func:`firetwin.dispatch.source_field`), and
only the probes whose route or approach point the cut touches are routed again, with the per-probe response of
``coverage`` (:func:`firetwin.dispatch.respond`) on the blocked grids: every other route is still open and still
the cheapest, so its numbers stand. The approach area of the burning probe (its approach radius) and a dock's start
cell are never blocked; a cut reaching into the open floor around a dock moves along its passage out of it where the
passage goes on, else it is made there (a door right beside the dock is a passage as any other,
:func:`planner.passages.find_passages`).

A probe is *lost* to a passage when no approach point is reached with the passage blocked, *pushed over the limit*
when its estimated response was within ``max_response_s`` and is over it with the passage blocked. A probe that
some single passage loses depends on that passage: a single point of failure.
"""
from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

import planner
from basis.errors import ConfigError
from firetwin.config import RESILIENCE_FAIL_CHOICES, RunConfig
from firetwin.dispatch import TWIN_LAYOUT_FIELDS, respond
from firetwin.route import Sources, source_field, sources_for, start_fields
from firetwin.executor import resolve_jobs, run_tasks
from planner.body import BodyGrids
from planner.passages import Passage, find_passages
from reports.coverage import ProbeResponse
from reports.model import Verdict

if TYPE_CHECKING:
    from cad_import import Layout

__all__ = ["FAIL_CHOICES", "PassageImpact", "ProbeImpact", "ResilienceResult", "blocked_grids", "resilience",
           "resilience_verdict"]

#: ``--fail-on`` choices of ``resilience``
FAIL_CHOICES = RESILIENCE_FAIL_CHOICES

#: ``progress(done, total)`` of the blockage tasks
ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True, slots=True)
class ProbeImpact:
    """What blocking one passage does to one probe (the worst of the passage's cuts).

    Attributes
    ----------
    address : str
    baseline_s : float
        The estimated response with nothing blocked, seconds.
    blocked_s : float or None
        The estimated response with the passage blocked, seconds (None: lost).
    reason : str
        Why it is lost ("" otherwise).
    """

    address: str
    baseline_s: float
    blocked_s: float | None
    reason: str = ""

    @property
    def lost(self) -> bool:
        """No approach point is reached with the passage blocked."""
        return self.blocked_s is None

    @property
    def added_s(self) -> float | None:
        """Seconds added by the blockage (None when lost)."""
        return None if self.blocked_s is None else self.blocked_s - self.baseline_s


@dataclass(frozen=True, slots=True)
class PassageImpact:
    """One passage and what its blockage does.

    Attributes
    ----------
    passage : Passage
    impacts : tuple[ProbeImpact, ...]
        The probes whose response changed (lost or slower), by address.
    rerouted : int
        Routes planned again for this passage (all cuts).
    max_response_s : float or None
        The limit ``over_limit`` is judged against.
    """

    passage: Passage
    impacts: tuple[ProbeImpact, ...]
    rerouted: int
    max_response_s: float | None = None

    @property
    def lost(self) -> tuple[str, ...]:
        """Addresses of the probes the blockage cuts off."""
        return tuple(i.address for i in self.impacts if i.lost)

    @property
    def over_limit(self) -> tuple[str, ...]:
        """Addresses within the limit before and over it with the passage blocked (none without a limit)."""
        limit = self.max_response_s
        if limit is None:
            return ()
        return tuple(i.address for i in self.impacts
                     if not i.lost and i.baseline_s <= limit < (i.blocked_s or 0.0))

    @property
    def worst_added_s(self) -> float | None:
        """The largest added time over the probes still reached, seconds (None when none is slower)."""
        added = [i.added_s for i in self.impacts if i.added_s is not None and i.added_s > 1e-9]
        return max(added) if added else None

    @property
    def affected(self) -> int:
        """Probes lost or pushed over the limit (what the map colours)."""
        return len(self.lost) + len(self.over_limit)


@dataclass(frozen=True, slots=True)
class ResilienceResult:
    """The N-1 answer for the whole floor: each passage blocked in turn.

    Attributes
    ----------
    drawing : str
    params : Mapping[str, object]
        The run's parameters (SI units), as ``coverage.json`` records them.
    baseline : tuple[ProbeResponse, ...]
        Every probe's response with nothing blocked (as ``coverage`` gives it).
    passages : tuple[PassageImpact, ...]
        Every passage, by id.
    verdict : Verdict
        Failures for ``fail_on`` (each starts with the probe's address).
    bounds_m : (minx, miny, maxx, maxy)
    obstacles : tuple of rings
        The drawing's obstacle rings for the map (``reports.preview.geometry_rings``).
    docks : Mapping[str, (x, y, heading_rad)]
    timings_s : Mapping[str, float]
    """

    drawing: str
    params: Mapping[str, object]
    baseline: tuple[ProbeResponse, ...]
    passages: tuple[PassageImpact, ...]
    verdict: Verdict
    bounds_m: tuple[float, float, float, float]
    obstacles: Any
    docks: Mapping[str, tuple[float, float, float]]
    timings_s: Mapping[str, float]

    @property
    def single_points(self) -> dict[str, tuple[str, ...]]:
        """Probe address -> the passages whose blockage alone loses it (only probes with at least one)."""
        out: dict[str, list[str]] = {}
        for item in self.passages:
            for address in item.lost:
                out.setdefault(address, []).append(item.passage.id)
        return {a: tuple(ids) for a, ids in sorted(out.items())}


# ----------------------------------------------------------------------------------------------- blocked grids
def blocked_grids(grid: planner.OccupancyGrid, prepared: BodyGrids,
                  mask: NDArray[np.bool_]) -> tuple[planner.OccupancyGrid, BodyGrids]:
    """The travel grid and the body planner's grids with the cells of ``mask`` blocked (a what-if blockage of the
    robot centre's floor: the drawing's obstacles, and so the clearance measures, are unchanged)."""
    travel = dataclasses.replace(grid, blocked=np.asarray(grid.blocked) | mask)
    turning = dataclasses.replace(prepared.turning, blocked=np.asarray(prepared.turning.blocked) | mask)
    room = dataclasses.replace(prepared.room, blocked=np.asarray(prepared.room.blocked) | mask)
    return travel, BodyGrids(travel, turning, room, prepared.index, prepared.body)


def _route_cells(grid: planner.OccupancyGrid, response: ProbeResponse) -> NDArray[np.int64]:
    """The cells the response's route passes (sampled every half cell) and its approach cell, ``(k, 2)``."""
    points = np.asarray(response.waypoints_m, dtype=np.float64).reshape(-1, 2)
    samples = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        count = max(2, int(math.ceil(math.dist(a, b) / (grid.cell_m / 2))) + 1)
        samples.append(a + np.linspace(0.0, 1.0, count)[:, None] * (b - a))
    if response.approach_m is not None:
        samples.append(np.asarray([response.approach_m], dtype=np.float64))
    xy = np.vstack(samples)
    uv = np.floor((xy - np.asarray(grid.origin_xy)) / grid.cell_m).astype(np.int64)
    rows, cols = grid.shape
    cells = np.column_stack([np.clip(uv[:, 1], 0, rows - 1), np.clip(uv[:, 0], 0, cols - 1)])
    return np.unique(cells, axis=0)


def _disk(grid: planner.OccupancyGrid, xy: tuple[float, float], radius_m: float) -> NDArray[np.bool_]:
    rows, cols = np.indices(grid.shape)
    x = grid.origin_xy[0] + (cols + 0.5) * grid.cell_m
    y = grid.origin_xy[1] + (rows + 0.5) * grid.cell_m
    disk: NDArray[np.bool_] = np.hypot(x - xy[0], y - xy[1]) <= radius_m + grid.cell_m
    return disk


# ----------------------------------------------------------------------------------------------- one blockage
@dataclass(frozen=True, slots=True)
class _Context:
    """What every blockage task reads (picklable: the layout as plain fields)."""

    layout_fields: Mapping[str, Any]
    config: RunConfig
    grid: planner.OccupancyGrid
    sources: Sources
    baseline: tuple[ProbeResponse, ...]
    max_response_s: float | None


@dataclass(frozen=True, slots=True)
class _Task:
    context: _Context
    passages: tuple[Passage, ...]


def _reroute(address: str, probe: tuple[float, float], mask: NDArray[np.bool_], ctx: _Context, layout: Layout,
             prepared: BodyGrids, cache: dict[str, Any] | None = None) -> ProbeResponse:
    """The probe's response with ``mask`` blocked (unreachable with the reason when nothing connects); ``cache``
    keeps the blocked grids and cost field of one mask for the probes that share it (with ``cache["many"]`` also
    the body's route fields of the docks, :func:`firetwin.route.start_fields`: each of those probes' routes is read
    back from them, the route a search of its own gives)."""
    try:
        if cache is not None and "field" in cache:
            grid, body, field = cache["grid"], cache["body"], cache["field"]
        else:
            grid, body = blocked_grids(ctx.grid, prepared, mask)
            if cache is not None and cache.get("many"):
                field, body = start_fields(grid, ctx.sources, ctx.config, body)
            else:
                field = source_field(grid, ctx.sources, ctx.config)
            if cache is not None:
                cache.update(grid=grid, body=body, field=field)
        return respond(address, layout=layout, grid=grid, config=ctx.config, sources=ctx.sources, field=field,
                       prepared=body, bound=False)[0]  # the N-1 table shows no bound
    except (planner.NoPathError, ConfigError) as error:
        return ProbeResponse(address, probe, False, str(error), None, None, None, None, None, None, None, None, ())


def _one_cut(cut: NDArray[np.bool_], ctx: _Context, layout: Layout, prepared: BodyGrids,
             routes: Mapping[str, NDArray[np.int64]]) -> tuple[dict[str, ProbeResponse], int]:
    """The responses that change when ``cut`` is blocked (address -> blocked response) and the routes planned.

    One cost field for the cut, shared by the probes it touches (and, when it touches two or more, the body's route
    fields too); a probe whose approach area the cut reaches gets the cut without that area (its own field)."""
    touched: list[tuple[ProbeResponse, NDArray[np.bool_], bool]] = []
    for response in ctx.baseline:
        cells = routes[response.address]
        if not cut[cells[:, 0], cells[:, 1]].any():
            continue  # the route is still open and (costs only rose elsewhere) still the cheapest
        area = _disk(ctx.grid, response.probe_m, ctx.config.approach_radius_m)
        own = bool((cut & area).any())
        mask = cut & ~area if own else cut
        if mask[cells[:, 0], cells[:, 1]].any():
            touched.append((response, mask, own))
    shared: dict[str, Any] = {"many": sum(not own for _r, _m, own in touched) >= 2}
    changed = {response.address: _reroute(response.address, response.probe_m, mask, ctx, layout, prepared,
                                          None if own else shared)
               for response, mask, own in touched}
    return changed, len(touched)


def _impact(passage: Passage, ctx: _Context, layout: Layout, prepared: BodyGrids,
            routes: Mapping[str, NDArray[np.int64]]) -> PassageImpact:
    """The worst over the passage's cuts, per probe."""
    worst: dict[str, ProbeImpact] = {}
    planned = 0
    baseline = {r.address: r for r in ctx.baseline}
    for index in range(len(passage.cuts)):
        changed, count = _one_cut(passage.cut_mask(ctx.grid.shape, index), ctx, layout, prepared, routes)
        planned += count
        for address, response in changed.items():
            base_s = float(baseline[address].estimated_response_s or 0.0)
            blocked = float(response.estimated_response_s) if response.reachable and \
                response.estimated_response_s is not None else None
            impact = ProbeImpact(address, base_s, blocked, "" if blocked is not None else response.reason)
            old = worst.get(address)
            if old is None or (not old.lost and (impact.lost or (impact.blocked_s or 0.0) > (old.blocked_s or 0.0))):
                worst[address] = impact
    kept = tuple(i for _a, i in sorted(worst.items()) if i.lost or (i.added_s or 0.0) > 1e-9)
    return PassageImpact(passage, kept, planned, ctx.max_response_s)


def run_blockage_task(task: _Task) -> list[PassageImpact]:
    """Block each passage of the task in turn (a module-level task function for :func:`run_tasks`)."""
    from cad_import import Layout
    from firetwin.stages import prepare_body

    ctx = task.context
    layout = Layout(**ctx.layout_fields)
    prepared = prepare_body(layout, ctx.grid, ctx.config)
    routes = {r.address: _route_cells(ctx.grid, r) for r in ctx.baseline}
    return [_impact(p, ctx, layout, prepared, routes) for p in task.passages]


# ----------------------------------------------------------------------------------------------- the whole floor
def resilience_verdict(passages: Sequence[PassageImpact], fail_on: Sequence[str]) -> Verdict:
    """Failures for ``fail_on`` (``single-point``: a probe that one passage's blockage loses; ``over-limit``: a
    probe that one passage's blockage pushes over the limit), each naming the probe and the passages."""
    failures: list[str] = []
    for what, attribute in (("single-point", "lost"), ("over-limit", "over_limit")):
        if what not in fail_on:
            continue
        by_probe: dict[str, list[str]] = {}
        for item in passages:
            for address in getattr(item, attribute):
                by_probe.setdefault(address, []).append(f"{item.passage.id} ({item.passage.name})")
        verb = "is lost when one passage is blocked" if what == "single-point" else \
            "is pushed over the limit when one passage is blocked"
        failures.extend(f"{a}: {verb}: {', '.join(ids)}" for a, ids in sorted(by_probe.items()))
    return Verdict(passed=not failures, failures=tuple(failures))


def _chunks(items: Sequence[Passage], count: int) -> list[tuple[Passage, ...]]:
    count = max(1, min(count, len(items)))
    return [tuple(items[i::count]) for i in range(count)] if items else []


# long function: over 80 lines only through its docstring (46 lines of code)
def resilience(
    layout: Layout,
    config: RunConfig,
    *,
    docks: str | Sequence[str] = "all",
    probes: Sequence[str] | str | None = None,
    max_response_s: float | None = None,
    fail_on: Sequence[str] = (),
    jobs: int | None = None,
    scheduler: str | None = None,
    progress: ProgressCallback | None = None,
    grid: planner.OccupancyGrid | None = None,
) -> ResilienceResult:
    """Block each passage of the floor in turn and say which probes it cuts off or pushes over the limit.

    Parameters
    ----------
    layout : Layout
    config : RunConfig
        Planning parameters (the twin is not driven: every time is the kinematic estimate of ``coverage``).
    docks, probes : as for :func:`firetwin.coverage.coverage`
    max_response_s : float, optional
        The limit for "pushed over the limit", seconds.
    fail_on : sequence of ``"single-point"`` / ``"over-limit"``
        What fails the verdict.
    jobs, scheduler : see :func:`firetwin.executor.run_tasks`
        Where the blockages are computed (tasks of several passages each).
    progress : callable, optional
        ``progress(done, total)`` of the tasks.
    grid : OccupancyGrid, optional
        The travel grid when already built.

    Raises
    ------
    ConfigError
        Unknown dock or probe, bad ``max_response_s`` or ``fail_on``, no dock or probe.
    """
    from firetwin.coverage import _probe_list
    from firetwin.stages import grid_stage, prepare_body, run_params
    from reports.preview import geometry_rings

    if max_response_s is not None and not (math.isfinite(max_response_s) and max_response_s > 0):
        raise ConfigError(f"--max-response: {max_response_s!r} must be a positive number of seconds")
    unknown = [f for f in fail_on if f not in FAIL_CHOICES]
    if unknown:
        raise ConfigError(f"--fail-on: {unknown[0]!r} is not a condition of resilience (use {', '.join(FAIL_CHOICES)})")
    if "over-limit" in fail_on and max_response_s is None:
        raise ConfigError("--fail-on over-limit needs --max-response T")
    addresses = _probe_list(layout, probes)
    sources = sources_for(layout, dock=None if docks == "all" else docks)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if grid is None:
        grid = grid_stage(layout, config).grid
    field = source_field(grid, sources, config)
    prepared = prepare_body(layout, grid, config)
    baseline = tuple(respond(a, layout=layout, grid=grid, config=config, sources=sources, field=field,
                             prepared=prepared, bound=False)[0] for a in addresses)
    timings["baseline"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    passages = find_passages(grid, layout, docks_xy=list(sources.xy))
    timings["passages"] = time.perf_counter() - t0
    fields = {name: (dict(v) if isinstance(v, Mapping) else v)
              for name, v in ((n, getattr(layout, n)) for n in TWIN_LAYOUT_FIELDS)}
    context = _Context(fields, config, grid, sources, tuple(r for r in baseline if r.reachable), max_response_s)
    workers = 1 if scheduler is None and resolve_jobs(jobs) == 1 else max(2, resolve_jobs(jobs))
    tasks = [_Task(context, chunk) for chunk in _chunks(passages, 2 * workers)]
    t0 = time.perf_counter()
    results = run_tasks(run_blockage_task, tasks, jobs=jobs, scheduler=scheduler, progress=progress)
    timings["blockages"] = time.perf_counter() - t0
    impacts = sorted((item for chunk in results for item in chunk), key=lambda item: item.passage.id)
    return ResilienceResult(
        drawing=str(layout.source or config.drawing_path),
        params={**run_params(config, grid), "simulate": False, "docks": ", ".join(n or "" for n in sources.names),
                "max_response_s": max_response_s, "probes": len(addresses), "passages": len(passages),
                "fail_on": ", ".join(fail_on)},
        baseline=baseline,
        passages=tuple(impacts),
        verdict=resilience_verdict(impacts, fail_on),
        bounds_m=tuple(float(v) for v in layout.bounds),  # type: ignore[arg-type]
        obstacles=geometry_rings(layout.obstacles),
        docks={n: layout.docks[n] for n in sources.names if n is not None},
        timings_s=timings,
    )
