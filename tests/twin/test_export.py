"""export_scene writes a glb/obj that trimesh reads back with the extruded heights."""
from __future__ import annotations

import errno
import os
import signal
import stat

import pytest
import trimesh
from shapely.geometry import box

from cad_import.layout import Layout
from firetwin.errors import ConfigError
from twin import export_scene

try:
    import resource
except ImportError:  # not POSIX
    resource = None


@pytest.fixture()
def layout() -> Layout:
    return Layout.from_polygons(
        {"SHELVES": box(0, 0, 1, 2), "WALLS": box(-2, -2, 4, 4).difference(box(-1.8, -1.8, 3.8, 3.8)), "NOGO": box(2, 2, 3, 3)}
    )


@pytest.mark.parametrize("suffix", [".glb", ".obj"])
def test_export_round_trips_through_trimesh(layout, tmp_path, suffix):
    path = export_scene(layout, tmp_path / f"scene{suffix}")
    assert path.exists() and path.stat().st_size > 0
    loaded = trimesh.load(path, force="scene")
    lo, hi = loaded.bounds
    assert hi[2] == pytest.approx(3.0, abs=1e-6)  # the walls are the tallest
    assert lo[0] <= -2.0 and hi[0] >= 4.0
    if suffix == ".glb":
        assert {"SHELVES", "WALLS", "NOGO", "FLOOR"} <= set(loaded.geometry)
        shelf = loaded.geometry["SHELVES"]
        assert shelf.bounds[1][2] == pytest.approx(2.0) and shelf.volume == pytest.approx(2.0 * 2.0, rel=1e-6)
        ring = loaded.geometry["WALLS"]
        assert ring.volume == pytest.approx(layout.obstacles_by_layer["WALLS"].area * 3.0, rel=1e-6)  # hole kept


def test_export_rejects_unknown_suffix(layout, tmp_path):
    with pytest.raises(ConfigError, match="suffix"):
        export_scene(layout, tmp_path / "scene.stl")


def test_export_leaves_only_the_file_with_ordinary_permissions(layout, tmp_path):
    old_umask = os.umask(0o027)
    try:
        path = export_scene(layout, tmp_path / "scene.glb")
    finally:
        os.umask(old_umask)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.glb"]  # no temporary file left behind
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~0o027


@pytest.mark.skipif(resource is None or not hasattr(signal, "SIGXFSZ"), reason="needs POSIX file-size limits")
def test_a_write_failing_midway_keeps_the_old_file_and_leaves_no_partial_or_temp_file(layout, tmp_path):
    target = tmp_path / "scene.glb"
    full_size = len(export_scene(layout, tmp_path / "probe" / "scene.glb").read_bytes())
    assert full_size > 2000
    target.write_bytes(b"previous scene")
    # a real short write: the kernel refuses to grow any file past the limit (EFBIG), as on a full disk
    old_limit = resource.getrlimit(resource.RLIMIT_FSIZE)
    old_handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (full_size // 2, old_limit[1]))
    try:
        with pytest.raises(OSError) as info:
            export_scene(layout, target)
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, old_limit)
        signal.signal(signal.SIGXFSZ, old_handler)
    assert target.read_bytes() == b"previous scene"  # not truncated, not half-written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["probe", "scene.glb"]  # the temporary file is removed
    assert info.value.errno == errno.EFBIG and info.value.filename == str(target)


def test_an_interrupted_export_leaves_no_file(layout, tmp_path, monkeypatch):
    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(trimesh.Scene, "export", interrupted)
    with pytest.raises(KeyboardInterrupt):
        export_scene(layout, tmp_path / "scene.glb")
    assert list(tmp_path.iterdir()) == []
