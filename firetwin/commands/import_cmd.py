"""``firetwin import FILE``: what the importer reads from a drawing (bounds, area, probes, docks, warnings)."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from firetwin.cli_options import add_drawing_options, add_output_options, config_from_args, length
from firetwin.console import note, warn

EXIT_OK = 0


def register(sub: Any) -> None:
    """Add ``import``."""
    p = sub.add_parser("import", help="summarise what the importer reads from a drawing",
                       description="Import a DXF drawing (or a PNG/BMP/JPG with --image-width) and print bounds, obstacle "
                                   "area, number of polygons, probes, docks, warnings and what the import lost.")
    p.add_argument("file", type=Path, help="the DXF drawing or raster image")
    p.add_argument("--image-width", metavar="LEN", type=length("--image-width", allow_zero=False), default=None,
                   help="treat FILE as a raster image of this real width (e.g. 45.24m)")
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=import_command)


def layers_dict(layers: Any) -> dict[str, Any]:
    """Layer name -> role, kind, entity counts, reason (for ``--json``)."""
    return {
        name: {"role": info.role.value, "kind": info.kind.value if info.role.value == "obstacle" else None,
               "entities": dict(sorted(info.entity_counts.items())), "reason": info.reason}
        for name, info in sorted(layers.items())
    }


def import_summary(layout: Any) -> dict[str, Any]:
    """The summary ``firetwin import --json`` prints."""
    from reports.maps import obstacle_polygons

    minx, miny, maxx, maxy = layout.bounds
    integrity = getattr(layout, "integrity", None)
    return {
        "file": layout.source,
        "units": layout.units,
        "bounds_m": [round(v, 4) for v in layout.bounds],
        "size_m": [round(maxx - minx, 4), round(maxy - miny, 4)],
        "obstacle_area_m2": round(float(layout.obstacles.area), 4),
        "polygons": len(obstacle_polygons(layout)),  # as the report and layout.geojson count them
        "probes": {k: [round(v[0], 4), round(v[1], 4)] for k, v in sorted(layout.probes.items())},
        "docks": {k: {"x_m": round(v[0], 4), "y_m": round(v[1], 4), "heading_deg": round(math.degrees(v[2]), 3)}
                  for k, v in sorted(layout.docks.items())},
        "layers": layers_dict(layout.layers),
        "warnings": list(layout.warnings),
        "repairs": list(getattr(integrity, "repairs", ())),
    }


def import_command(args: argparse.Namespace) -> int:
    """Print the summary (the integrity gate applies: a drawing that lost geometry needs the user's decision)."""
    from firetwin.stages import load_stage

    config = config_from_args(args)
    from dataclasses import replace

    config = replace(config, drawing=args.file, image_width_m=args.image_width)
    layout = load_stage(config, on_warning=warn, on_note=note)
    summary = import_summary(layout)
    if args.json:
        print(json.dumps(summary, indent=2))
        return EXIT_OK
    if args.quiet:
        return EXIT_OK
    w, h = summary["size_m"]
    print(f"{args.file}: units {layout.units}; bounds ({', '.join(f'{v:.2f}' for v in layout.bounds)}) m, {w:.2f} x {h:.2f} m")
    print(f"obstacles: {summary['polygons']} polygon(s), {summary['obstacle_area_m2']:.2f} m^2")
    probes = sorted(layout.probes)
    print(f"probes: {len(probes)}" + (f" ({', '.join(probes[:8])}{', ...' if len(probes) > 8 else ''})" if probes else ""))
    docks = [f"{k} at ({v[0]:.2f}, {v[1]:.2f}) m heading {math.degrees(v[2]):.0f} deg" for k, v in sorted(layout.docks.items())]
    print(f"docks: {len(docks)}" + (f" ({'; '.join(docks)})" if docks else ""))
    for repair in summary["repairs"]:
        print(repair)
    return EXIT_OK
