"""``firetwin setup DRAWING``: propose units, layer roles, a start and probes for a drawing not made for Firetwin.

Writes ``<drawing stem>.firetwin.toml`` beside the drawing (or ``--out FILE``), every guess commented; every command
then reads it for that drawing only. Prints what it guessed, what it left without a role and how to change it.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from firetwin.cli_options import add_output_options, length
from firetwin.console import note, warn

if TYPE_CHECKING:
    from cad_import.propose import Proposal

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def register(sub: Any) -> None:
    """Add ``setup``."""
    p = sub.add_parser(
        "setup", help="propose units, layer roles, a start and probes; write DRAWING.firetwin.toml",
        description="Look at a drawing that was not made for Firetwin and propose what every layer is (from layer "
                    "names in English, German, French, Spanish, Italian, Dutch and Chinese, and from the geometry: "
                    "repeated closed blocks are shelves, the outermost closed outline is the building's walls with "
                    "the inside as floor, open lines are walls, blocks with text are probes), the drawing units "
                    "($INSUNITS, or the unit that makes it 10 to 500 m across), and a start and a probe grid when "
                    "the drawing has none. Writes <drawing stem>.firetwin.toml beside the drawing, every guess "
                    "commented; run, coverage, alarm, preview and the other commands read it for that drawing.")
    p.add_argument("drawing", type=Path, help="the DXF drawing")
    p.add_argument("--out", metavar="FILE", type=Path, default=None,
                   help="write the setup here instead of <drawing stem>.firetwin.toml beside the drawing "
                        "(then pass it with --layer-map FILE)")
    p.add_argument("--units", metavar="U", default=None, help="the drawing units (mm, cm, m, in, ft) instead of "
                                                              "the guess")
    p.add_argument("--probe-spacing", metavar="LEN", type=length("--probe-spacing", allow_zero=False), default=None,
                   help="spacing of the proposed probe grid (default 10m, less on a drawing under 30 m)")
    p.add_argument("--force", action="store_true", help="overwrite an existing setup file")
    add_output_options(p)
    p.set_defaults(handler=setup_command)


def _clearance_m() -> float:
    """The room a proposed start and probe keep from obstacles: the default robot turning in place, plus a cell."""
    from firetwin.config import RunConfig
    from firetwin.stages import body_for

    config = RunConfig()
    return body_for(config).turning_m + config.cell_m


def setup_command(args: argparse.Namespace) -> int:
    """Propose, write the file (never over an existing one without --force) and print the proposal."""
    from cad_import.layer_map import own_map_path, write_text
    from cad_import.propose import propose

    from firetwin.outdir import check_out_file

    target = args.out if args.out is not None else own_map_path(args.drawing)
    # never over the drawing, a link (a dangling one too), a device; an existing file only with --force
    check_out_file(target, flag="--out" if args.out is not None else "setup", force=args.force,
                   fix="pass --force to write a new proposal over it (it may hold your edits), or --out FILE")
    proposal = propose(args.drawing, units=args.units, clearance_m=_clearance_m(), probe_spacing_m=args.probe_spacing)
    written = write_text(target, setup_text(proposal, args.drawing))
    if args.json:
        print(json.dumps(setup_dict(proposal, written), indent=2))
    elif not args.quiet:
        print(summary_text(proposal, args.drawing, written, explicit_out=args.out is not None))
    for text in proposal.survey.damage:
        warn(f"the drawing is damaged: {text}")
    if args.out is None:
        note(f"{written.name} is used by every command for {args.drawing.name} (and no other drawing)")
    return EXIT_OK


# ---- the file ------------------------------------------------------------------------------------------------------
def _layer_comment(name: str, proposal: "Proposal") -> str:
    layer = proposal.layers[name]
    change = "to change: set role (obstacle, probe, dock, ignored)" + (", kind (wall, shelf, column, nogo, other)"
                                                                        if layer.role.value == "obstacle" else "")
    lines = [f"layer '{name}': {layer.counts}", f"guess: {layer.role.value}"
             + (f" ({layer.kind.value})" if layer.kind is not None else "") + f", because {layer.reason}", change]
    if layer.role.value == "ignored" and proposal.survey.layers[name].geometry:
        lines.append("its geometry is left out: every run lists it under 'input repaired'")
    return "\n".join(lines)


def setup_text(proposal: "Proposal", drawing: Path) -> str:
    """The setup file: units, layers, start and probes, each with the guess and how to change it."""
    from cad_import.layer_map import MapLayer, map_text

    header = [
        f"Firetwin setup for {drawing.name}, proposed by `firetwin setup` (edit any guess; every command reads this "
        f"file for {drawing.name} only).",
        "Command-line --units, --obstacle-layers, --ignore-layers and --layer-map win over this file.",
        "Positions are metres in the drawing's coordinates (as preview shows them).",
    ]
    layers = [MapLayer(name, p.role, p.kind, p.closed_outline, _layer_comment(name, proposal))
              for name, p in proposal.layers.items()]
    markers = proposal.markers
    docks = {markers.dock[0]: markers.dock[1:]} if markers.dock is not None else {}
    probes = {address: (x, y) for address, x, y in markers.probes}
    why = []
    if docks:
        why.append(f"the drawing has no dock: START is a guess (free floor keeping {_clearance_m():.2f} m from every "
                   f"obstacle, nearest the lower-left corner); move it to where the robot waits")
    if probes:
        why.append(f"the drawing has no probes: {len(probes)} probes on a {markers.spacing_m:.3g} m grid over the "
                   f"free floor (setup --probe-spacing LEN for another spacing); replace them with the flame "
                   f"detectors' positions")
    return map_text(header=header, drawing=drawing.name, units=proposal.units.units,
                    units_comment=f"guess: {proposal.units.reason}; to change: set units (mm, cm, m, in, ft)",
                    layers=layers, docks=docks, probes=probes, markers_comment="\n".join(why)) + "\n"


# ---- the terminal ----------------------------------------------------------------------------------------------------
def summary_text(proposal: "Proposal", drawing: Path, written: Path, *, explicit_out: bool) -> str:
    """What setup guessed, what it left out, how to change it and what to run next."""
    lines = [f"{drawing}: setup written to {written}",
             f"  units: {proposal.units.units} ({proposal.units.reason})"]
    for name, layer in proposal.layers.items():
        kind = f" {layer.kind.value}" if layer.kind is not None and layer.role.value == "obstacle" else ""
        outline = ", closed shapes as walls" if layer.closed_outline else ""
        lines.append(f"  layer {name!r}: {layer.role.value}{kind}{outline} ({layer.reason}; {layer.counts})")
    left_out = [n for n, p in proposal.layers.items() if p.role.value == "ignored" and proposal.survey.layers[n].geometry]
    lines.append(f"  left out (role ignored, with geometry): {', '.join(map(repr, left_out)) or 'none'}")
    lines.append(f"  without a role: {', '.join(proposal.unassigned) or 'none'}")
    markers = proposal.markers
    if markers.dock is not None:
        name, x, y, heading = markers.dock
        lines.append(f"  start: dock {name} at ({x:.2f}, {y:.2f}) m, heading {math.degrees(heading):.0f} deg (a guess)")
    if markers.probes:
        lines.append(f"  probes: {len(markers.probes)} on a {markers.spacing_m:.3g} m grid ({markers.probes[0][0]} to "
                     f"{markers.probes[-1][0]}), a guess")
    for text in proposal.notes:
        lines.append(f"  note: {text}")
    use = f" --layer-map {written}" if explicit_out else ""
    damaged = " --accept-damaged" if proposal.survey.damage else ""
    lines.append(f"To change a guess, edit {written} (each guess is commented there), or run setup again with "
                 f"--units U, --probe-spacing LEN and --force.")
    lines.append(f"Next: firetwin preview {drawing}{use} (look at it), then firetwin coverage {drawing}{use}{damaged} "
                 f"(the verdict for every probe)"
                 + (": the drawing is damaged, --accept-damaged runs on what could be read" if damaged else ""))
    return "\n".join(lines)


def setup_dict(proposal: "Proposal", written: Path) -> dict[str, Any]:
    """The proposal for ``--json``."""
    return {
        "file": str(written),
        "units": {"units": proposal.units.units, "reason": proposal.units.reason},
        "layers": {name: {"role": p.role.value, "kind": p.kind.value if p.kind is not None else None,
                          "closed": "outline" if p.closed_outline else "solid", "reason": p.reason}
                   for name, p in proposal.layers.items()},
        "dock": list(proposal.markers.dock) if proposal.markers.dock is not None else None,
        "probes": {address: [x, y] for address, x, y in proposal.markers.probes},
        "unassigned": list(proposal.unassigned),
        "damage": list(proposal.survey.damage),
        "notes": list(proposal.notes),
    }
