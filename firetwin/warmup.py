"""The first run after an install: compile the planner's numba kernels in parallel, saying so, then load them.

The planner's kernels are numba functions with ``cache=True``: a run loads their machine code from numba's disk
cache in about a second, but the first run after an install (or after an upgrade of numba, Python or the kernels)
has to compile them: about 11 s of CPU for ``firetwin run`` (``benchmarks/bench_first_run.py``: 20-21 s of CPU
cold against 8.8 s warm; the kernels of the run's own search and smoothing only, one signature per argument type
the run passes). :func:`warm` makes that first run

1. say what it is doing: one line on stderr (also without a terminal), and a progress line of the kernels compiled
   on a terminal (:func:`set_announce`, called by the commands' progress bar; silent with ``--quiet`` and for
   library callers);
2. compile in parallel: the warm-up workload (:func:`workload`: a small room, the run's search and smoothing) is
   first run with the kernels as plain Python functions, which records the argument types of every top-level
   kernel call without compiling anything; the recorded (kernel, signature) pairs are then compiled by one
   worker process per idle core, each writing numba's cache (on a busy machine: one after the other in this
   process, counted on the progress line); finally the workload runs for real and loads everything.

A wheel built from the source (``pip install .``) ships the default run's kernels compiled (``setup.py`` runs
:func:`prebuild` on the built tree): numba 0.68 keys a cache index on the source file's content hash (not its
mtime), the numba and Python versions and the CPU's name and features, and looks for it in ``__pycache__`` beside
the source, so the shipped index is valid where the wheel was built (``pip install .`` builds it on the machine it
installs on) when the install resolved the numba the build did. Everywhere else (another CPU, another numba, a
read-only install folder, where numba uses ``~/.cache/numba``) numba ignores it and this module's compile runs as
described above. Why not the alternatives: numba's ahead-of-time compiler (``numba.pycc``) is deprecated; wheels
have no post-install hook; kernels without a JIT would make every warm run far slower. The numba cache decides
validity itself: anything here that goes wrong (a numba internal that moved, a worker that fails) only falls back
to the ordinary serial compile of the workload, never to wrong code.

A stamp file beside numba's cache records a completed warm-up for this numba, Python, CPU and kernel source, so a
warm run skips the recording and starts no process.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

#: the modules of the planner's numba dispatchers (the first one re-exports the searches, smoothings and rasters):
#: the stamp's key reads their source, the recording replaces every dispatcher in them by its Python function
KERNEL_MODULES = ("planner._kernels", "planner._costfield_kernels", "planner._search_kernels",
                  "planner._smooth_kernels", "planner._raster_kernels", "planner._heap", "planner._moves",
                  "planner._route_kernels", "planner.timed_sweep", "twin._clearance", "twin._tracking")

#: the commands that plan (and so load or compile the kernels)
PLANNING_COMMANDS = ("run", "plan", "alarm", "coverage", "sweep", "export-map", "resilience")

#: a recorded top-level kernel call: (module, function name, argument types)
Signature = tuple[str, str, tuple[Any, ...]]

_ANNOUNCE = False
_ANNOUNCED = False


def set_announce(enabled: bool) -> None:
    """Whether a compile is announced on stderr (the CLI turns it on unless ``--quiet``, when a command starts).

    Turned on with nothing compiled yet, it says so at once (a first run's first line, before the drawing is read).
    """
    global _ANNOUNCE
    _ANNOUNCE = bool(enabled)
    if _ANNOUNCE and not _ANNOUNCED and not _is_warm(_stamp_path()) and _never_compiled():
        _say_first_run()


def _cache_folders() -> list[Path]:
    """Where numba may keep the kernels' cache, found without importing numba: ``NUMBA_CACHE_DIR``, the planner's
    ``__pycache__``, numba's user cache folder."""
    import importlib.util

    if os.environ.get("NUMBA_CACHE_DIR"):  # numba then uses this folder only
        return [Path(os.environ["NUMBA_CACHE_DIR"])]
    folders = []
    spec = importlib.util.find_spec("planner")
    if spec is not None and spec.origin:
        folders.append(Path(spec.origin).parent / "__pycache__")
    folders.append(Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "numba")
    return folders


def talks_while_loading(argv: list[str]) -> bool:
    """Whether the command line ``argv`` is a planning command that shows what it does (not ``--quiet``/``-q``, not
    ``--help``): the first-run notice (:func:`early_notice`) and the loading line on a terminal
    (:func:`firetwin.console.loading_status`) are for these only."""
    command = next((item for item in argv if not item.startswith("-")), None)
    return command in PLANNING_COMMANDS and not any(item in ("--quiet", "-q", "--help", "-h") for item in argv)


def early_notice(argv: list[str]) -> None:
    """Before the command line is parsed (which loads numba): for a planning command without ``--quiet``/``-q``,
    when no warm-up was ever completed in any folder numba may use (a first run after an install), say at once that
    this run loads and compiles first."""
    if not talks_while_loading(argv):
        return
    for folder in _cache_folders():
        with contextlib.suppress(OSError):
            if folder.is_dir() and next(folder.rglob("firetwin-warm-*"), None) is not None:
                return
    _say_first_run()


def _never_compiled() -> bool:
    """No kernel of the planner has a numba cache index yet (a sure first run; False when it cannot be told)."""
    try:
        kernels = _dispatchers(_modules()[0]).values()
        return not any(Path(k._cache._cache_file._index_path).is_file() for k in kernels)
    except Exception:  # a numba internal moved
        return False


def missing(items: list[Signature]) -> list[Signature]:
    """The recorded signatures numba's cache does not hold (all of them when that cannot be told)."""
    absent = []
    for item in items:
        kernel = getattr(importlib.import_module(item[0]), item[1])
        try:
            found = kernel._cache.load_overload(item[2], kernel.targetctx) is not None
        except Exception:  # a numba internal moved
            found = False
        if not found:
            absent.append(item)
    return absent


def _say_first_run() -> None:
    global _ANNOUNCED
    if not _ANNOUNCED:
        _ANNOUNCED = True
        print("firetwin: first run after an install: loading the libraries and compiling the route planner's kernels "
              "once (about 10-60 s); later runs load them from numba's cache", file=sys.stderr, flush=True)


def _dispatchers(module: Any) -> dict[str, Any]:
    return {name: value for name, value in vars(module).items()
            if hasattr(value, "py_func") and hasattr(value, "signatures") and hasattr(value, "compile")}


def _importers() -> list[Any]:
    """The loaded modules of Firetwin's packages other than the kernel modules (where a kernel may be imported by
    name)."""
    own = ("planner", "firetwin", "twin", "cad_import", "reports", "basis")
    return [module for name, module in list(sys.modules.items())
            if module is not None and name.split(".")[0] in own and name not in KERNEL_MODULES]


def _modules() -> list[Any]:
    return [importlib.import_module(name) for name in KERNEL_MODULES]


# ----------------------------------------------------------------------------------------------- the stamp
def _key() -> str:
    """numba, Python, the CPU numba compiles for and the kernels' source: what a compiled cache is valid for."""
    import numba
    from numba.core.registry import cpu_target

    digest = hashlib.sha256()
    digest.update(f"{numba.__version__}|{sys.version}|{cpu_target.target_context.codegen().magic_tuple()}".encode())
    for module in _modules():
        digest.update(Path(module.__file__).read_bytes())
    digest.update(Path(__file__).read_bytes())  # the workload: which signatures a warm-up compiles
    return digest.hexdigest()[:20]


def _stamp_path(variant: str = "") -> Path | None:
    """``firetwin-warm-KEY[-VARIANT]`` in the folder numba caches the kernels in (None when it cannot be found
    out); ``variant`` names the workload (:func:`workload`'s search and smoothing)."""
    try:
        kernel = next(iter(_dispatchers(_modules()[0]).values()))
        return Path(kernel._cache._cache_path) / f"firetwin-warm-{_key()}{'-' + variant if variant else ''}"
    except Exception:  # a numba internal moved: no stamp, the workload still warms (serially)
        return None


def _is_warm(stamp: Path | None) -> bool:
    if stamp is None:
        return False
    try:
        indexes = stamp.read_text(encoding="utf-8").split("\n")
    except OSError:
        return False
    return all((stamp.parent / index).is_file() for index in indexes if index)


def _relative(path: str, folder: Path) -> str:
    """``path`` relative to ``folder`` (as given where it cannot be: another drive)."""
    try:
        return os.path.relpath(path, folder)
    except ValueError:
        return path


def _write_stamp(stamp: Path | None) -> None:
    if stamp is None:
        return
    indexes = []
    for module in _modules():
        for kernel in _dispatchers(module).values():
            index = getattr(getattr(getattr(kernel, "_cache", None), "_cache_file", None), "_index_path", None)
            if kernel.signatures and index:  # relative to the stamp, so that a cache built in a wheel moves with
                indexes.append(_relative(str(index), stamp.parent))  # it (planner/ and twin/ stay side by side)
    from basis.atomic import write_atomic

    with contextlib.suppress(OSError):
        write_atomic(stamp, "\n".join(indexes) + "\n")


# ----------------------------------------------------------------------------------------------- the workload
def workload(algorithm: str = "astar", smoothing: str = "inflection-floyd") -> None:
    """The kernels a planning command calls, once each with the argument types the command passes them.

    On a small room with a shelf (a grid of a few thousand cells at the default cell size): the robot-body route
    of the main planner (``algorithm`` and ``smoothing``, as :func:`firetwin.stages.plan_route` plans it), the
    conventional baselines (4- and 8-way A*, unsmoothed) with and without the expanded cells, and the cost fields
    of the three move sets. Only the main planner's own search and smoothing are compiled: a run that uses no Jump
    Point Search or all-nodes smoothing does not wait for them (they compile on the first call of a run that does).
    """
    from firetwin.config import RunConfig
    from firetwin.robot import body_for
    from planner.body import body_plan
    from planner.costfield import cost_field

    config = RunConfig(algorithm=algorithm, smoothing=smoothing)
    layout, grid, start, goal = _small_room(config)
    body = body_plan(layout, start, goal, body=body_for(config), cell_m=config.cell_m, moves=config.moves,
                     smoothing=smoothing, algorithm=algorithm, rasterisation=config.rasterisation, grid=grid,
                     start_heading_rad=0.0)
    _route_workload(layout, grid, config, start, body.smoothed_xy)
    import planner

    for moves in ("4", "8"):
        for keep in (False, True):
            planner.plan(grid, start, goal, moves=moves, smoothing="none", keep_expanded=keep)
    for keep in (False, True):
        planner.plan(grid, start, goal, moves=config.moves, smoothing=smoothing, keep_expanded=keep,
                     algorithm=algorithm)
    for moves in ("4", "8", "8-safe"):  # the cost fields every body route and coverage read their routes from
        cost_field(grid, [start, (6.8, 1.0)], moves=moves).path_to(grid.world_to_cell((6.8, 5.0)))


def _route_workload(layout: Any, grid: Any, config: Any, start: tuple[float, float], path_xy: Any) -> None:
    """What every probe's route adds to the body plan: the approach point (its look-back and final-turn checks)
    and the timed route (its swept-footprint kernels)."""
    import math

    from firetwin.robot import approach_model, body_for
    from planner.approach import choose_approach
    from planner.costfield import cost_field
    from planner.timed import timed_route
    from twin.types import RobotSpec

    field = cost_field(grid, [start], moves=config.moves)
    choose_approach(grid, field, (4.0, 3.0), radius_m=config.approach_radius_m, model=approach_model(config),
                    source_headings=[0.0])
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    try:
        timed = timed_route(layout, path_xy, 0.0, math.pi / 2, robot, config.safety_m,
                            tracking_margin_m=body_for(config).tracking_margin_m)
    except ValueError:  # the room always has a timed route; the kernels are compiled either way
        return
    _twin_workload(layout, robot, timed)


def _twin_workload(layout: Any, robot: Any, timed: Any) -> None:
    """The twin's own kernels, without PyBullet (which the wheel build does not have): the timed follower's
    tracking (a few commands along the route), the run loop's contact guard distance and the cross-track error."""
    import numpy as np
    import shapely

    from planner.body_turns import ObstacleIndex
    from twin._clearance import footprint_distance, points_to_polyline
    from twin.controller import TimedFollower

    follower = TimedFollower(timed, robot)
    samples = np.asarray(timed.profile.samples, dtype=np.float64)
    for row in samples[:: max(1, len(samples) // 3)][:3].tolist():
        follower.command(row[1], row[2], row[3], 0.5, 1 / 60)
    index = ObstacleIndex(shapely.GeometryCollection(list(shapely.get_parts(layout.obstacles))))
    x, y = (float(v) for v in samples[0, 1:3])
    footprint_distance(x, y, 0.0, robot.length_m / 2, robot.width_m / 2, *index._kernel_arrays())
    points_to_polyline(np.ascontiguousarray(samples[:, 1:3]), np.ascontiguousarray(samples[:, 1:3]))


def extras_workload() -> None:
    """The kernels only some commands call: the diagnosis of a blocked route and ``resilience``'s pinch points
    (widest-path tree, pinch, flood fill), a blocked probe's widest approach, the timed route's clearances at
    single poses. The wheel ships them compiled (:func:`prebuild`), so that those commands start warm too; a run
    does not wait for them (:func:`workload` leaves them out)."""
    import math

    import numpy as np

    from firetwin.config import RunConfig
    from planner.approach import _widest_to_disk
    from planner.costfield import cost_field
    from planner.diagnose import pinch_point, reachable_mask
    from planner.timed import SweptCheck
    from twin.types import RobotSpec

    config = RunConfig()
    layout, grid, start, goal = _small_room(config)
    pinch_point(grid, start, goal, moves=config.moves)
    reachable_mask(grid, start, moves=config.moves)
    _widest_to_disk(grid, cost_field(grid, [start], moves=config.moves), goal, config.approach_radius_m)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    check = SweptCheck(layout.obstacles, robot)
    check.poses(np.array([start, goal]), np.array([0.0, math.pi / 2]), at_least_m=config.safety_m)


def _small_room(config: Any) -> tuple[Any, Any, tuple[float, float], tuple[float, float]]:
    """The workloads' room: 8 x 6 m inside a wall, one shelf in the middle; its planning grid, a start and a goal on
    either side of the shelf."""
    import shapely

    from cad_import import Layout

    room = shapely.box(0.0, 0.0, 8.0, 6.0).exterior.buffer(0.05)
    layout = Layout.from_polygons({"WALLS": room, "SHELVES": shapely.box(3.5, 2.0, 4.5, 4.0)})
    return layout, planner_grid(layout, config), (1.2, 3.0), (6.8, 3.0)


def planner_grid(layout: Any, config: Any) -> Any:
    """The planning grid of ``layout`` as :func:`firetwin.stages.grid_stage` builds it (without its warm-up)."""
    import planner

    return planner.OccupancyGrid.from_layout(layout, config.cell_m, clearance_m=config.clearance_m,
                                             rasterisation=config.rasterisation,
                                             margin_m=config.clearance_m + 2 * config.cell_m)


# ----------------------------------------------------------------------------------------------- recording
@contextlib.contextmanager
def _as_python(record: list[Signature]) -> Iterator[None]:
    """Replace every kernel by its Python function for the duration; top-level calls append their signature.

    Every dispatcher of every kernel module is replaced, the helpers that kernels call too (the heap, the move
    table): a kernel run as Python calls them as Python, so that recording compiles nothing (with the helpers
    left compiled it compiled them and numba's own overloads, 9 s of CPU, measured). A call is recorded under the
    kernel's own module and name, so an alias (``read_back``, ``_kernels.astar_padded``) is one signature.
    """
    import numba

    typeof: Callable[[Any], Any] = numba.typeof  # numba ships no type hints
    depth = [0]
    saved: list[tuple[Any, str, Any]] = []

    def wrap(module_name: str, name: str, kernel: Any) -> Callable[..., Any]:
        home = (kernel.py_func.__module__, kernel.py_func.__name__)
        if getattr(importlib.import_module(home[0]), home[1], None) is not kernel:
            home = (module_name, name)

        @functools.wraps(kernel.py_func)
        def call(*args: Any, **kwargs: Any) -> Any:
            if depth[0] == 0:
                if kwargs:
                    raise TypeError(f"{name}: keyword arguments are not recorded")
                record.append((home[0], home[1], tuple(typeof(arg) for arg in args)))
            depth[0] += 1
            try:
                return kernel.py_func(*args, **kwargs)
            finally:
                depth[0] -= 1

        return call

    wrappers: dict[int, Callable[..., Any]] = {}  # id(kernel) -> its wrapper
    originals: dict[int, Any] = {}  # id(wrapper) -> its kernel
    try:
        for module in _modules():
            for name, kernel in _dispatchers(module).items():
                wrappers[id(kernel)] = wrapper = wrap(module.__name__, name, kernel)
                originals[id(wrapper)] = kernel
                saved.append((module, name, kernel))
                setattr(module, name, wrapper)
        # a module that imported a kernel by name (``from planner._route_kernels import straighten_keep``) holds the
        # dispatcher itself: it is replaced there too, else calling it would compile it against the Python helpers
        for module in _importers():
            for name, value in list(vars(module).items()):
                replacement = wrappers.get(id(value))
                if replacement is not None and value is not replacement:
                    saved.append((module, name, value))
                    setattr(module, name, replacement)
        yield
    finally:
        for module, name, kernel in reversed(saved):
            setattr(module, name, kernel)
        # a module first imported during the recording took the wrappers by name: it gets the kernels back too
        for module in _importers():
            for name, value in list(vars(module).items()):
                kernel = originals.get(id(value))
                if kernel is not None:
                    setattr(module, name, kernel)


def record_signatures(workload: Callable[[], None]) -> list[Signature]:
    """The distinct top-level kernel calls of ``workload``, found by running it without compiling anything."""
    record: list[Signature] = []
    with _as_python(record):
        workload()
    unique: dict[tuple[str, str, str], Signature] = {}
    for item in record:
        unique.setdefault((item[0], item[1], str(item[2])), item)
    return list(unique.values())


# ----------------------------------------------------------------------------------------------- compiling
def compile_one(item: Signature) -> float:
    """Compile one kernel for one signature (in a worker process; numba writes its cache). Returns CPU seconds."""
    module_name, name, types = item
    kernel = getattr(importlib.import_module(module_name), name)
    t0 = time.process_time()
    kernel.compile(types)
    return time.process_time() - t0


def _cost(item: Signature) -> int:
    """A compile-time guess for ordering the work (the longest first): the kernel's source length."""
    import inspect

    try:
        return len(inspect.getsource(getattr(importlib.import_module(item[0]), item[1]).py_func))
    except (OSError, TypeError, AttributeError):
        return 0


def _buckets(items: list[Signature], count: int) -> list[list[Signature]]:
    """``items`` in ``count`` groups of about equal guessed cost (the longest first, each to the lightest group)."""
    groups: list[list[Signature]] = [[] for _ in range(count)]
    loads = [0] * count
    for item in sorted(items, key=_cost, reverse=True):
        lightest = loads.index(min(loads))
        groups[lightest].append(item)
        loads[lightest] += _cost(item) or 1
    return [group for group in groups if group]


def compile_parallel(items: list[Signature], *, workers: int | None = None,
                     on_done: Callable[[int, int], None] | None = None) -> None:
    """Compile ``items`` in ``workers`` worker processes (default: one per core; ``python -m firetwin.warmup``,
    which imports nothing of the caller's script), each writing numba's cache.

    Raises
    ------
    RuntimeError
        A worker failed (its stderr in the message).
    """
    import pickle
    import subprocess
    import threading

    count = max(1, min(workers or os.cpu_count() or 1, len(items)))
    done = [0]
    lock = threading.Lock()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}

    def run(group: list[Signature], errors: list[str]) -> None:
        proc = subprocess.Popen([sys.executable, "-m", "firetwin.warmup"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        assert proc.stdin is not None and proc.stdout is not None and proc.stderr is not None
        proc.stdin.write(pickle.dumps(group))
        proc.stdin.close()
        for _ in proc.stdout:
            with lock:
                done[0] += 1
                if on_done is not None:
                    on_done(done[0], len(items))
        error = proc.stderr.read().decode("utf-8", "replace")
        if proc.wait() != 0:
            errors.append(error.strip().splitlines()[-1] if error.strip() else f"exit {proc.returncode}")

    errors: list[str] = []
    threads = [threading.Thread(target=run, args=(group, errors), daemon=True) for group in _buckets(items, count)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    if errors:
        raise RuntimeError("; ".join(errors))


def _worker() -> int:
    """``python -m firetwin.warmup``: compile the pickled signatures on stdin, one line on stdout per kernel."""
    import pickle

    for item in pickle.loads(sys.stdin.buffer.read()):
        compile_one(item)
        print(item[1], flush=True)
    return 0


def _announcer(total: int) -> tuple[Callable[[int, int], None], Callable[[], None]]:
    _say_first_run()
    if not sys.stderr.isatty():
        return (lambda done, total: None), (lambda: None)
    from tqdm import tqdm

    bar = tqdm(total=total, file=sys.stderr, leave=False, desc="compiling kernels",
               bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}]")

    def update(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    return update, bar.close


@contextlib.contextmanager
def _exclusive(stamp: Path | None) -> Iterator[None]:
    """One process at a time compiles into a cache folder (a second one, e.g. a parallel test worker, waits and
    then finds the kernels compiled); no lock where ``fcntl`` or the folder is missing."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    handle = None
    if stamp is not None:
        with contextlib.suppress(OSError):
            stamp.parent.mkdir(parents=True, exist_ok=True)
            handle = open(stamp.parent / "firetwin-warm.lock", "a+b")
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
    try:
        yield
    finally:
        if handle is not None:
            handle.close()  # releases the lock


def warm(workload: Callable[[], None], variant: str = "") -> None:
    """Run ``workload`` (which calls every kernel a run needs) with the kernels compiled; see the module docstring.

    On a warm cache this is the workload itself (the kernels load from numba's cache). On a cold one the
    signatures are recorded, compiled in parallel and announced (:func:`set_announce`), then the workload loads
    them. ``FIRETWIN_SERIAL_WARMUP=1`` skips the parallel compile (the workload then compiles in this process).
    ``variant`` names the workload in the stamp (each workload has its own).
    """
    stamp = _stamp_path(variant)
    if _is_warm(stamp) or os.environ.get("FIRETWIN_SERIAL_WARMUP") == "1":
        workload()
        if stamp is not None and not stamp.exists():
            _write_stamp(stamp)
        return
    with _exclusive(stamp):
        if _is_warm(stamp):  # another process compiled them while this one waited
            workload()
            return
        _compile_first(workload, stamp)


def spare_cores() -> int:
    """Cores not busy (cores minus the 1-minute load average, rounded): worker processes only pay off on idle cores;
    on a saturated machine they add process start-ups and duplicate compiles (measured: 56 s CPU against 40 s serial
    at load 16 on 2 cores), so 1 there means compile in this process."""
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (OSError, AttributeError):
        load = 0.0
    return max(1, min(cores, int(cores - load + 0.5)))


def _compile_first(workload: Callable[[], None], stamp: Path | None) -> None:
    t0 = time.perf_counter()
    try:
        items = missing(record_signatures(workload))
    except Exception:  # a kernel that cannot run as plain Python: compile serially below
        items = []
    workers = spare_cores()
    update, close = (_announcer(len(items)) if _ANNOUNCE and items else ((lambda d, t: None), (lambda: None)))
    try:
        if items and workers > 1:
            compile_parallel(items, workers=workers, on_done=update)
        else:  # no spare core: one signature after the other in this process, the progress line counting them
            for done, item in enumerate(items, 1):
                compile_one(item)
                update(done, len(items))
    except Exception:  # a worker failed (e.g. no process could start): the workload compiles what is missing
        pass
    finally:
        close()
    workload()
    _write_stamp(stamp)
    if _ANNOUNCE and items:
        print(f"firetwin: {len(items)} kernels compiled in {time.perf_counter() - t0:.1f} s", file=sys.stderr,
              flush=True)


#: the searches and smoothings whose kernels a wheel ships compiled (:func:`prebuild`): the default run's, and the
#: other search and smoothing of the run options (``--algorithm jps``, ``--smoothing all-nodes``)
PREBUILT_VARIANTS = (("astar", "inflection-floyd"), ("jps", "all-nodes"))


def prebuild() -> int:
    """``python -m firetwin.warmup --prebuild``: compile the kernels of :data:`PREBUILT_VARIANTS` into numba's cache
    beside the planner's source (``planner/__pycache__``), with their stamps; the wheel build runs this
    (``setup.py``), so that the first run after ``pip install .`` loads the kernels instead of compiling them."""
    set_announce(True)
    t0 = time.process_time()
    variants: list[tuple[str, Callable[[], None]]] = [
        (f"{algorithm}-{smoothing}", functools.partial(workload, algorithm, smoothing))
        for algorithm, smoothing in PREBUILT_VARIANTS]  # as firetwin.stages.ensure_warm warms a run
    for variant, job in [*variants, ("extras", extras_workload)]:
        warm(job, variant=variant)
        stamp = _stamp_path(variant)
        if not _is_warm(stamp):
            print(f"firetwin: the kernels' cache was not completed in {stamp}", file=sys.stderr)
            return 1
    print(f"firetwin: kernels compiled into {stamp.parent if stamp else '?'} ({time.process_time() - t0:.1f} s CPU "
          "in this process)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(prebuild() if sys.argv[1:] == ["--prebuild"] else _worker())
