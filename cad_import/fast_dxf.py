"""A fast reader for plain ASCII DXF files: just what the importer needs, in one pass over the tags.

``ezdxf.readfile`` builds a full document (every entity object, handles database, object section), which costs
about 60 microseconds per entity. The importer only needs the header units, the layer table, the block definitions
and the modelspace entities, most of them simple (LINE, LWPOLYLINE, CIRCLE, ARC, POINT, INSERT with ATTRIBs).
:func:`read_fast` reads those directly from the group codes; the few complex entity kinds (HATCH, MPOLYGON,
SPLINE, ELLIPSE, SOLID, TRACE, 3DFACE) are built as real ezdxf entities from their own tags, lazily, only when the
importer asks for their geometry.

The returned document mimics the small part of the ezdxf API the importer uses (``header.get``, ``layers.get``,
``blocks.get``, ``modelspace()``, entity ``dxftype()`` / ``dxf`` / ``lwpoints.values`` / ``attribs``). Anything
unusual - binary DXF, POLYLINE/VERTEX structures, unknown entity kinds, a structure error - returns ``None`` and the
caller falls back to ezdxf, which also handles damaged files.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Iterator

import numpy as np

#: read natively from the group codes
_NATIVE = frozenset({"LINE", "LWPOLYLINE", "CIRCLE", "ARC", "POINT", "INSERT"})
#: built as ezdxf entities from their tags when needed
_DELEGATED = frozenset({"HATCH", "MPOLYGON", "SPLINE", "ELLIPSE", "SOLID", "TRACE", "3DFACE"})
#: never geometry: only their type and layer are read
_ANNOTATION = frozenset({
    "TEXT", "MTEXT", "ATTDEF", "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION", "LEADER", "MLEADER",
    "MULTILEADER", "TOLERANCE", "VIEWPORT", "XLINE", "RAY", "IMAGE", "WIPEOUT", "UNDERLAY", "PDFUNDERLAY",
    "DWFUNDERLAY", "DGNUNDERLAY", "OLE2FRAME", "ACAD_TABLE", "HELIX",
})
_Z = (0.0, 0.0, 1.0)


class _Unsupported(Exception):
    """The file needs the full ezdxf reader."""


class _Namespace:
    """Attribute bag standing in for ``entity.dxf``; unknown attributes are looked up on the real entity."""

    def __init__(self, owner: "_Entity", values: dict[str, Any]) -> None:
        self.__dict__.update(values)
        self.__dict__["_owner"] = owner

    def __getattr__(self, name: str) -> Any:
        return getattr(self._owner.real().dxf, name)

    def get(self, name: str, default: Any = None) -> Any:
        try:
            return getattr(self, name)
        except AttributeError:
            return default

    def hasattr(self, name: str) -> bool:
        return name in self.__dict__ or self._owner.real().dxf.hasattr(name)


class _Points:
    __slots__ = ("values",)

    def __init__(self, values: np.ndarray) -> None:
        self.values = values


class _Entity:
    """One entity read from the tags; ``real()`` builds the ezdxf entity on demand."""

    def __init__(self, doc: "FastDocument", kind: str, start: int, stop: int, values: dict[str, Any]) -> None:
        self._doc, self._kind, self._span = doc, kind, (start, stop)
        self._real: Any = None
        self.dxf = _Namespace(self, values)
        self.attribs: list[_Entity] = []
        # no ``closed`` / ``lwpoints`` here: only LWPOLYLINE sets them; other kinds reach the real entity's

    def dxftype(self) -> str:
        return self._kind

    def real(self) -> Any:
        if self._real is None:
            self._real = self._doc.build(*self._span)
        return self._real

    def __getattr__(self, name: str) -> Any:  # methods of the real entity (paths, construction_tool, ...)
        return getattr(self.real(), name)


class _Block:
    def __init__(self, name: str, base_point: tuple[float, float, float]) -> None:
        self.name = name
        self.entities: list[_Entity] = []
        self.block = type("BlockEntity", (), {})()
        self.block.dxf = type("BlockDxf", (), {"base_point": base_point, "name": name})()

    def __iter__(self) -> Iterator[_Entity]:
        return iter(self.entities)

    def __len__(self) -> int:
        return len(self.entities)


class _Layer:
    def __init__(self, flags: int, color: int) -> None:
        self._frozen, self._off = bool(flags & 1), color < 0

    def is_frozen(self) -> bool:
        return self._frozen

    def is_off(self) -> bool:
        return self._off


class _Table(dict):
    def get(self, name: str, default: Any = None) -> Any:  # DXF names are case-insensitive
        return dict.get(self, name.upper(), default)


class FastDocument:
    """The parts of a DXF document the importer reads (see the module docstring)."""

    def __init__(self, codes: list[int], values: list[str]) -> None:
        self._codes, self._values = codes, values
        self.header: dict[str, Any] = {}
        self.layers = _Table()
        self.blocks = _Table()
        self._modelspace: list[_Entity] = []

    def modelspace(self) -> list[_Entity]:
        return self._modelspace

    def build(self, start: int, stop: int) -> Any:
        """The ezdxf entity of the tags ``[start, stop)``."""
        from ezdxf.entities import factory
        from ezdxf.lldxf.extendedtags import ExtendedTags
        from ezdxf.lldxf.tagger import ascii_tags_loader, tag_compiler

        text = "".join(f"{self._codes[i]}\n{self._values[i]}\n" for i in range(start, stop)) + "0\nEOF\n"
        tags = list(tag_compiler(ascii_tags_loader(io.StringIO(text))))  # the sentinel flushes the last vertex
        return factory.load(ExtendedTags(tags[:-1]))


def _point(tags: dict[int, str], code: int, default: tuple[float, float, float] = (0.0, 0.0, 0.0)):
    x = tags.get(code)
    if x is None:
        return default
    return (float(x), float(tags.get(code + 10, 0.0)), float(tags.get(code + 20, 0.0)))


def read_fast(path: Path) -> FastDocument | None:
    """Read a plain ASCII DXF the fast way, or return ``None`` when it needs the full ezdxf reader."""
    try:
        data = path.read_bytes()
        if data.startswith(b"AutoCAD Binary DXF"):
            return None
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            text = data.decode("cp1252", errors="replace")
        # ezdxf's rule: lines end at \n, \r\n or \r (text mode); a value loses only its line ending, a group
        # code is read with int() (surrounding whitespace allowed)
        lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        if len(lines) % 2:
            lines.append("")
        codes = [int(c) for c in lines[0::2]]
        values = lines[1::2]
        return _parse(codes, values)
    except (_Unsupported, ValueError, IndexError, KeyError, TypeError, UnicodeError, OverflowError):
        return None


def _parse(codes: list[int], values: list[str]) -> FastDocument:
    doc = FastDocument(codes, values)
    starts = [i for i, code in enumerate(codes) if code == 0]
    if not starts or any(code != 999 for code in codes[: starts[0]]):
        raise _Unsupported("tags before the first structure tag")
    starts.append(len(codes))
    section = ""
    block: _Block | None = None
    in_layer_table = False
    last_insert: _Entity | None = None
    seen_eof = seen_entities = False
    for index in range(len(starts) - 1):
        start, stop = starts[index], starts[index + 1]
        kind = values[start]
        if kind == "SECTION":
            if section or not (start + 1 < stop and codes[start + 1] == 2):
                raise _Unsupported("malformed SECTION")  # damaged: ezdxf.recover's job
            section = values[start + 1]
            seen_entities = seen_entities or section == "ENTITIES"
            if section == "HEADER":
                _parse_header(codes, values, start + 2, stop, doc.header)
            continue
        if kind == "ENDSEC":
            if not section or block is not None:
                raise _Unsupported("ENDSEC without SECTION")
            section = ""
            continue
        if kind == "EOF":
            if section:
                raise _Unsupported("EOF inside a section")
            seen_eof = True
            break
        if not section:
            raise _Unsupported(f"{kind} outside any section")
        if section == "TABLES":
            if kind == "TABLE":
                in_layer_table = start + 1 < stop and values[start + 1] == "LAYER"
            elif kind == "ENDTAB":
                in_layer_table = False
            elif kind == "LAYER" and in_layer_table:
                tags = _first_tags(codes, values, start + 1, stop)
                doc.layers[tags.get(2, "0").upper()] = _Layer(int(tags.get(70, 0)), int(tags.get(62, 7)))
            continue
        if section == "BLOCKS":
            if kind == "BLOCK":
                tags = _first_tags(codes, values, start + 1, stop)
                block = _Block(tags.get(2, ""), _point(tags, 10))
                doc.blocks[block.name.upper()] = block
            elif kind == "ENDBLK":
                block = None
            elif block is not None:
                last_insert = _entity(doc, kind, start, stop, block.entities, last_insert)
            continue
        if section == "ENTITIES":
            last_insert = _entity(doc, kind, start, stop, doc._modelspace, last_insert)
    if not seen_eof or not seen_entities:
        raise _Unsupported("incomplete file")
    return doc


def _parse_header(codes: list[int], values: list[str], start: int, stop: int, header: dict[str, Any]) -> None:
    name = None
    for i in range(start, stop):
        code = codes[i]
        if code == 9:
            name = values[i]
        elif name == "$INSUNITS" and code == 70:
            header["$INSUNITS"] = int(values[i])
        elif name in ("$EXTMIN", "$EXTMAX") and code in (10, 20):
            header.setdefault(name, [0.0, 0.0, 0.0])[0 if code == 10 else 1] = float(values[i])


def _first_tags(codes: list[int], values: list[str], start: int, stop: int) -> dict[int, str]:
    """The first value of each group code in ``[start, stop)``, skipping application groups (``102 {NAME ... 102 }``)."""
    tags: dict[int, str] = {}
    in_app_group = False
    for i in range(start, stop):
        code = codes[i]
        if code == 102:
            in_app_group = values[i].startswith("{")
            continue
        if in_app_group:
            continue
        if code == 101:  # an embedded object (e.g. the MTEXT of an ATTRIB) starts: not ours
            break
        if code not in tags and code < 1000:
            tags[code] = values[i]
    return tags


def _entity(doc: FastDocument, kind: str, start: int, stop: int, out: list[_Entity],
            last_insert: _Entity | None) -> _Entity | None:
    """Read one entity into ``out``; returns the INSERT that following ATTRIBs belong to (or None)."""
    codes, values = doc._codes, doc._values
    if kind == "ATTRIB":
        if last_insert is not None:
            tags = _first_tags(codes, values, start + 1, stop)
            last_insert.attribs.append(_Entity(doc, kind, start, stop, {"tag": tags.get(2, ""),
                                                                          "text": tags.get(1, "")}))
        return last_insert
    if kind == "SEQEND":
        return None
    if kind not in _NATIVE and kind not in _DELEGATED and kind not in _ANNOTATION:
        raise _Unsupported(kind)  # POLYLINE, proxies, 3D solids...: let ezdxf read the file
    tags = _first_tags(codes, values, start + 1, stop)
    if tags.get(67) == "1":
        return None  # paperspace
    common = {"layer": tags.get(8, "0"), "handle": tags.get(5, "")}
    if kind not in _NATIVE:
        out.append(_Entity(doc, kind, start, stop, common))
        return None
    extrusion = _point(tags, 210, _Z)
    if kind == "LINE":
        common.update(start=_point(tags, 10), end=_point(tags, 11), extrusion=extrusion)
    elif kind in ("CIRCLE", "ARC"):
        common.update(center=_point(tags, 10), radius=float(tags.get(40, 0.0)), extrusion=extrusion,
                      start_angle=float(tags.get(50, 0.0)), end_angle=float(tags.get(51, 360.0)))
    elif kind == "POINT":
        common.update(location=_point(tags, 10), extrusion=extrusion)
    elif kind == "LWPOLYLINE":
        vertices: list[list[float]] = []
        in_app_group = False
        for i in range(start + 1, stop):
            code = codes[i]
            if code == 102:
                in_app_group = values[i].startswith("{")
            elif in_app_group or code >= 1000:
                continue
            elif code == 10:
                vertices.append([float(values[i]), 0.0, 0.0, 0.0, 0.0])
            elif vertices:
                if code == 20:
                    vertices[-1][1] = float(values[i])
                elif code == 40:
                    vertices[-1][2] = float(values[i])
                elif code == 41:
                    vertices[-1][3] = float(values[i])
                elif code == 42:
                    vertices[-1][4] = float(values[i])
        common.update(elevation=float(tags.get(38, 0.0)), extrusion=extrusion, flags=int(tags.get(70, 0)),
                      const_width=float(tags.get(43, 0.0)))
        entity = _Entity(doc, kind, start, stop, common)
        entity.lwpoints = _Points(np.array(vertices, dtype=float).reshape(-1))
        entity.closed = bool(int(tags.get(70, 0)) & 1)
        out.append(entity)
        return None
    elif kind == "INSERT":
        common.update(name=tags.get(2, ""), insert=_point(tags, 10), xscale=float(tags.get(41, 1.0)),
                      yscale=float(tags.get(42, 1.0)), zscale=float(tags.get(43, 1.0)),
                      rotation=float(tags.get(50, 0.0)), extrusion=extrusion,
                      column_count=int(tags.get(70, 1)), row_count=int(tags.get(71, 1)),
                      column_spacing=float(tags.get(44, 0.0)), row_spacing=float(tags.get(45, 0.0)))
        entity = _Entity(doc, kind, start, stop, common)
        out.append(entity)
        return entity if tags.get(66) == "1" else None
    out.append(_Entity(doc, kind, start, stop, common))
    return None
