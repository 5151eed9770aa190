"""The ``firetwin`` command line: the commands of :mod:`firetwin.commands`, errors mapped to exit codes here.

Exit codes (one place, :func:`main`): 0 success; 1 validation failed (no path, collision, not reached, a body
closer than the safety distance, a ``--fail-on`` threshold); 2 bad input or usage; 130 interrupted (Ctrl-C).
Errors are one line on stderr; ``--verbose`` adds the detail. A failed or interrupted invocation that names
``--out`` leaves no report of an earlier run there.
"""
from __future__ import annotations

import argparse
import importlib
import re
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from basis.errors import ConfigError, TwinError
from basis.text import one_line
from firetwin.commands import COMMANDS
from firetwin.interrupt import deferred_interrupts, was_interrupted
from firetwin.warmup import early_notice

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

#: report files removed from a ``--out`` folder named by a failed invocation whose command is unknown
DEFAULT_OUT_FILES = ("report.html", "result.json")


class UsageError(ConfigError):
    """A command-line usage mistake (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so usage errors go through the one error path."""

    def error(self, message: str) -> None:  # type: ignore[override]
        prog = self.prog.removeprefix("firetwin").strip()
        raise UsageError(f"{prog}: {message}" if prog else message)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command (each command module registers its own)."""
    from firetwin import __version__

    parser = _Parser(
        prog="firetwin",
        description="Plan and validate fire-robot routes in a warehouse, from the CAD drawing to a physics-checked verdict.",
        epilog="Exit codes: 0 success, 1 validation failed, 2 bad input or usage, 130 interrupted. "
               "`firetwin CMD --help` for each command.",
    )
    parser.add_argument("--version", action="version", version=f"firetwin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"firetwin.commands.{name}").register(sub)
    return parser


_POINT_FLAGS = ("--start", "--goal", "--from")


def _join_negative_points(argv: list[str]) -> list[str]:
    """``--start -1,-2`` -> ``--start=-1,-2``: argparse would take a leading minus for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _POINT_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-") and argv[i + 1][1:2].isdigit():
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


#: library wording -> command-line wording (API messages name keyword arguments; on the command line the flags)
_CLI_WORDS: tuple[tuple[str, str], ...] = (
    (r"\(use snap\)", "(use --snap, or --dock/--probe)"),
    (r"use a larger cell_m", "use a larger --cell"),
    (r"\s*\(memory_budget_bytes\)", ""),
    (r"algorithm='(\w+)'", r"--algorithm \1"),
    (r"moves='([\w-]+)'", r"--moves \1"),
    (r"moves=([\w'-]+)", r"--moves \1"),
    (r"\s*\(obstacle_layers=\[\.\.\.\]\)", ""),
    (r"obstacle_layers=", "--obstacle-layers "),
    (r"ignore_layers=", "--ignore-layers "),
    (r"\bcell_m=", "--cell "),
    (r"\bunits=", "--units "),
    (r"\baccept_damaged=True", "--accept-damaged"),
    (r"\bunassigned=", "--unassigned "),
)


def cli_wording(message: str) -> str:
    """A library message in command-line terms: flags instead of keyword arguments, one printable line."""
    text = str(message)
    for pattern, replacement in _CLI_WORDS:
        text = re.sub(pattern, replacement, text)
    return one_line(text, limit=4000)


def _is_validation_failure(exc: TwinError) -> bool:
    """No path to the goal is a validation verdict (exit 1), not bad input (exit 2)."""
    from firetwin.pipeline import ValidationFailed
    from planner import NoPathError

    return isinstance(exc, (NoPathError, ValidationFailed))


def _named_out(argv: list[str], args: argparse.Namespace | None) -> tuple[Path | None, tuple[str, ...]]:
    """The ``--out`` folder an invocation names (parsed, or read from argv when parsing failed) and its files."""
    if args is not None and isinstance(getattr(args, "out", None), Path):
        return args.out, tuple(getattr(args, "out_files", DEFAULT_OUT_FILES))
    for i, item in enumerate(argv):
        if item == "--out" and i + 1 < len(argv):
            return Path(argv[i + 1]), DEFAULT_OUT_FILES
        if item.startswith("--out="):
            return Path(item[len("--out="):]), DEFAULT_OUT_FILES
    return None, DEFAULT_OUT_FILES


def _clear_after_failure(argv: list[str], args: argparse.Namespace | None, *, interrupted: bool) -> None:
    """A failed invocation removes the previous report of the ``--out`` it names (not its own failure record,
    unless it was interrupted: an interrupted run leaves no new report)."""
    from firetwin.outdir import clear_stale

    if args is not None and getattr(args, "out_written", False) and not interrupted:
        return
    out, files = _named_out(argv, args)
    if out is not None and str(out).strip():
        clear_stale(out, files)


def _dispatch(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    return int(args.handler(args))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code (the console script exits with it)."""
    raw = _join_negative_points(list(sys.argv[1:] if argv is None else argv))
    args: argparse.Namespace | None = None
    code = EXIT_BAD_INPUT
    with deferred_interrupts():
        try:
            early_notice(raw)  # a first run after an install says so before the libraries load
            parser = build_parser()
            args = parser.parse_args(raw)
            code = _dispatch(parser, args)
            if was_interrupted():
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            code = EXIT_INTERRUPTED
            print("firetwin: interrupted", file=sys.stderr)
        except TwinError as exc:
            args = args or _partial_args(raw)
            if getattr(args, "verbose", False):
                traceback.print_exc()
            print(f"firetwin: {cli_wording(str(exc))}", file=sys.stderr)
            code = EXIT_FAILED if _is_validation_failure(exc) else EXIT_BAD_INPUT
        except BrokenPipeError:  # e.g. `firetwin layers FILE | head`: stop quietly, as shell tools do
            import os

            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 141
        except OSError as exc:
            name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            print(f"firetwin: {one_line(name)}{one_line(exc.strerror or exc)}", file=sys.stderr)
            code = EXIT_BAD_INPUT
        except MemoryError:
            print("firetwin: out of memory (try a larger --cell)", file=sys.stderr)
            code = EXIT_BAD_INPUT
        except Exception as exc:  # a bug or an input nothing above foresaw: still one line, detail with --verbose
            if getattr(args or _partial_args(raw), "verbose", False):
                traceback.print_exc()
            print(f"firetwin: internal error ({type(exc).__name__}: {one_line(exc)}); rerun with --verbose for the "
                  f"details", file=sys.stderr)
            code = EXIT_BAD_INPUT
        if code != EXIT_OK:
            _clear_after_failure(raw, args, interrupted=code == EXIT_INTERRUPTED)
    return code


def _partial_args(argv: list[str]) -> argparse.Namespace:
    """What can be known of an invocation that failed before (or while) parsing: ``--verbose``."""
    return argparse.Namespace(verbose="--verbose" in argv or "-v" in argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
