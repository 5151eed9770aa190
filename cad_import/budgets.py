"""Resource budgets of the importer: checked before the work, each refusal a one-line :class:`CadImportError`.

A hostile or careless input (a 26 KB file of nested block copies, a MINSERT of a million copies, a polyline of a
million vertices, a checkerboard image, ``/dev/zero`` as a layer map) must not eat the machine: every stage that
can grow checks what it is about to make against a budget first, and the error names the budget, the file or
entity, and how to raise it. The defaults admit every real warehouse drawing we know (the reference warehouse tiled
56 times, about 22,000 entities, uses under 1 % of each) and keep the import under about 2 GB and a minute.

Budgets are raised per call (``load_layout(..., budgets={"vertices": 2e7})``, ``load_image(..., budgets=...)``)
or for every call of a process through the environment variable ``FIRETWIN_IMPORT_BUDGETS``
(``"vertices=2e7,file_mb=200"``; the command line reads it too).
"""
from __future__ import annotations

import math
import os
import stat
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path

from basis.text import one_line
from cad_import.errors import CadImportError

__all__ = ["BUDGETS_ENV", "ImportBudgets", "budget_error", "check_regular_file", "count_dxf_objects", "resolve_budgets"]

#: the environment variable with budget overrides, ``"name=value,name=value"``
BUDGETS_ENV = "FIRETWIN_IMPORT_BUDGETS"


@dataclass(frozen=True, slots=True)
class ImportBudgets:
    """Most of each resource one import may use (see the module docstring for how to raise them).

    Attributes
    ----------
    file_mb : float
        Size of the drawing or image file, MB (10^6 bytes); ezdxf needs about ten times the file size in memory and
        reads about 1 MB per second.
    vertices : int
        Vertices of all obstacle shapes after block expansion (each costs some 200 bytes through the assembly).
    entity_vertices : int
        Vertices of one entity's shape (a single wall polyline, one flattened curve).
    entities : int
        DXF objects in the file (group-code-0 tags of an ASCII DXF: entities, vertices, table entries), counted in
        a scan of the bytes before ezdxf reads it (ezdxf needs some 0.2 ms and 2 kB per object).
    pieces : int
        Shapes (entity copies) block expansion may produce: INSERT copies, MINSERT grids, nested blocks.
    probes : int
        Probe and dock markers (POINTs and block references on probe/dock layers).
    image_rectangles : int
        Rectangles a raster image's obstacle pixels may form (row runs: at most 16 times as many); their union
        takes some seconds per 10^4 rectangles when they only touch at corners (a checkerboard).
    memory_mb : float
        Estimated working memory of one step (decoded image, block expansion), MB.
    layer_map_kb : float
        Size of a layer map file, kB.
    """

    file_mb: float = 40.0
    vertices: int = 4_000_000
    entity_vertices: int = 250_000
    entities: int = 200_000
    pieces: int = 1_000_000
    probes: int = 20_000
    image_rectangles: int = 50_000
    memory_mb: float = 1200.0
    layer_map_kb: float = 1024.0

    def with_overrides(self, overrides: Mapping[str, object], origin: str) -> "ImportBudgets":
        """A copy with ``overrides`` (budget name -> positive number); ``origin`` names them in errors."""
        known = {f.name: f.type for f in fields(self)}
        values: dict[str, float | int] = {}
        for name, raw in overrides.items():
            key = str(name).strip().lower().replace("-", "_")
            if key not in known:
                raise CadImportError(f"{origin}: unknown import budget {one_line(repr(name))} (known: "
                                     f"{', '.join(known)})")
            try:
                number = float(raw)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                number = float("nan")
            if not (number > 0 and number < 1e18):  # NaN fails too
                raise CadImportError(f"{origin}: import budget {key} must be a positive number, got "
                                     f"{one_line(repr(raw))}")
            values[key] = int(number) if getattr(self, key).__class__ is int else number
        return replace(self, **values)  # type: ignore[arg-type]


def _from_env() -> dict[str, str]:
    text = os.environ.get(BUDGETS_ENV, "").strip()
    if not text:
        return {}
    pairs: dict[str, str] = {}
    for item in text.replace(";", ",").split(","):
        if not item.strip():
            continue
        name, sep, value = item.partition("=")
        if not sep:
            raise CadImportError(f"{BUDGETS_ENV}: expected name=value pairs, got {one_line(repr(item.strip()))}")
        pairs[name.strip()] = value.strip()
    return pairs


def resolve_budgets(budgets: "ImportBudgets | Mapping[str, object] | None") -> ImportBudgets:
    """The budgets of one call: the defaults, then ``FIRETWIN_IMPORT_BUDGETS``, then the caller's ``budgets``."""
    if isinstance(budgets, ImportBudgets):
        return budgets
    resolved = ImportBudgets().with_overrides(_from_env(), BUDGETS_ENV)
    if budgets is None:
        return resolved
    if not isinstance(budgets, Mapping):
        raise CadImportError(f"budgets: expected a mapping of budget names to numbers or ImportBudgets, got "
                             f"{type(budgets).__name__}")
    return resolved.with_overrides(budgets, "budgets")


def _number(value: float) -> str:
    return f"{value:,.0f}" if value >= 100 else f"{value:g}"


def budget_error(source: str, statement: str, needed: float, budget: str, limit: float) -> CadImportError:
    """The one-line refusal: ``"FILE: STATEMENT, more than the import budget NAME=M; raise it with ..."``.

    ``statement`` says what was found (``"INSERT 2A of block 'X' expands to 3e8 vertices"``), ``needed`` the amount
    in the budget's unit (the suggested raise covers it).
    """
    raise_value = f"{math.ceil(max(needed * 1.1, limit * 2)):d}"
    return CadImportError(
        f"{source}: {statement}, more than the import budget {budget}={_number(limit)}; "
        f"if the input is meant to be this large, raise it with {BUDGETS_ENV}=\"{budget}={raise_value}\" "
        f"(Python: budgets={{'{budget}': {raise_value}}})"
    )


def check_regular_file(path: Path, source: str, *, what: str, limit_bytes: float, budget: str) -> int:
    """The size of ``path`` in bytes; a :class:`CadImportError` for a FIFO, device, socket or a file over budget.

    A FIFO would block the read forever and ``/dev/zero`` never ends: only regular files are read.
    """
    try:
        info = path.stat()
    except FileNotFoundError:
        raise CadImportError(f"{source}: no such file") from None
    except OSError as error:
        raise CadImportError(f"{source}: cannot be read ({one_line(error.strerror or error)})") from None
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise CadImportError(f"{source}: is a directory, not a {what}")
    if not stat.S_ISREG(mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a character device" if stat.S_ISCHR(mode)
                else "a block device" if stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a file")
        raise CadImportError(f"{source}: is {kind}, not a regular file; firetwin reads a {what} only from a regular "
                             f"file (save it to disk first)")
    if info.st_size > limit_bytes:
        unit, scale = ("kB", 1e3) if budget == "layer_map_kb" else ("MB", 1e6)
        raise budget_error(source, f"the {what} is {info.st_size / scale:,.1f} {unit} (refused before reading it)",
                           info.st_size / scale, budget, limit_bytes / scale)
    return int(info.st_size)


#: the group code 0 line of an ASCII DXF as ezdxf and most CAD programs write it (LF or CRLF, padded or not)
_ZERO_TAGS = (b"\n  0\n", b"\n0\n", b"\n  0\r\n", b"\n0\r\n", b"\n 0\n", b"\n 0\r\n")


def count_dxf_objects(path: Path, *, chunk: int = 1 << 22) -> int:
    """How many group-code-0 tags an ASCII DXF has (an upper bound of its entities), read in chunks.

    0 for a binary DXF (its size budget applies alone). A tag split across two chunks is found through the last
    bytes of the previous chunk carried over (those bytes' own tags are not counted twice).
    """
    count = 0
    with path.open("rb") as handle:
        head = handle.read(22)
        if head.startswith(b"AutoCAD Binary DXF"):
            return 0
        carry = b"\n" + head
        count += sum(carry.count(tag) for tag in _ZERO_TAGS)
        while True:
            block = handle.read(chunk)
            if not block:
                return count
            carry = carry[-6:]
            data = carry + block
            count += sum(data.count(tag) - carry.count(tag) for tag in _ZERO_TAGS)
            carry = data
