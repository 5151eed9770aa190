"""Reading the file: checks of the path, ``ezdxf.readfile`` (then ``ezdxf.recover`` for a damaged file), ezdxf's own
log lines captured into warnings, and the drawing units (``$INSUNITS`` codes).

ezdxf is the one DXF reader: every value (padded integers, binary DXF, encodings) is its business. What this module
adds is the naming of damage: a file cut short is closed again after its last complete entity and read, and the
damage record says so *before* anything that follows from it (``"the file is truncated after line N (no EOF)"``).
"""
from __future__ import annotations

import contextlib
import io
import logging
import os
import re
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from basis.text import one_line
from basis.units import LENGTH_UNITS_M, unit_metres
from cad_import.budgets import budget_error, check_regular_file, count_dxf_objects
from cad_import.errors import CadImportError

if TYPE_CHECKING:
    from ezdxf.document import Drawing

__all__ = ["DocumentRead", "INSUNITS", "captured_ezdxf_log", "check_path", "drawing_units", "read_document"]

#: ``$INSUNITS`` code -> unit name; metres come from :data:`basis.units.LENGTH_UNITS_M` or, for the units only DXF
#: knows, from :data:`_DXF_ONLY_UNITS_M`
_INSUNITS_NAMES: dict[int, str] = {
    1: "in", 2: "ft", 3: "mi", 4: "mm", 5: "cm", 6: "m", 7: "km", 8: "uin", 9: "mil", 10: "yd", 11: "angstrom",
    12: "nm", 13: "um", 14: "dm", 15: "dam", 16: "hm", 21: "us-ft",
}
_DXF_ONLY_UNITS_M: dict[str, float] = {
    "mi": 1609.344, "uin": 2.54e-8, "mil": 2.54e-5, "angstrom": 1e-10, "nm": 1e-9, "um": 1e-6, "dam": 10.0,
    "hm": 100.0, "us-ft": 1200.0 / 3937.0,
}
#: metres per drawing unit for the ``$INSUNITS`` codes, with the unit's short name
INSUNITS: dict[int, tuple[str, float]] = {
    code: (name, LENGTH_UNITS_M.get(name, _DXF_ONLY_UNITS_M.get(name, 0.0))) for code, name in _INSUNITS_NAMES.items()
}

#: file signatures of raster images (read them with ``cad_import.load_image`` instead)
_IMAGE_MAGIC = ((b"\x89PNG", "PNG"), (b"\xff\xd8\xff", "JPEG"), (b"BM", "BMP"), (b"GIF8", "GIF"))
#: most distinct ezdxf log lines kept as warnings (the rest are counted)
_MAX_LOG_LINES = 20


@dataclass(slots=True)
class DocumentRead:
    """The document and what reading it cost.

    Attributes
    ----------
    doc : ezdxf Drawing
        Never leaves the importer.
    damage : list[str]
        One reason per loss caused by the file itself (damaged structure, truncation), worded for the user.
    warnings : list[str]
        Notes of the reading (ezdxf.recover fixes, ezdxf log lines).
    """

    doc: "Drawing"
    damage: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


# ---- ezdxf log lines ---------------------------------------------------------------------------------------------
class LogCollector(logging.Handler):
    """Collects the ezdxf log records of one thread as one-line texts (see :func:`captured_ezdxf_log`)."""

    def __init__(self, thread: int) -> None:
        super().__init__(logging.WARNING)
        self.thread = thread
        self.lines: list[str] = []
        self._given: set[str] = set()
        self._dropped = 0

    def emit(self, record: logging.LogRecord) -> None:
        if record.thread != self.thread:
            return
        try:
            text = record.getMessage()
        except Exception:  # a malformed log call: keep its template
            text = str(record.msg)
        self.lines.append(one_line(text))

    def drain(self) -> list[str]:
        """The distinct lines collected since the last drain, as warnings (``"ezdxf: ..."``), at most
        :data:`_MAX_LOG_LINES` in all (then one line counting the rest)."""
        out = []
        for line in dict.fromkeys(self.lines):
            if line in self._given:
                continue
            self._given.add(line)
            if len(self._given) <= _MAX_LOG_LINES:
                out.append(f"ezdxf: {line}")
            else:
                self._dropped += 1
        self.lines.clear()
        return out

    def dropped_note(self) -> list[str]:
        return [f"ezdxf: and {self._dropped} more distinct log lines"] if self._dropped else []


_LOG_LOCK = threading.Lock()
_LOG_USERS = 0
_LOG_SAVED: tuple[bool, int] = (True, logging.NOTSET)


@contextlib.contextmanager
def captured_ezdxf_log(warnings: list[str]) -> Iterator[LogCollector]:
    """Route the ``ezdxf`` logger's WARNING+ records of this thread into warnings (``"ezdxf: ..."``).

    While any capture is active the logger does not propagate, so no ezdxf line reaches stderr (or the root
    logger); the handler is removed and the logger restored in ``finally``. Lines not yet taken with
    :meth:`LogCollector.drain` are appended to ``warnings`` on exit. Distinct lines are kept once, at most
    :data:`_MAX_LOG_LINES` of them (the rest counted).
    """
    global _LOG_USERS, _LOG_SAVED
    logger = logging.getLogger("ezdxf")
    collector = LogCollector(threading.get_ident())
    with _LOG_LOCK:
        if _LOG_USERS == 0:
            _LOG_SAVED = (logger.propagate, logger.level)
            logger.propagate = False
            if logger.level == logging.NOTSET or logger.level > logging.WARNING:
                logger.setLevel(logging.WARNING)
        _LOG_USERS += 1
        logger.addHandler(collector)
    try:
        yield collector
    finally:
        with _LOG_LOCK:
            logger.removeHandler(collector)
            _LOG_USERS -= 1
            if _LOG_USERS == 0:
                logger.propagate, level = _LOG_SAVED
                logger.setLevel(level)
        warnings.extend(collector.drain() + collector.dropped_note())


# ---- the file ------------------------------------------------------------------------------------------------------
def check_path(path: object, *, what: str = "path") -> Path:
    """``path`` as a :class:`Path`, or a :class:`CadImportError` for bytes, file objects and other non-paths.

    Examples
    --------
    >>> check_path(b"plan.dxf")
    Traceback (most recent call last):
    ...
    cad_import.errors.CadImportError: path must be a file path (str or os.PathLike), got bytes
    """
    if isinstance(path, (str, os.PathLike)) and not isinstance(path, bytes):
        fspath = os.fspath(path)
        if isinstance(fspath, str):
            if not fspath:
                raise CadImportError(f"{what} must be a file path, got an empty string")
            return Path(fspath)
    raise CadImportError(f"{what} must be a file path (str or os.PathLike), got {type(path).__name__}")


def _check_file(path: Path, max_bytes: float, max_objects: int | None) -> None:
    """Raise a clear :class:`CadImportError` for a missing, empty, unreadable, oversized (``file_mb`` budget), not
    regular (FIFO, device) or obviously non-DXF file."""
    name = one_line(path)
    size = check_regular_file(path, name, what="DXF file", limit_bytes=max_bytes, budget="file_mb")
    if max_objects is not None and size > max_objects * 4:  # a DXF object takes at least 4 bytes ("0\nX\n")
        objects = count_dxf_objects(path)
        if objects > max_objects:
            raise budget_error(name, f"the DXF file has {objects:,} objects (group-code-0 tags; refused before "
                               f"reading it)", objects, "entities", max_objects)
    try:
        with path.open("rb") as handle:
            head = handle.read(64)
    except OSError as error:
        raise CadImportError(f"{name}: cannot be read ({one_line(error.strerror or error)})") from None
    if size == 0:
        raise CadImportError(f"{name}: the file is empty, not a DXF drawing")
    image = next((kind for magic, kind in _IMAGE_MAGIC if head.startswith(magic)), None)
    if image is not None:
        raise CadImportError(f"{name}: this is not a DXF file (looks like a {image} image); to import it as a raster "
                             f"floor plan use load_image(path, width_m=...) or `firetwin import FILE --image-width LEN`")
    if head.startswith((b"%PDF", b"PK\x03\x04")):
        raise CadImportError(f"{name}: this is not a DXF file (looks like a PDF or archive)")
    if head.startswith(b"AC10") and b"\n" not in head[:8]:
        raise CadImportError(f"{name}: this is a DWG file; export it as DXF from your CAD program first")


@dataclass(frozen=True, slots=True)
class _Salvage:
    """A truncated ASCII DXF closed again: the repaired bytes, where the file ends and what was kept."""

    data: bytes | None  # None: cut too early to close again
    lines: int  # line count of the file as it is
    entities_kept: int  # complete ENTITIES-section entities before the cut
    section: str  # the section the cut is in
    after_section: bool  # the file ends right after a complete section (ENDSEC), only EOF is missing


def _salvage_truncated(data: bytes) -> _Salvage | None:
    """An ASCII DXF cut short, closed again after its last complete entity (plus ENDBLK/ENDSEC/EOF).

    None when the file is not a truncated ASCII DXF (it has an EOF, is binary, or its tags are garbage before the
    cut).
    """
    if data.startswith(b"AutoCAD Binary DXF"):
        return None
    lines = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").split(b"\n")
    line_count = len(lines) - 1 if lines and lines[-1] == b"" else len(lines)
    last_zero = None  # line index of the last structure tag (group code 0)
    last_value = b""
    section: str | None = None
    block = False
    section_at_zero: str | None = None
    block_at_zero = False
    entities = entities_at_zero = 0
    for index in range(0, len(lines) - 1, 2):
        try:
            code = int(lines[index])
        except ValueError:
            if index >= len(lines) - 3:
                break  # the cut is inside this last tag
            return None  # garbage inside the file: damaged, not cut short
        if code != 0:
            continue
        value = lines[index + 1].strip()
        if value == b"EOF":
            return None  # complete: not truncated
        last_zero, section_at_zero, block_at_zero, entities_at_zero = index, section, block, entities
        last_value = value
        if value == b"SECTION":
            section = "?"
            if index + 3 < len(lines):
                section = lines[index + 3].strip().decode("ascii", "replace")
        elif value == b"ENDSEC":
            section = None
        elif value == b"BLOCK":
            block = True
        elif value == b"ENDBLK":
            block = False
        elif section == "ENTITIES":
            entities += 1
    if last_zero is None or section_at_zero is None:  # cut before any entity: nothing to close again
        return _Salvage(None, line_count, 0, section or "HEADER", False)
    tail = [b"0\nENDBLK"] if block_at_zero and section_at_zero == "BLOCKS" else []
    tail.append(b"0\nENDSEC\n0\nEOF\n")
    return _Salvage(b"\n".join(lines[:last_zero] + tail), line_count, max(0, entities_at_zero), section_at_zero,
                    last_value == b"ENDSEC")


def read_document(path: Path, *, max_bytes: float = float("inf"), max_objects: int | None = None) -> DocumentRead:
    """Read ``path`` with ezdxf: ``readfile``, then ``recover`` (a truncated file closed again first).

    Call it inside :func:`captured_ezdxf_log` so that ezdxf's log lines become warnings.

    Raises
    ------
    CadImportError
        For a missing, empty, unreadable or non-DXF file, or one neither reader can read.
    """
    from ezdxf import recover
    from ezdxf.filemanagement import readfile

    _check_file(path, max_bytes, max_objects)
    name = one_line(path)
    try:
        return DocumentRead(readfile(str(path)))
    except Exception as error:  # damaged: try the recover loader before giving up
        first_error = error_text(error)
    salvage = None
    try:
        salvage = _salvage_truncated(path.read_bytes())
    except (OSError, MemoryError):
        pass
    truncated = None
    if salvage is not None:  # cut short: read what is there, closed again
        if salvage.after_section:
            truncated = (f"the file is truncated after line {salvage.lines} (no EOF): it ends after a complete "
                         f"{one_line(salvage.section)} section, anything after it is missing "
                         f"({salvage.entities_kept} modelspace entities read)")
        else:
            truncated = (f"the file is truncated after line {salvage.lines} (no EOF): everything after the last "
                         f"complete entity is missing ({salvage.entities_kept} modelspace entities read, the cut is "
                         f"in the {one_line(salvage.section)} section)")
        if salvage.data is not None:
            try:
                doc, auditor = recover.read(io.BytesIO(salvage.data))
            except Exception:
                pass
            else:
                return DocumentRead(doc, [truncated], _auditor_notes(auditor))
    try:
        doc, auditor = recover.readfile(str(path))
    except Exception as error:
        raise CadImportError(
            f"{name}: {truncated + '; it is ' if truncated else ''}not a readable DXF file ({first_error}; "
            f"ezdxf.recover also failed: {error_text(error)})"
        ) from None
    reason = truncated or (f"the file is damaged ({first_error}); ezdxf.recover rebuilt its structure, parts may "
                           f"be missing")
    return DocumentRead(doc, [reason], _auditor_notes(auditor))


_LOSS_WORDS = re.compile(r"ignor|skipped|missing required", re.IGNORECASE)
_TABLE_WORDS = re.compile(r"\btable\b|\bCLASSES\b", re.IGNORECASE)


def log_damage(lines: list[str]) -> list[str]:
    """The ezdxf log lines (``"ezdxf: ..."``) of a read that mean content of the file was left out, as damage.

    ezdxf reads past some structure errors by ignoring what it cannot place (tags outside a section, a block
    without ENDBLK or name); that content may be geometry. Notes about tables and classes are not geometry.

    Examples
    --------
    >>> log_damage(["ezdxf: DXF Structure Warning: found tags outside a SECTION, ignored by ezdxf."])
    ['the file is damaged: ezdxf left part of it out (DXF Structure Warning: found tags outside a SECTION, ignored by ezdxf.)']
    """
    damage = []
    for line in lines:
        text = line.removeprefix("ezdxf: ")
        if _LOSS_WORDS.search(text) and not _TABLE_WORDS.search(text):
            damage.append(f"the file is damaged: ezdxf left part of it out ({text})")
    return damage


def error_text(error: BaseException, *, limit: int = 200) -> str:
    """``Type: message`` of an exception as one line (the type not repeated when the message starts with it)."""
    name = type(error).__name__
    text = str(error)
    if not text.startswith(name):
        text = f"{name}: {text}" if text else name
    return one_line(text, limit=limit)


def _auditor_notes(auditor: object) -> list[str]:
    notes = []
    for entry in list(getattr(auditor, "fixes", [])) + list(getattr(auditor, "errors", [])):
        notes.append(f"recover: {one_line(getattr(entry, 'message', entry))}")
    return notes


def drawing_units(doc: "Drawing", units: str | None) -> tuple[str | None, float | None, int]:
    """Unit name, metres per drawing unit (None when unknown) and the ``$INSUNITS`` code.

    ``units`` (the caller's, a :func:`basis.units.unit_metres` name) wins over the header.
    """
    try:
        code = int(doc.header.get("$INSUNITS", 0) or 0)
    except (TypeError, ValueError):
        code = 0
    if units is not None:
        name, factor = unit_metres(units)
        return name, factor, code
    if code in INSUNITS:
        name, factor = INSUNITS[code]
        return name, factor, code
    return None, None, code
