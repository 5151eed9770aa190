"""The ``firetwin`` command line: the commands of :mod:`firetwin.commands`, errors mapped to exit codes here.

Exit codes (one place, :func:`main`): 0 success; 1 validation failed (no path, collision, not reached, a body
closer than the safety distance, a ``--fail-on`` threshold); 2 bad input or usage; 130 interrupted (Ctrl-C), 143
terminated (SIGTERM). Errors are one line on stderr; ``--verbose`` adds the detail. A failed or interrupted
invocation of a command with ``--out`` leaves no report of an earlier run there, and removes only files that
Firetwin wrote (see :mod:`firetwin.outdir`); a usage error touches no file at all.

This module is the console script's entry point: its top-level imports stay light, and when it runs as the
``firetwin`` process it records SIGINT/SIGTERM from its first line on (:func:`firetwin.interrupt.install_early`).
"""
from __future__ import annotations

import os
import sys

from firetwin.interrupt import install_early

if __name__ == "__main__" or os.path.basename(sys.argv[0] if sys.argv else "") in ("firetwin", "firetwin.exe"):
    install_early()  # the firetwin process: a signal during the imports below is recorded, then raised in main()

import argparse  # noqa: E402
import importlib  # noqa: E402
import re  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402

from basis.errors import ConfigError, TwinError  # noqa: E402
from basis.text import one_line  # noqa: E402
from firetwin.commands import COMMANDS  # noqa: E402
from firetwin.interrupt import begin_exit, checkpoint, exit_code, handling, was_interrupted  # noqa: E402

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

_REPORT = ("report.html", "result.json")
#: the commands with ``--out``: their default folder (None: only with ``--out``) and the files they write there.
#: Used only for an invocation interrupted before its arguments were parsed (a test checks it against the parser).
OUT_COMMANDS: dict[str, tuple[str | None, tuple[str, ...]]] = {
    "run": ("firetwin-report", (*_REPORT, "replanning.html", "replanning.json")),
    "plan": ("firetwin-report", _REPORT),
    "alarm": (None, _REPORT),
    "coverage": ("firetwin-coverage", ("coverage.html", "coverage.json", "coverage.csv")),
    "sweep": ("firetwin-sweep", ("sweep.csv", "sweep.html")),
    "export-map": ("firetwin-map", ("map.pgm", "map.yaml", "keepout.pgm", "keepout.yaml", "layout.geojson")),
    "preview": ("firetwin-preview", ("preview.html", "preview.svg")),
    "resilience": ("firetwin-resilience", ("resilience.html", "resilience.json", "resilience.csv")),
}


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
        epilog="Exit codes: 0 success, 1 validation failed, 2 bad input or usage, 130 interrupted (143 on SIGTERM). "
               "`firetwin CMD --help` for each command.",
    )
    parser.add_argument("--version", action="version", version=f"firetwin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"firetwin.commands.{name}").register(sub)
    return parser


#: a value that starts like a negative number (argparse would take it for an option): ``-1,-2``, ``-1x1``, ``-inf``
_NEGATIVE_VALUE = re.compile(r"^-(?:\d|\.\d|inf|nan)", re.IGNORECASE)


def _join_negative_points(argv: list[str]) -> list[str]:
    """``--start -1,-2`` -> ``--start=-1,-2``, ``--cell -inf`` -> ``--cell=-inf``: argparse would take a leading
    minus for an option and say "expected one argument" instead of what is wrong with the value."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        item = argv[i]
        if (item.startswith("--") and "=" not in item and len(item) > 2 and i + 1 < len(argv)
                and _NEGATIVE_VALUE.match(argv[i + 1])):
            out.append(f"{item}={argv[i + 1]}")
            i += 2
            continue
        out.append(item)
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


def _argv_out(argv: list[str]) -> tuple[Path | None, tuple[str, ...]]:
    """The ``--out`` folder of an invocation whose arguments were not parsed yet (interrupted at start-up)."""
    command = next((item for item in argv if not item.startswith("-")), None)
    if command not in OUT_COMMANDS:
        return None, ()
    default, files = OUT_COMMANDS[command]
    out = default
    for i, item in enumerate(argv):
        if item == "--out" and i + 1 < len(argv):
            out = argv[i + 1]
        elif item.startswith("--out="):
            out = item[len("--out="):]
    return (Path(out) if out and out.strip() else None), files


def _clear_after_failure(argv: list[str], args: argparse.Namespace | None, *, interrupted: bool,
                         started_ns: int, code: int = EXIT_BAD_INPUT) -> None:
    """A failed invocation of a command with ``--out`` removes the previous report there: the files Firetwin wrote
    before the invocation started (never a later run's, never an input), plus its own unless its verdict failed
    (exit 1: the report says why): an interrupted run, or one that failed after writing its report (its JSON on
    stdout, its JUnit file), leaves no report and no JUnit file. A usage error (``args`` None, not interrupted)
    touches nothing but a JUnit file Firetwin wrote at ``--junit-xml``."""
    from firetwin.outdir import clear_stale

    if args is not None:
        kept = getattr(args, "out_written", False) and not interrupted and code == EXIT_FAILED
        if kept:
            return
        from firetwin.junit_file import clear_junit

        clear_junit(args)  # this invocation's, or a previous run's still there (a failure before the command's start)
        out = getattr(args, "out", None)
        files = tuple(getattr(args, "out_files", ()))
    else:
        # not parsed (a usage error, or interrupted at start-up): a JUnit file Firetwin wrote at --junit-xml goes
        # (a CI publishing it would show an old, green result as this one's); a usage error touches nothing else
        from firetwin.junit_file import remove_firetwins

        for value in _flag_values(argv, "--junit-xml"):
            if value.strip():
                remove_firetwins(Path(value))
        if not interrupted:
            return
        out, files = _argv_out(argv)
    if isinstance(out, Path) and str(out).strip() and files:
        clear_stale(out, files, written_before_ns=started_ns, wait_s=1.0 if interrupted else 30.0)


#: the flags whose value is a file or folder the invocation writes (not one of its inputs)
_OUTPUT_FLAGS = ("--out", "--junit-xml", "--write-map")


def _output_flag(item: str) -> str | None:
    """The output flag (:data:`_OUTPUT_FLAGS`) that ``item`` (``--flag`` or ``--flag=value``) names, abbreviations
    included as argparse takes them (``--junit`` is ``--junit-xml``)."""
    flag = item.partition("=")[0]
    if not flag.startswith("--") or len(flag) < 3:
        return None
    return next((name for name in _OUTPUT_FLAGS if name.startswith(flag)), None)


def _flag_values(argv: list[str], flag: str) -> list[str]:
    """The values given to ``flag`` (or an abbreviation of it) in ``argv``."""
    found = []
    for i, item in enumerate(argv):
        if _output_flag(item) == flag:
            name, equals, value = item.partition("=")
            if equals:
                found.append(value)
            elif i + 1 < len(argv):
                found.append(argv[i + 1])
    return found


def _input_paths(argv: list[str]) -> list[str]:
    """Every argument that names an existing file, except the values of :data:`_OUTPUT_FLAGS` (the invocation's
    inputs: never removed from an --out folder, never written over)."""
    values = []
    for i, item in enumerate(argv):
        flag, equals, value = item.partition("=") if item.startswith("--") else ("", "", item)
        if _output_flag(item) or (i and _output_flag(argv[i - 1]) and "=" not in argv[i - 1]):
            continue
        values.append(value if equals or not flag else item)
    return [value for value in values if value and os.path.isfile(value)]


def _dispatch(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    _junit_apart(args)
    return int(args.handler(args))


def _junit_apart(args: argparse.Namespace) -> None:
    """UsageError when ``--junit-xml`` names one of the reports the command itself writes in its ``--out`` folder
    (the two would overwrite each other), before any work."""
    junit, out = getattr(args, "junit_xml", None), getattr(args, "out", None)
    names = OUT_COMMANDS.get(str(args.command), (None, ()))[1]
    if junit is None or out is None or Path(junit).name not in names:
        return
    try:
        same = Path(junit).resolve().parent == Path(out).resolve()
    except OSError:
        return
    if same:
        raise UsageError(f"--junit-xml: {junit} is the {Path(junit).name} this command writes in --out {out}; give "
                         f"the JUnit file another name (e.g. {Path(out) / 'junit.xml'})")


def _error_code(exc: BaseException, verbose: bool) -> int:
    """Print the one line of a failed invocation and return its exit code."""
    if isinstance(exc, TwinError):
        if verbose:
            traceback.print_exc()
        report = getattr(exc, "report_path", None)  # a failed run says where its failure report is
        tail = f" (report: {report})" if report is not None else ""
        print(f"firetwin: {cli_wording(str(exc))}{tail}", file=sys.stderr)
        return EXIT_FAILED if _is_validation_failure(exc) else EXIT_BAD_INPUT
    if isinstance(exc, OSError):
        name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"firetwin: {one_line(name)}{one_line(exc.strerror or exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if isinstance(exc, MemoryError):
        print("firetwin: out of memory (try a larger --cell)", file=sys.stderr)
        return EXIT_BAD_INPUT
    if verbose:  # a bug or an input nothing above foresaw: still one line, detail with --verbose
        traceback.print_exc()
    print(f"firetwin: internal error ({type(exc).__name__}: {one_line(exc)}); rerun with --verbose for the "
          f"details", file=sys.stderr)
    return EXIT_BAD_INPUT


def _quiet_broken_pipe() -> int:
    """``firetwin layers FILE | head``: stop quietly, as shell tools do."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 141


def _interrupted(raw: list[str], args: argparse.Namespace | None, started_ns: int, *, process: bool) -> int:
    """The end of an interrupted invocation: its reports removed, one line, exit 130 (143 for SIGTERM)."""
    begin_exit()
    code = exit_code()
    try:
        _clear_after_failure(raw, args, interrupted=True, started_ns=started_ns)
    finally:
        print("firetwin: interrupted", file=sys.stderr)
    if process:  # no interpreter shutdown (pools, half-done imports, gc of a big run): end now
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code (the console script exits with it).

    Called without ``argv`` (the console script), an interrupted invocation ends the process at once with
    :func:`os._exit` after its clean-up.
    """
    started_ns = time.time_ns()
    raw = _join_negative_points(list(sys.argv[1:] if argv is None else argv))
    holder: list[argparse.Namespace] = []
    from firetwin.console import safe_stdout

    with handling(), safe_stdout():
        try:
            try:
                checkpoint()  # a signal that arrived while the modules above were loading
                from firetwin.outdir import protect_inputs

                protect_inputs(_input_paths(raw))
                from firetwin.warmup import early_notice

                early_notice(raw)  # a first run after an install says so before the libraries load
                from firetwin.console import loading_status

                with loading_status(raw):  # on a terminal: what the run waits for first
                    parser = build_parser()
                holder.append(parser.parse_args(raw))
                holder[0].started_ns = started_ns  # an --out folder keeps what another run wrote after this time
                code = _dispatch(parser, holder[0])
                sys.stdout.flush()  # a full disk or closed stdout fails the invocation here, not at exit
            except (KeyboardInterrupt, SystemExit):
                raise
            except BrokenPipeError:
                if not was_interrupted():
                    return _quiet_broken_pipe()
                raise KeyboardInterrupt from None
            except BaseException as exc:
                if was_interrupted():  # e.g. BrokenProcessPool after Ctrl-C reached the workers too
                    raise KeyboardInterrupt from None
                code = _error_code(exc, bool(getattr(holder[0] if holder else _partial_args(raw), "verbose", False)))
            if was_interrupted():  # swallowed by a library on the way: never a success
                raise KeyboardInterrupt
            if code != EXIT_OK:
                _clear_after_failure(raw, holder[0] if holder else None, interrupted=False, started_ns=started_ns,
                                     code=code)
        except KeyboardInterrupt:
            return _interrupted(raw, holder[0] if holder else None, started_ns, process=argv is None)
    return code


def _partial_args(argv: list[str]) -> argparse.Namespace:
    """What can be known of an invocation that failed before (or while) parsing: ``--verbose``."""
    return argparse.Namespace(verbose="--verbose" in argv or "-v" in argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
