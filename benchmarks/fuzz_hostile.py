"""Fuzz: hostile drawings and careless invocations (issue 17) against three oracles.

1. Area: an imported obstacle is never smaller than drawn. The truth is worked out here from the generator's own
   parameters with shapely (analytic circles, ellipses, bulge arcs, per-segment polyline widths, block transforms),
   not from the importer; ``missing = truth - imported`` must be (numerically) empty.
2. No PASS through a wall: a tiny room with a wall right across it, drawn in a hostile way (a layer named like an
   ignored one, inside a block on an ignored/off/frozen layer, as a wide or bulged polyline), a dock on one side and
   the probe on the other: ``firetwin plan`` must not find a route (any route crosses the wall).
3. Resources: the issue's cases (nested block bomb, a 999 x 1000 MINSERT, a 10^6-vertex polyline, 300k LINEs,
   1.2M POINTs, checkerboard images, ``/dev/zero`` and FIFOs as inputs) and legit big drawings (the reference
   warehouse tiled 4 x 4) run as ``firetwin import`` in a subprocess with a wall-clock timeout; its peak RSS is
   read from ``os.wait4``. Each must end with exit 0 (legit) or a one-line exit-2 error, within the time and RSS
   budgets.

Random variations: widths, bulges, radii, block nesting depth, scales and rotations, layer names, lowered budgets
(which must give an error naming the budget, never another failure).

Run: ``python benchmarks/fuzz_hostile.py [--count 40] [--seed 1] [--plans 6] [--timeout 60] [--rss-mb 2000]
[--skip-big]``
"""
from __future__ import annotations

import argparse
import math
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import ezdxf  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from shapely import affinity  # noqa: E402
from shapely.geometry import LineString, Point, Polygon, box  # noqa: E402

from cad_import import CadImportError, load_layout  # noqa: E402

ROLE_NAMES = ["INDOOR-WALLS", "TEXTILE-RACKS", "DOORFRAME-COLUMNS", "NOTE-WALLS", "ANNOTATED-SHELVES", "WALLS"]


# ---- subprocess runs with time and RSS limits ----------------------------------------------------------------------
@dataclass
class Run:
    name: str
    rc: int | None  # None: killed at the timeout
    seconds: float
    rss_mb: float
    last_line: str


def _high_water_mb(pid: int) -> float:
    """The peak RSS (VmHWM) of a running process, MB; 0 when it cannot be read."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return 0.0


def run_limited(name: str, args: list[str], timeout: float, env: dict[str, str] | None = None) -> Run:
    """Run ``args`` with a wall-clock timeout; its exit code, time, peak RSS and last stderr line.

    The peak RSS is the child's own VmHWM, polled every 20 ms (``ru_maxrss`` of ``wait4`` would include the
    memory of this process at the fork: Linux keeps the high-water mark across exec), and ``wait4``'s figure when
    /proc cannot be read.
    """
    with tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=err, env=env, start_new_session=True)
        rc: int | None = None
        rusage = None
        peak = 0.0
        while True:
            peak = max(peak, _high_water_mb(proc.pid))
            pid, status, rusage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                rc = os.waitstatus_to_exitcode(status)
                break
            if time.perf_counter() - start > timeout:
                os.killpg(proc.pid, signal.SIGKILL)
                _, status, rusage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.02)
        proc.returncode = rc if rc is not None else -9  # reaped by wait4
        seconds = time.perf_counter() - start
        err.seek(0)
        lines = [line for line in err.read().decode("utf-8", "replace").splitlines() if line.strip()]
    rss = peak if peak > 0 else (rusage.ru_maxrss / 1024.0 if rusage else float("nan"))
    return Run(name, rc, seconds, rss, lines[-1] if lines else "")


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "firetwin.cli", *args]


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


# ---- the big cases -------------------------------------------------------------------------------------------
def _raw_dxf(path: Path, body: "list[str]") -> None:
    """A minimal R12 ASCII DXF with ``body`` (entity tag text) in its ENTITIES section, written without ezdxf."""
    with path.open("w") as out:
        out.write("0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1009\n0\nENDSEC\n0\nSECTION\n2\nENTITIES\n")
        out.writelines(body)
        out.write("0\nENDSEC\n0\nEOF\n")


def _big_lwpolyline(path: Path, xy: np.ndarray) -> None:
    """A drawing of one LWPOLYLINE with the vertices ``xy``: ezdxf writes a 2-vertex one, its vertices are replaced
    in the text (ezdxf itself takes minutes to build a million vertices)."""
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_lwpolyline([(12345.5, 0.0), (12346.5, 0.0)], dxfattribs={"layer": "WALLS"})
    doc.saveas(path)
    text = path.read_text()
    first, last = text.index(" 10\n12345.5\n"), text.index(" 20\n0.0\n", text.index(" 10\n12346.5\n"))
    vertices = "".join(f" 10\n{x:.4f}\n 20\n{y:.4f}\n" for x, y in xy.tolist())
    before, tag, after = text[:first].rpartition(" 90\n2\n")  # the entity's vertex count, the last one before
    head = before + f" 90\n{len(xy)}\n" + after
    path.write_text(head + vertices + text[last + len(" 20\n0.0\n"):])


def big_cases(tmp: Path, *, tiled56: bool = False) -> list[tuple[str, list[str], bool]]:
    """(name, firetwin arguments, legit) of the issue's resource cases; legit ones must import (exit 0)."""
    rng = np.random.default_rng(7)
    cases: list[tuple[str, list[str], bool]] = []
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_line((0, 0), (10, 0), dxfattribs={"layer": "WALLS"})
    angles = np.linspace(0, 2 * math.pi, 4096, endpoint=False)
    doc.blocks.new("L0").add_lwpolyline(np.column_stack((np.cos(angles), np.sin(angles))).tolist(), close=True)
    for level in range(1, 6):
        block = doc.blocks.new(f"L{level}")
        for index in range(10):
            block.add_blockref(f"L{level - 1}", (index * 0.01, 0))
    msp.add_blockref("L5", (5, 5), dxfattribs={"layer": "COLUMNS"})
    doc.saveas(tmp / "bomb_nested_circles.dxf")
    cases.append(("bomb_nested_circles (1e5 copies x 4096 vertices)", ["import", str(tmp / "bomb_nested_circles.dxf")],
                  False))
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_line((0, 0), (10, 0), dxfattribs={"layer": "WALLS"})
    xs = np.linspace(0, 10, 20_000)
    doc.blocks.new("ZIG").add_lwpolyline(np.column_stack((xs, np.sin(xs * 40) * 0.1)).tolist())
    doc.modelspace().add_blockref("ZIG", (0, 0), dxfattribs={"layer": "SHELVES"}).grid(size=(999, 1000),
                                                                                       spacing=(1, 11))
    doc.saveas(tmp / "minsert.dxf")
    cases.append(("MINSERT 999x1000 of a 20k-vertex polyline", ["import", str(tmp / "minsert.dxf")], False))
    _big_lwpolyline(tmp / "lwpolyline_1e6.dxf", np.column_stack((np.arange(1_000_000) * 1e-3, rng.random(1_000_000))))
    cases.append(("one LWPOLYLINE of 1e6 vertices", ["import", str(tmp / "lwpolyline_1e6.dxf")], False))
    coords = rng.random((300_000, 4)) * 100
    _raw_dxf(tmp / "lines_300k.dxf", [f"0\nLINE\n8\nWALLS\n10\n{a:.6f}\n20\n{b:.6f}\n30\n0.0\n11\n{c:.6f}\n21\n{d:.6f}\n"
                                      f"31\n0.0\n" for a, b, c, d in coords.tolist()])
    cases.append(("300k LINEs", ["import", "--units", "m", str(tmp / "lines_300k.dxf")], False))
    body = ["0\nLINE\n8\nWALLS\n10\n0\n20\n0\n30\n0\n11\n10\n21\n0\n31\n0\n"]
    body += [f"0\nPOINT\n8\nPROBES\n10\n{i % 1000 * 0.01:.2f}\n20\n{i // 1000 * 0.01:.2f}\n30\n0\n"
             for i in range(1_200_000)]
    _raw_dxf(tmp / "points_1_2M.dxf", body)
    cases.append(("1.2M POINTs on the probe layer", ["import", "--units", "m", str(tmp / "points_1_2M.dxf")], False))
    from PIL import Image

    for size in (7000, 2000):
        board = (np.add.outer(np.arange(size), np.arange(size)) % 2 * 255).astype(np.uint8)
        Image.fromarray(board, mode="L").save(tmp / f"board{size}.png")
        cases.append((f"checkerboard PNG {size}x{size}", ["import", "--image-width", "45m",
                                                          str(tmp / f"board{size}.png")], False))
    os.mkfifo(tmp / "pipe.dxf")
    os.mkfifo(tmp / "pipe.toml")
    warehouse = ROOT / "warehouse_cad" / "warehouse.dxf"
    cases.append(("--layer-map /dev/zero", ["import", str(warehouse), "--layer-map", "/dev/zero"], False))
    cases.append(("FIFO as the drawing", ["import", str(tmp / "pipe.dxf")], False))
    cases.append(("FIFO as the layer map", ["import", str(warehouse), "--layer-map", str(tmp / "pipe.toml")], False))
    from benchmarks.bench_import import build_tiled

    build_tiled(tmp / "tiled16.dxf", 16)
    cases.append(("reference warehouse tiled 4x4 (16 copies)", ["import", str(tmp / "tiled16.dxf")], True))
    if tiled56:
        build_tiled(tmp / "tiled56.dxf", 56)
        cases.append(("reference warehouse tiled 56 times (bench_import)", ["import", str(tmp / "tiled56.dxf")],
                      True))
    return cases


def check_big(cases: list[tuple[str, list[str], bool]], timeout: float, rss_mb: float) -> list[str]:
    failures = []
    print(f"{'case':52s} {'exit':>5s} {'time s':>7s} {'RSS MB':>7s}  last line")
    for name, args, legit in cases:
        run = run_limited(name, cli(*args), timeout, child_env())
        ok = (run.rc == 0 if legit else run.rc in (0, 2)) and run.seconds <= timeout and run.rss_mb <= rss_mb
        ok = ok and (run.rc != 2 or (run.last_line.startswith("firetwin: ") or "error" in run.last_line.lower()))
        print(f"{name:52s} {str(run.rc):>5s} {run.seconds:7.1f} {run.rss_mb:7.0f}  {run.last_line[:150]}", flush=True)
        if not ok:
            failures.append(f"{name}: exit {run.rc}, {run.seconds:.1f} s, {run.rss_mb:.0f} MB")
    return failures


# ---- random hostile drawings: the area oracle ------------------------------------------------------------------------
def _bulge_arc(p0: tuple[float, float], p1: tuple[float, float], bulge: float, n: int = 2000) -> np.ndarray:
    """Points of the arc from p0 to p1 with ``bulge`` (tan of a quarter of the included angle), p0 excluded."""
    (x0, y0), (x1, y1) = p0, p1
    if bulge == 0:
        return np.array([[x1, y1]])
    theta = 4 * math.atan(bulge)
    chord = math.hypot(x1 - x0, y1 - y0)
    radius = chord / (2 * math.sin(abs(theta) / 2))
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    # the centre lies left of p0->p1 for a counter-clockwise arc smaller than a half turn
    offset = radius * math.cos(abs(theta) / 2) * (1 if (bulge > 0) == (abs(theta) < math.pi) else -1)
    ux, uy = (x1 - x0) / chord, (y1 - y0) / chord
    cx, cy = mx - uy * offset, my + ux * offset
    a0 = math.atan2(y0 - cy, x0 - cx)
    t = np.linspace(0, theta, n + 1)[1:]
    return np.column_stack((cx + radius * np.cos(a0 + t), cy + radius * np.sin(a0 + t)))


def _bulged_ring(vertices: list[tuple[float, float, float]]) -> Polygon:
    points = [vertices[0][:2]]
    for index, (x, y, bulge) in enumerate(vertices):
        nxt = vertices[(index + 1) % len(vertices)]
        points.extend(map(tuple, _bulge_arc((x, y), nxt[:2], bulge)))
    return shapely.make_valid(Polygon(points))


def random_case(rng: random.Random, doc: "ezdxf.document.Drawing") -> list[tuple[str, shapely.Geometry]]:
    """Draw a few random hostile shapes into ``doc``; their true (drawn) areas as (label, geometry) pairs."""
    msp = doc.modelspace()
    truths: list[tuple[str, shapely.Geometry]] = []
    x0 = 0.0
    for _ in range(rng.randint(2, 5)):
        x0 += 20.0  # apart: a ring inside another ring of its layer would be a hole (even-odd), not a test of size
        layer = rng.choice(ROLE_NAMES)
        kind = rng.choice(["bulge_circle", "bulge_poly", "ellipse", "widths", "hatch_arc", "arc", "block"])
        if kind == "bulge_circle":
            r = 10 ** rng.uniform(-1.3, 0.5)
            msp.add_lwpolyline([(x0 - r, 0, 0, 0, 1), (x0 + r, 0, 0, 0, 1)], format="xyseb", close=True,
                               dxfattribs={"layer": layer})
            truths.append((f"bulge circle r={r:.3g} on {layer}", Point(x0, 0).buffer(r, quad_segs=2048)))
        elif kind == "bulge_poly":
            vertices = [(x0, 0, rng.uniform(-1, 1)), (x0 + 3, 0, rng.uniform(-0.8, 0.8)),
                        (x0 + 3, 2, rng.uniform(-0.8, 0.8)), (x0, 2, rng.uniform(-0.8, 0.8))]
            msp.add_lwpolyline([(x, y, 0, 0, b) for x, y, b in vertices], format="xyseb", close=True,
                               dxfattribs={"layer": layer})
            truths.append((f"bulged polygon on {layer}", _bulged_ring(vertices)))
        elif kind == "ellipse":
            a, ratio, angle = rng.uniform(0.2, 4), rng.uniform(0.1, 1.0), rng.uniform(0, math.pi)
            msp.add_ellipse((x0, 0), major_axis=(a * math.cos(angle), a * math.sin(angle)), ratio=ratio,
                            dxfattribs={"layer": layer})
            shape = affinity.scale(Point(0, 0).buffer(1, quad_segs=2048), a, a * ratio)
            truths.append((f"ellipse a={a:.3g} ratio={ratio:.2f} on {layer}",
                           affinity.translate(affinity.rotate(shape, angle, origin=(0, 0), use_radians=True), x0, 0)))
        elif kind == "widths":
            points = [(x0 + i * 1.5, rng.uniform(-1, 1), rng.uniform(0, 0.6), rng.uniform(0, 0.6)) for i in range(4)]
            msp.add_lwpolyline(points, format="xyse", dxfattribs={"layer": layer})
            parts = []
            for (xa, ya, wa, wb), (xb, yb, _, _) in zip(points, points[1:]):
                dx, dy = xb - xa, yb - ya
                length = math.hypot(dx, dy)
                nx, ny = -dy / length, dx / length
                parts.append(Polygon([(xa + nx * wa / 2, ya + ny * wa / 2), (xb + nx * wb / 2, yb + ny * wb / 2),
                                      (xb - nx * wb / 2, yb - ny * wb / 2), (xa - nx * wa / 2, ya - ny * wa / 2)]))
            truths.append((f"per-vertex widths on {layer}", shapely.union_all(parts)))
        elif kind == "hatch_arc":
            r = rng.uniform(0.3, 3)
            hatch = msp.add_hatch(dxfattribs={"layer": "NOGO"})
            edges = hatch.paths.add_edge_path(flags=1)
            edges.add_line((x0 - r, 0), (x0 + r, 0))
            edges.add_arc((x0, 0), r, 0, 180, ccw=True)
            truths.append((f"hatch half disc r={r:.3g}", Point(x0, 0).buffer(r, quad_segs=2048)
                           .intersection(box(x0 - r, 0, x0 + r, r))))
        elif kind == "arc":
            r, start, span = rng.uniform(0.5, 3), rng.uniform(0, 360), rng.uniform(20, 300)
            msp.add_arc((x0, 0), r, start, start + span, dxfattribs={"layer": layer})
            t = np.radians(start + np.linspace(0, span, 4000))
            truths.append((f"arc r={r:.3g} span={span:.0f} on {layer}",
                           LineString(np.column_stack((x0 + r * np.cos(t), r * np.sin(t))))
                           .buffer(0.025, cap_style="flat")))  # the 5 cm default wall (its caps are extra)
        else:
            truths.append(_random_block(rng, doc, x0))
    return truths


def _random_block(rng: random.Random, doc: "ezdxf.document.Drawing", x0: float) -> tuple[str, shapely.Geometry]:
    """A bulge disc on WALLS inside blocks nested 1-3 deep, placed on an ignored, off or frozen layer."""
    name = f"B{len(doc.blocks)}"
    r = rng.uniform(0.2, 1.5)
    doc.blocks.new(name).add_lwpolyline([(-r, 0, 0, 0, 1), (r, 0, 0, 0, 1)], format="xyseb", close=True,
                                        dxfattribs={"layer": "WALLS"})
    scale = 1.0
    for _ in range(rng.randint(0, 2)):
        outer = f"B{len(doc.blocks)}"
        factor = rng.uniform(0.5, 3)
        doc.blocks.new(outer).add_blockref(name, (0, 0), dxfattribs={"xscale": factor, "yscale": factor,
                                                                      "rotation": rng.uniform(0, 360)})
        name, scale = outer, scale * factor
    how = rng.choice(["DOORS", "OFFLAYER", "FROZEN", "TEXT"])
    if how in ("OFFLAYER", "FROZEN") and how not in doc.layers:
        entry = doc.layers.add(how)
        entry.off() if how == "OFFLAYER" else entry.freeze()
    doc.modelspace().add_blockref(name, (x0, 0), dxfattribs={"layer": how})
    return f"WALLS disc r={r * scale:.3g} in a block nest on {how}", Point(x0, 0).buffer(r * scale, quad_segs=2048)


def check_areas(count: int, seed: int, tmp: Path) -> tuple[list[str], dict[str, list[float]]]:
    rng = random.Random(seed)
    failures: list[str] = []
    figures: dict[str, list[float]] = {"excess_ratio": [], "seconds": [], "budget_errors": []}
    for index in range(count):
        doc = ezdxf.new("R2018")
        doc.header["$INSUNITS"] = 6
        truths = random_case(rng, doc)
        path = tmp / f"random_{index}.dxf"
        doc.saveas(path)
        budgets = None
        if rng.random() < 0.25:  # a lowered budget must be refused naming it, never a different failure
            budgets = {rng.choice(["vertices", "entity_vertices", "pieces"]): rng.choice([3, 20, 100])}
        start = time.perf_counter()
        try:
            layout = load_layout(path, budgets=budgets)
        except CadImportError as error:
            if budgets is None or f"import budget {next(iter(budgets))}=" not in str(error):
                failures.append(f"random {index}: {error}")
            else:
                figures["budget_errors"].append(1.0)
            continue
        except Exception as error:  # noqa: BLE001 - any other failure is a bug the fuzz reports
            failures.append(f"random {index}: {type(error).__name__}: {error}")
            continue
        figures["seconds"].append(time.perf_counter() - start)
        for label, truth in truths:
            missing = shapely.difference(truth, layout.obstacles).area
            if missing > 1e-7 * max(1.0, truth.area) + 1e-9:
                failures.append(f"random {index}: {label}: {missing:.3g} m^2 of {truth.area:.4g} m^2 missing")
            near = layout.obstacles.intersection(truth.buffer(0.05))
            figures["excess_ratio"].append(near.area / truth.area - 1.0)
    return failures, figures


# ---- no PASS through a wall -------------------------------------------------------------------------------------------
def wall_room(rng: random.Random, path: Path, *, control: bool = False) -> str:
    """A 10 x 6 m room, dock left, probe P-1 right, and a wall across x = 5 drawn in a random hostile style."""
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    for start, end in (((0, 0), (10, 0)), ((10, 0), (10, 6)), ((10, 6), (0, 6)), ((0, 6), (0, 0))):
        msp.add_line(start, end, dxfattribs={"layer": "WALLS"})  # lines: a closed polyline would be a filled block
    dock = doc.blocks.new("DOCK")
    dock.add_lwpolyline([(-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2)], close=True)
    dock.add_attdef("NAME", (0, 0))
    msp.add_blockref("DOCK", (2, 3), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D1"})
    probe = doc.blocks.new("PROBE")
    probe.add_circle((0, 0), 0.05)
    probe.add_attdef("ADDRESS", (0, 0))
    msp.add_blockref("PROBE", (8, 3), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": "P-1"})
    style = rng.choice(["layer-name", "block-on-doors", "block-on-off", "widths", "bulge-stadium"])
    if control:
        style = "none (control)"
    elif style == "layer-name":
        msp.add_line((5, -0.5), (5, 6.5), dxfattribs={"layer": rng.choice(["INDOOR-WALLS", "NOTE-WALLS"])})
    elif style.startswith("block"):
        block = doc.blocks.new("PARTITION")
        block.add_line((0, -0.5), (0, 6.5), dxfattribs={"layer": "WALLS"})
        layer = "DOORS" if style == "block-on-doors" else "OFFLAYER"
        if layer == "OFFLAYER":
            doc.layers.add(layer).off()
        msp.add_blockref("PARTITION", (5, 0), dxfattribs={"layer": layer})
    elif style == "widths":
        width = rng.uniform(0.2, 0.6)
        msp.add_lwpolyline([(5, -0.5, width, width), (5, 6.5, width, width)], format="xyse",
                           dxfattribs={"layer": "WALLS"})
    else:
        msp.add_lwpolyline([(4.9, 0, 0, 0, 0), (5.1, 0, 0, 0, 0), (5.1, 6, 0, 0, 0), (4.9, 6, 0, 0, 0)],
                           format="xyseb", close=True, dxfattribs={"layer": "WALLS"})
    doc.saveas(path)
    return style


def check_walls(plans: int, seed: int, timeout: float, tmp: Path) -> tuple[list[str], list[Run]]:
    rng = random.Random(seed + 1)
    failures, runs = [], []
    for index in range(plans + 1):
        path = tmp / f"room_{index}.dxf"
        control = index == plans  # the same room without the wall: the route must be found
        style = wall_room(rng, path, control=control)
        run = run_limited(f"room {index} ({style})", cli("plan", str(path), "--dock", "D1", "--probe", "P-1",
                                                         "--out", str(tmp / f"out_{index}"), "--quiet"),
                          timeout, child_env())
        runs.append(run)
        print(f"plan through a wall drawn as {style:14s}: exit {run.rc}, {run.seconds:.1f} s: {run.last_line[:140]}")
        if control and run.rc != 0:
            failures.append(f"control room without the wall: exit {run.rc} ({run.last_line[:200]})")
        elif not control and run.rc == 0:
            failures.append(f"room {index} ({style}): plan found a route through the wall (exit 0)")
        elif not control and not any(word in run.last_line.lower() for word in (
                "no path", "unreachable", "connected to the start")):
            failures.append(f"room {index} ({style}): failed for another reason: {run.last_line[:200]}")
    return failures, runs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=40, help="random drawings for the area oracle (default 40)")
    parser.add_argument("--plans", type=int, default=6, help="rooms with a wall across for `firetwin plan` (6)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=60.0, help="wall-clock budget per big case, s (60)")
    parser.add_argument("--rss-mb", type=float, default=2000.0, help="peak RSS budget per big case, MB (2000)")
    parser.add_argument("--skip-big", action="store_true", help="leave out the issue's big resource cases")
    parser.add_argument("--only-big", action="store_true", help="only the issue's big resource cases")
    parser.add_argument("--tiled56", action="store_true", help="also the 56-copy warehouse of bench_import (slow)")
    args = parser.parse_args(argv)
    failures: list[str] = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        if args.only_big:
            args.count = args.plans = 0
        area_failures, figures = check_areas(args.count, args.seed, tmp)
        failures += area_failures
        excess = figures["excess_ratio"]
        print(f"area oracle: {args.count} random drawings, {len(excess)} shapes checked, "
              f"{len(figures['budget_errors'])} refused by a lowered budget (named), {len(area_failures)} failures; "
              f"area over drawn: median {statistics.median(excess or [0]) * 100:.3f} %, "
              f"max {max(excess or [0]) * 100:.3f} %, min {min(excess or [0]) * 100:.4f} %; "
              f"load_layout median {statistics.median(figures['seconds'] or [0]):.2f} s")
        if args.plans:
            wall_failures, runs = check_walls(args.plans, args.seed, args.timeout * 3, tmp)
            failures += wall_failures
            through = sum(1 for run in runs[:-1] if run.rc == 0)
            print(f"wall oracle: {args.plans} rooms with a wall across (+1 control without it), {through} routes "
                  f"through a wall, {len(wall_failures)} failures", flush=True)
        if not args.skip_big:
            started = time.perf_counter()
            cases = big_cases(tmp, tiled56=args.tiled56)
            print(f"generated {len(cases)} big cases in {time.perf_counter() - started:.0f} s", flush=True)
            failures += check_big(cases, args.timeout, args.rss_mb)
    for failure in failures:
        print(f"FAIL {failure}")
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
