"""``firetwin layers FILE``: every layer with entities, its counts and role; ``--write-map`` saves them."""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from firetwin.cli_options import add_drawing_options, add_output_options
from firetwin.commands.import_cmd import layers_dict
from firetwin.console import note, warn

EXIT_OK = 0


def register(sub: Any) -> None:
    """Add ``layers``."""
    p = sub.add_parser("layers", help="list the drawing's layers, entity counts and roles",
                       description="List every layer with entities: the role Firetwin gives it and its entity counts "
                                   "per type. --write-map saves the roles as a layer map to keep beside the drawing "
                                   "and reuse for every revision (edit the roles there).")
    p.add_argument("file", type=Path, help="the DXF drawing")
    p.add_argument("--write-map", metavar="TOML", type=Path, default=None,
                   help="write every layer with its role and kind to this file (e.g. DRAWING-STEM.firetwin.toml "
                        "beside the drawing, which every command then reads for that drawing)")
    p.add_argument("--force", action="store_true", help="with --write-map: write over an existing file (it may hold "
                                                           "your edits of the roles)")
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=layers_command)


def layers_command(args: argparse.Namespace) -> int:
    """List the layers (no units, no obstacle geometry and no integrity gate needed: this is how users find them)."""
    from cad_import import read_layers

    if args.write_map is not None:  # before any work: never over the drawing, a link, a device or (without --force)
        from firetwin.outdir import check_out_file  # an existing file, which may hold the user's edits

        check_out_file(args.write_map, flag="--write-map", force=args.force,
                       fix="pass --force to write over it, or give another file name")
    kwargs: dict[str, Any] = {"obstacle_layers": args.obstacle_layers, "ignore_layers": args.ignore_layers}
    if args.layer_map is not None:
        kwargs["layer_map"] = args.layer_map
    else:  # the drawing's own map, as every command reads it
        from cad_import.layer_map import layer_map_for

        beside, said = layer_map_for(args.file)
        if said:
            note(said)
        if beside is not None:
            kwargs["layer_map"] = beside
    found = read_layers(args.file, **kwargs)
    for warning in found.warnings:
        warn(warning)
    if args.write_map is not None:
        from cad_import import write_layer_map

        written = write_layer_map(found, args.write_map)
        from cad_import.layer_map import own_map_path

        note(f"layer map written to {written}: edit the roles there; every command reads it with --layer-map "
             f"(or by itself when it is {own_map_path(args.file).name} beside the drawing; `firetwin setup` also "
             f"proposes roles, units, a start and probes)")
    units = found.units
    if kwargs.get("layer_map") is not None:
        from cad_import import read_layer_map

        units = read_layer_map(kwargs["layer_map"]).units or units  # the map's units win over $INSUNITS
    layers = layers_dict(found.layers)
    if args.json:
        print(json.dumps({"units": units, "layers": layers, "warnings": list(found.warnings)}, indent=2))
        return EXIT_OK
    if not args.quiet:
        print(f"{args.file}: units {units or 'none ($INSUNITS=0: pass --units to import)'}; {len(layers)} layer(s)")
        width = max([5] + [len(n) for n in layers])
        print(f"{'layer':<{width}}  {'role':<10}  {'kind':<6}  entities")
        for name, info in layers.items():
            counts = ", ".join(f"{k} {v}" for k, v in info["entities"].items()) or "-"
            print(f"{name:<{width}}  {info['role']:<10}  {info['kind'] or '':<6}  {counts}")
    return EXIT_OK
