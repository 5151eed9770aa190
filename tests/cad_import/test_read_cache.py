"""A drawing read again with the same options is the same Layout without a second parse; any change to its bytes or
to an option that shapes the import reads it again; a read that fails is never kept."""
from __future__ import annotations

import os
from pathlib import Path

import ezdxf
import pytest

import cad_import.dxf_reader as reader
from cad_import import InputIntegrityError, LayerMap, LayerMapEntry, LayerRole, load_layout


def _write(path: Path, width: float = 400.0, extra: str | None = None) -> Path:
    """A room of walls (cm), with a box on layer ``extra`` outside it when given."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (width, 0), (width, 300), (0, 300)], close=True, dxfattribs={"layer": "WALLS"})
    if extra is not None:
        msp.add_lwpolyline([(900, 0), (1000, 0), (1000, 100), (900, 100)], close=True, dxfattribs={"layer": extra})
    doc.saveas(path)
    return path


@pytest.fixture
def parses(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    """The files the importer parses (ezdxf and the conversion), from an empty cache."""
    seen: list[Path] = []
    real = reader._load

    def counted(file_path, *args, **kwargs):  # type: ignore[no-untyped-def]
        seen.append(file_path)
        return real(file_path, *args, **kwargs)

    monkeypatch.setattr(reader, "_load", counted)
    reader._READ.clear()
    yield seen
    reader._READ.clear()


def test_the_same_file_and_options_give_the_same_layout_without_a_second_parse(tmp_path, parses) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path / "room.dxf")
    first = load_layout(path)
    again = load_layout(path)
    assert again is first and len(parses) == 1
    assert load_layout(str(path)) is first  # the same path as a string


def test_new_bytes_at_the_same_path_are_read_again(tmp_path, parses) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path / "room.dxf")
    stat = path.stat()
    first = load_layout(path)
    _write(path, width=500.0)  # the same number of characters: the same size
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # and the same modification time
    assert path.stat().st_size == stat.st_size
    second = load_layout(path)
    assert len(parses) == 2 and second.bounds != first.bounds


def test_every_option_that_shapes_the_import_reads_again(tmp_path, parses) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path / "room.dxf", extra="ZONE_7Q")
    with pytest.raises(InputIntegrityError):
        load_layout(path)  # ZONE_7Q has no role: the gate stops it, and nothing is kept
    with pytest.raises(InputIntegrityError):
        load_layout(path)
    assert len(parses) == 2
    variants = [dict(unassigned="obstacle"), dict(obstacle_layers=["ZONE_7Q"]), dict(ignore_layers=["ZONE_7Q"]),
                dict(obstacle_layers=["ZONE_7Q"], units="m"), dict(obstacle_layers=["ZONE_7Q"], line_width_m=0.1),
                dict(layer_map=LayerMap({"ZONE_7Q": LayerMapEntry(LayerRole.OBSTACLE)}))]
    layouts = [load_layout(path, **options) for options in variants]  # type: ignore[arg-type]
    assert len(parses) == 2 + len(variants)
    assert len({id(layout) for layout in layouts}) == len(variants)
    assert layouts[3].bounds == tuple(100 * v for v in layouts[1].bounds)  # the same file read in metres
    assert [load_layout(path, **options) for options in variants] == layouts  # type: ignore[arg-type]
    assert len(parses) == 2 + len(variants)  # each read again with its own options: from the cache


def test_a_file_rewritten_while_it_is_read_is_not_kept(tmp_path, parses, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path / "room.dxf")
    counted = reader._load

    def rewriting(file_path, *args, **kwargs):  # type: ignore[no-untyped-def]
        layout = counted(file_path, *args, **kwargs)
        stat = path.stat()
        _write(path, width=500.0)  # new bytes, the same size and time: only the hash tells
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
        return layout

    monkeypatch.setattr(reader, "_load", rewriting)
    first = load_layout(path)
    monkeypatch.setattr(reader, "_load", counted)
    second = load_layout(path)
    assert len(parses) == 2 and second.bounds != first.bounds  # the new bytes, parsed
    assert load_layout(path) is second and len(parses) == 2


def test_a_fifo_is_refused_as_before_without_waiting(tmp_path, parses) -> None:  # type: ignore[no-untyped-def]
    from cad_import import CadImportError

    fifo = tmp_path / "plan.dxf"
    os.mkfifo(fifo)
    with pytest.raises(CadImportError, match="plan.dxf"):
        load_layout(fifo)  # the key is never made of it: no open that waits for a writer
