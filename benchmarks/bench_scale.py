"""Distribution-centre scale: coverage on the reference warehouse tiled 1x, 2x2 and 4x4 (issue 21).

The tiling is generated in code from ``warehouse_cad/warehouse.dxf`` (nothing large is committed): the modelspace
entities of the drawing are copied ``n x n`` times at the floor's pitch (44.76 x 40.00 m) with ezdxf, leaving out
the inner walls (each copy's perimeter wall rings; one perimeter wall encloses the whole floor) and the
dimensions; every probe address and dock name is made unique per tile (``T<col><row>-P-001``); one dock (the
reference drawing's, renamed) in every 2 x 2 block of tiles, so the 4x4 tiling has 179.5 x 160.5 m, 672 probes and
4 docks.

Figures printed (medians of ``--repeat`` runs, every ratio measured in this one run):

1. per tiling: grid size, grid build time, cost-field time, routes time (``coverage.json`` ``timings_s.routes``
   of ``firetwin.coverage.coverage(..., sim="none")``), peak RSS of the process so far, and routes / routes(1x);
2. the same-routes check: on a sample of probes, the per-probe single plan (``planner.body.body_plan``) against
   the batch (``planner.body.body_plans``): length, inflection points and cells identical;
3. with ``--sim-probes N``: ``coverage --sim all`` of N probes of the 2x2 tiling at ``--jobs 1`` and ``--jobs K``,
   and on a local Dask cluster started as an operator would (``dask scheduler`` + ``dask worker`` processes on
   127.0.0.1, torn down at the end): times, speed-up and identical results.

Usage: ``python benchmarks/bench_scale.py [--tiles 1,2,4] [--repeat 3] [--cell 0.1] [--sample 40]
[--sim-probes 8] [--jobs 2] [--skip-dask]``.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: the reference floor's pitch (its inner ring), drawing units (cm)
PITCH_X, PITCH_Y = 4476.0, 4000.0
WALL = 24.0


def build_tiling(path: Path, tiles: int) -> tuple[int, int]:
    """Write the reference warehouse tiled ``tiles x tiles`` to ``path``; return (probes, docks)."""
    import ezdxf

    doc = ezdxf.readfile(ROOT / "warehouse_cad" / "warehouse.dxf")
    msp = doc.modelspace()
    originals = list(msp)
    kept = [e for e in originals
            if e.dxftype() not in ("DIMENSION", "MTEXT")
            and not (e.dxftype() == "LWPOLYLINE" and e.dxf.layer == "WALLS")]
    probes = docks = 0
    for col in range(tiles):
        for row in range(tiles):
            dx, dy = col * PITCH_X, row * PITCH_Y
            tag = f"T{col}{row}-" if tiles > 1 else ""
            for entity in kept:
                if entity.dxf.layer == "DOCK" and (col % 2 or row % 2):
                    continue  # one dock per 2 x 2 block of tiles
                clone = entity.copy()
                clone.translate(dx, dy, 0.0)
                msp.add_entity(clone)
                if clone.dxftype() == "INSERT":
                    for attrib in clone.attribs:
                        if attrib.dxf.tag in ("ADDRESS", "NAME"):
                            attrib.dxf.text = tag + attrib.dxf.text
                            probes += attrib.dxf.tag == "ADDRESS"
                            docks += attrib.dxf.tag == "NAME"
    for entity in originals:  # the tiles are made of copies; the originals go
        msp.delete_entity(entity)
    width, height = tiles * PITCH_X, tiles * PITCH_Y
    outer = [(-WALL, -WALL), (width + WALL, -WALL), (width + WALL, height + WALL), (-WALL, height + WALL)]
    inner = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
    for ring in (outer, inner):
        msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "WALLS"})
    doc.saveas(path)
    return probes, docks


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far, MB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
