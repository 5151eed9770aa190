"""``firetwin preview DRAWING``: every layer of the drawing in its own colour, with coordinates, whatever its roles.

The preview is how a user sees a drawing not made for Firetwin: it draws every readable drawing (layers without a
role, ignored layers, a drawing without units: the units are then guessed and the guess stated), lists every layer
with the role a run would give it, its entity counts and closed/open shapes, and states units and extent.
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from firetwin.cli_options import add_drawing_options, add_out_dir_option, add_output_options, config_from_args, length
from firetwin.console import note, warn
from firetwin.outdir import OutDir

if TYPE_CHECKING:
    from cad_import import Layout
    from cad_import.propose import Survey
    from firetwin.config import RunConfig
    from reports.preview import LayerNote

EXIT_OK = 0
PREVIEW_FILES = ("preview.html", "preview.svg")


def register(sub: Any) -> None:
    """Add ``preview``."""
    p = sub.add_parser("preview", help="draw every layer of the drawing with axes in metres (preview.html, "
                                       "preview.svg)",
                       description="Write DIR/preview.html and DIR/preview.svg: every layer of the drawing in its own "
                                   "colour (whatever its role: layers without a role and ignored layers too), a table "
                                   "of the layers with the role a run would give each, its entity counts and closed "
                                   "and open shapes, probes with their addresses, docks with their headings, units "
                                   "and extent, axes in metres and a coordinate grid; hovering shows coordinates. A "
                                   "drawing without units is drawn in the unit that makes it building-sized (said so "
                                   "on the page); `firetwin setup DRAWING` stores units and roles.")
    p.add_argument("drawing", type=Path, nargs="?", default=None,
                   help="the DXF drawing (default: the reference warehouse), or a raster image with --image-width")
    p.add_argument("--image-width", metavar="LEN", type=length("--image-width", allow_zero=False), default=None,
                   help="read DRAWING as a raster image of this real width")
    add_out_dir_option(p, default="firetwin-preview", what="preview.html and preview.svg")
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=preview_command, out_files=PREVIEW_FILES)


def _layer_map(config: "RunConfig") -> tuple[Any, str]:
    from cad_import import read_layer_map
    from cad_import.layer_map import layer_map_for

    if config.layer_map is not None:
        return read_layer_map(config.layer_map), ""
    path, said = layer_map_for(config.drawing_path)
    return (read_layer_map(path) if path is not None else None), said


def _units(config: "RunConfig", survey: "Survey", the_map: Any, notes: list[str]) -> str:
    """The unit to draw in: --units, the layer map's, $INSUNITS, else the guess (said in ``notes``)."""
    from cad_import.propose import guess_units, measure_extent

    if config.units is not None:
        return config.units
    if the_map is not None and the_map.units:
        return str(the_map.units)
    if survey.header_units is not None:
        return survey.header_units
    guess = guess_units(None, measure_extent(config.drawing_path, [n for n, i in survey.layers.items() if i.geometry]))
    notes.append(f"the drawing states no units: drawn in {guess.units}, a guess ({guess.reason}); a run needs "
                 f"--units {guess.units} or `firetwin setup {config.drawing_path}` to store them")
    return guess.units


def _layer_notes(config: "RunConfig", survey: "Survey", the_map: Any) -> dict[str, "LayerNote"]:
    """Every modelspace layer with the role a run would give it (the run's rules: options, map, names, state)."""
    from cad_import import obstacle_kind
    from cad_import.roles import RoleRules
    from reports.preview import LayerNote

    given = RoleRules.from_arguments(obstacle_layers=config.obstacle_layers, ignore_layers=config.ignore_layers)
    rules = RoleRules(obstacle=given.obstacle, ignore=given.ignore,
                      mapped=the_map.by_upper_name() if the_map is not None else {},
                      map_source=str(the_map.source) if the_map is not None else "",
                      unassigned_obstacle=config.unassigned == "obstacle")
    notes = {}
    for name, seen in survey.layers.items():
        role, reason = rules.role_of(name, frozen=seen.frozen, off=seen.off)
        kind = rules.kind_of(name, reason) or obstacle_kind(name)
        notes[name] = LayerNote(
            role=role.value, kind=kind.value if role.value == "obstacle" else "", reason=reason,
            counts=seen.counts_text(), closed=seen.closed, open=seen.open, entity_count=sum(seen.counts.values()))
    return notes


def _drawn_layout(config: "RunConfig", units: str, the_map: Any, layer_notes: dict[str, "LayerNote"],
                  notes: list[str]) -> "Layout":
    """The drawing imported with every layer that can hold geometry as an obstacle layer (probes and docks by their
    roles), damaged input accepted (the page says so): everything readable is drawn."""
    from shapely.geometry import Polygon

    from cad_import import CadImportError, Layout, load_layout
    from cad_import.propose import escape_glob

    drawn = [escape_glob(name) for name, n in layer_notes.items() if n.role not in ("probe", "dock")]
    try:
        return load_layout(config.drawing_path, units=units, obstacle_layers=drawn, ignore_layers=config.ignore_layers,
                           layer_map=the_map, accept_damaged=True, unassigned="ignore")
    except CadImportError as error:
        if "no usable obstacle geometry" not in str(error):
            raise
        notes.append("no layer has geometry Firetwin can read: nothing to draw but the layer table")
        return Layout(obstacles=Polygon(), bounds=(0.0, 0.0, 1.0, 1.0), units=units,
                      source=str(config.drawing_path))


def preview_command(args: argparse.Namespace) -> int:
    """Draw the drawing (every layer) and write the preview."""
    from reports.preview import preview_data, render_preview

    config = config_from_args(args)
    if config.image_width_m is not None:
        from firetwin.stages import load_stage

        layout = load_stage(config, on_warning=warn, on_note=note)
        data = preview_data(layout, drawing=str(config.drawing_path))
    else:
        from cad_import.propose import survey_drawing

        notes: list[str] = []
        the_map, said = _layer_map(config)
        if said:
            note(said)
            notes.append(said)
        survey = survey_drawing(config.drawing_path)
        units = _units(config, survey, the_map, notes)
        layer_notes = _layer_notes(config, survey, the_map)
        layout = _drawn_layout(config, units, the_map, layer_notes, notes)
        for warning in layout.warnings:
            warn(warning)
        for text in notes:
            if text != said:
                note(text)
        data = preview_data(layout, drawing=str(config.drawing_path), layer_notes=layer_notes, notes=notes)
    with OutDir(args.out, PREVIEW_FILES, written_before_ns=getattr(args, "started_ns", None)) as out:
        path = render_preview(data, out.path)
        args.out_written = True
    if not args.quiet:
        minx, miny, maxx, maxy = layout.bounds
        extent = f" ({data.extent_units} as drawn)" if data.extent_units and layout.units != "m" else ""
        print(f"preview of {config.drawing_path}: units {layout.units}, x {minx:.2f}..{maxx:.2f} m, "
              f"y {miny:.2f}..{maxy:.2f} m{extent}; {path}")
        unassigned = [layer.name for layer in data.layers if layer.greyed]
        if unassigned:
            print(f"layers without a role (a run stops on them): {', '.join(unassigned)}; "
                  f"`firetwin setup {config.drawing_path}` proposes a role for each")
    return EXIT_OK
