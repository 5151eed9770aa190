"""What-if blockages: --block rectangles and the layer map's role "blocked" become obstacles of kind blocked."""
from __future__ import annotations

import pytest
from shapely.geometry import box

from basis.errors import ConfigError
from cad_import import Layout
from cad_import.blockages import BLOCKED_LAYER, parse_block, with_blockages
from cad_import.errors import CadImportError
from cad_import.layer_map import read_layer_map
from cad_import.layout import LayerRole, ObstacleKind, obstacle_kind


def _room() -> Layout:
    return Layout.from_polygons({"WALLS": box(0, 0, 10, 10).difference(box(0.2, 0.2, 9.8, 9.8))},
                                probes={"P-1": (8.0, 8.0)}, docks={"D": (1.0, 1.0, 0.0)})


def test_parse_block_orders_corners_and_rejects_bad_text() -> None:
    assert parse_block("5,4,3,2") == (3.0, 2.0, 5.0, 4.0)
    assert parse_block("1m, 2m, 3m, 4m") == (1.0, 2.0, 3.0, 4.0)
    for bad in ("1,2,3", "a,b,c,d", "1,2,1,5", "nan,0,1,1"):
        with pytest.raises(ConfigError, match="--block"):
            parse_block(bad)


def test_blockage_is_an_obstacle_of_kind_blocked_on_its_layer() -> None:
    room = _room()
    blocked = with_blockages(room, [(4.0, 4.0, 5.0, 6.0)])
    assert blocked.obstacles.area == pytest.approx(room.obstacles.area + 2.0)
    assert blocked.bounds == room.bounds and blocked.probes == room.probes and blocked.docks == room.docks
    assert blocked.kind_of(BLOCKED_LAYER) is ObstacleKind.BLOCKED
    assert obstacle_kind(BLOCKED_LAYER) is ObstacleKind.BLOCKED  # a twin task without the layer table agrees
    assert blocked.layers[BLOCKED_LAYER].role is LayerRole.OBSTACLE
    assert any("what-if" in w for w in blocked.warnings)
    assert with_blockages(room, []) is room


def test_blockage_outside_the_drawing_is_refused() -> None:
    with pytest.raises(ConfigError, match="outside the drawing"):
        with_blockages(_room(), [(20.0, 20.0, 21.0, 21.0)])


def test_layer_map_role_blocked_reads_as_blocked_obstacle(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "firetwin-layers.toml"
    path.write_text('[layers."PALLETS"]\nrole = "blocked"\n[layers."WALLS"]\nrole = "obstacle"\n')
    entry = read_layer_map(path).get("pallets")
    assert entry is not None and entry.role is LayerRole.OBSTACLE and entry.kind is ObstacleKind.BLOCKED
    path.write_text('[layers."PALLETS"]\nrole = "blocked"\nkind = "shelf"\n')
    with pytest.raises(CadImportError, match="implied by role"):
        read_layer_map(path)
