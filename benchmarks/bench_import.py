"""Benchmark: import a drawing of >= 20,000 entities with ``cad_import.load_layout`` (target: median < 2 s).

The drawing is the reference warehouse (``warehouse_cad.generate.build_document``) tiled as explicit copies of its
modelspace entities on a grid of 50 m cells, written once to a temporary DXF file. The timing covers everything
``load_layout`` does (reading the file with ezdxf, block expansion, polygon assembly); the bare ``ezdxf.readfile``
time of the same file is measured in the same run for comparison.

It also times ``load_image`` on a 1000 x 1000 px raster of the warehouse (``warehouse_cad.generate.raster_array``
resampled; target: well under 2 s).

Run: ``cd /work/main && python benchmarks/bench_import.py [--copies 56] [--runs 5]``
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ezdxf  # noqa: E402

from cad_import import load_image, load_layout  # noqa: E402


def build_tiled(path: Path, copies: int) -> int:
    """Write the warehouse tiled ``copies`` times (50 m apart) to ``path``; return the modelspace entity count."""
    from warehouse_cad.generate import build_document

    doc = build_document()
    msp = doc.modelspace()
    originals = [e for e in msp if e.dxftype() not in ("DIMENSION",)]
    columns = 8
    for index in range(1, copies):
        dx, dy = (index % columns) * 5000.0, (index // columns) * 5000.0
        for entity in originals:
            try:
                clone = entity.copy()
                clone.translate(dx, dy, 0.0)
            except Exception:  # entity types ezdxf cannot copy are left out of the copies
                continue
            msp.add_entity(clone)
    doc.saveas(path)
    return len(msp)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=56, help="number of warehouse copies (default 56)")
    parser.add_argument("--runs", type=int, default=5, help="timed runs after one warm-up (default 5)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "tiled.dxf"
        count = build_tiled(path, args.copies)
        layout = load_layout(path)  # warm-up
        read_times, load_times = [], []
        for _ in range(args.runs):
            start = time.perf_counter()
            ezdxf.readfile(path)
            read_times.append(time.perf_counter() - start)
            start = time.perf_counter()
            layout = load_layout(path)
            load_times.append(time.perf_counter() - start)
        image_path = Path(tmp) / "plan.png"
        image_times = time_image(image_path, args.runs)
    print(f"entities in modelspace: {count} ({args.copies} warehouse copies), file {path.name}")
    print(f"load_layout: median {statistics.median(load_times):.3f} s, min {min(load_times):.3f} s "
          f"over {args.runs} runs (target < 2 s)")
    print(f"ezdxf.readfile alone: median {statistics.median(read_times):.3f} s, min {min(read_times):.3f} s")
    print(f"result: {len(layout.probes)} probes, {len(layout.docks)} docks, obstacle area "
          f"{layout.obstacles.area:.1f} m^2, {len(layout.warnings)} warnings")
    print(f"load_image 1000 x 1000 px: median {statistics.median(image_times):.3f} s, min {min(image_times):.3f} s")
    return 0


def time_image(path: Path, runs: int) -> list[float]:
    """Write a 1000 x 1000 px raster of the warehouse to ``path`` and time ``load_image`` on it."""
    import numpy as np
    from PIL import Image

    from warehouse_cad.generate import raster_array

    pixels = np.where(raster_array(), 0, 255).astype(np.uint8)
    Image.fromarray(pixels, mode="L").resize((1000, 1000), Image.NEAREST).save(path)
    load_image(path, width_m=45.0)  # warm-up
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        load_image(path, width_m=45.0)
        times.append(time.perf_counter() - start)
    return times


if __name__ == "__main__":
    raise SystemExit(main())
