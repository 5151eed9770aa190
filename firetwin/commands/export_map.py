"""``firetwin export-map DRAWING --format ros|geojson``: the drawing's maps for the ROS world (Nav2) or GIS tools."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from firetwin.cli_options import (
    add_drawing_options,
    add_out_dir_option,
    add_output_options,
    add_planning_options,
    config_from_args,
    length,
)
from firetwin.console import note, warn
from firetwin.outdir import OutDir

EXIT_OK = 0
ROS_FILES = ("map.pgm", "map.yaml", "keepout.pgm", "keepout.yaml")
GEOJSON_FILES = ("layout.geojson",)


def register(sub: Any) -> None:
    """Add ``export-map``."""
    p = sub.add_parser("export-map", help="write Nav2 map_server maps (map.pgm + map.yaml) or GeoJSON",
                       description="--format ros writes DIR/map.pgm + DIR/map.yaml (Nav2 map_server, trinary: the raw "
                                   "obstacles at --cell) and DIR/keepout.pgm + DIR/keepout.yaml (the grid inflated for "
                                   "the robot's body and the safety distance, for keep-out use). --format geojson writes "
                                   "DIR/layout.geojson: obstacle polygons (layer, kind), probes and docks, in metres.")
    p.add_argument("drawing", type=Path, nargs="?", default=None, help="the DXF drawing (default: the reference warehouse)")
    p.add_argument("--image-width", metavar="LEN", type=length("--image-width", allow_zero=False), default=None,
                   help="read DRAWING as a raster image of this real width")
    p.add_argument("--format", choices=("ros", "geojson"), default="ros", help="ros (default) or geojson")
    add_planning_options(p)
    add_out_dir_option(p, default="firetwin-map", what="the map files")
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=export_map_command, out_files=ROS_FILES + GEOJSON_FILES)


def export_map_command(args: argparse.Namespace) -> int:
    """Build the grids (or the GeoJSON) and write them atomically."""
    import planner
    from firetwin.stages import grid_stage, load_stage
    from reports.maps import write_geojson, write_ros_map

    config = config_from_args(args, simulate=False)
    files = GEOJSON_FILES if args.format == "geojson" else ROS_FILES
    args.out_files = files
    with OutDir(args.out, files, written_before_ns=getattr(args, "started_ns", None)) as out:
        layout = load_stage(config, on_warning=warn, on_note=note)
        if args.format == "geojson":
            written = [write_geojson(layout, out.path / "layout.geojson")]
        else:
            raw = planner.OccupancyGrid.from_layout(layout, config.cell_m, clearance_m=0.0,
                                                    rasterisation=config.rasterisation)
            inflated = grid_stage(layout, config).grid
            written = [*write_ros_map(raw.blocked, cell_m=raw.cell_m, origin_xy=raw.origin_xy, out_dir=out.path,
                                      name="map"),
                       *write_ros_map(inflated.blocked, cell_m=inflated.cell_m, origin_xy=inflated.origin_xy,
                                      out_dir=out.path, name="keepout")]
        args.out_written = True
    if not args.quiet:
        for path in written:
            print(path)
    return EXIT_OK
