"""The ``firetwin`` commands, one module each.

A command module exposes ``register(subparsers)``, which adds its parser(s) and sets ``handler`` (a function
``(args) -> exit code``) as the parser's default. :data:`COMMANDS` lists the modules in help order; the CLI
(:func:`firetwin.cli.build_parser`) registers them all and maps errors to exit codes in one place.
"""
from __future__ import annotations

#: command modules in help order (``firetwin.commands.<name>``)
COMMANDS: tuple[str, ...] = (
    "run",
    "alarm",
    "coverage",
    "sweep",
    "resilience",
    "simulate",
    "import_cmd",
    "layers",
    "setup",
    "preview",
    "export_map",
    "scene",
)
