"""Scene: bodies per layer with the right heights, concave and holed polygons collide as drawn, the client closes."""
from __future__ import annotations

import pybullet as p
import pytest
from shapely.geometry import Polygon, box

import twin.scene as scene_module
from cad_import.layout import Layout
from firetwin.errors import ConfigError
from twin import RobotSpec, Scene, simulate
from twin.scene import FLOOR_LAYER, SceneRepresentation

REPRESENTATIONS = [r.value for r in SceneRepresentation]


def _connected(client: int) -> bool:
    return bool(p.getConnectionInfo(physicsClientId=client)["isConnected"])


def _connected_clients() -> set[int]:
    return {c for c in range(64) if _connected(c)}


@pytest.fixture()
def layered_layout() -> Layout:
    return Layout.from_polygons(
        {
            "A-SHELVES": box(0, 0, 1, 2),
            "WALLS": box(-3, -3, 5, -2.8),
            "COLUMNS": box(3, 3, 3.4, 3.4),
            "NOGO": box(-2, 1, -1, 2),
            "POCKET": box(3, -1, 4, 0),
        }
    )


@pytest.mark.parametrize("representation", REPRESENTATIONS)
def test_one_body_per_layer_with_the_kind_height(layered_layout, representation):
    expected = {"A-SHELVES": 2.0, "WALLS": 3.0, "COLUMNS": 3.0, "NOGO": 0.05, "POCKET": 1.0}
    with Scene(layered_layout, representation=representation) as scene:
        layers = sorted(scene.body_layer.values())
        assert layers == sorted([FLOOR_LAYER, *expected])
        for body, layer in scene.body_layer.items():
            if layer == FLOOR_LAYER:
                continue
            lo, hi = p.getAABB(body, physicsClientId=scene.client)
            minx, miny, maxx, maxy = layered_layout.obstacles_by_layer[layer].bounds
            assert (lo[0], lo[1], hi[0], hi[1]) == pytest.approx((minx, miny, maxx, maxy), abs=0.05)
            assert hi[2] == pytest.approx(expected[layer], abs=0.05)


def test_heights_override_and_validation(layered_layout):
    with Scene(layered_layout, heights={"shelf": 4.5}) as scene:
        (body,) = [b for b, name in scene.body_layer.items() if name == "A-SHELVES"]
        assert p.getAABB(body, physicsClientId=scene.client)[1][2] == pytest.approx(4.5, abs=0.05)
    with pytest.raises(ConfigError, match="heights"):
        Scene(layered_layout, heights={"roof": 1.0})
    with pytest.raises(ConfigError, match="heights"):
        Scene(layered_layout, heights={"wall": -1.0})
    with pytest.raises(ConfigError, match="representation"):
        Scene(layered_layout, representation="voxels")


def test_scene_closes_its_client_in_every_path(layered_layout, monkeypatch):
    with Scene(layered_layout) as scene:
        client = scene.client
        assert _connected(client)
    assert not _connected(client) and scene.closed
    scene.close()  # idempotent

    with pytest.raises(ZeroDivisionError):
        with Scene(layered_layout) as scene:
            client = scene.client
            1 / 0
    assert not _connected(client)

    before = _connected_clients()

    def broken(*args, **kwargs):
        raise RuntimeError("triangulation failed")

    monkeypatch.setattr(scene_module, "extrude_layer", broken)
    with pytest.raises(RuntimeError, match="triangulation"):
        Scene(layered_layout)
    assert _connected_clients() == before  # the half-built scene disconnected


def test_simulate_closes_the_scene_it_built(layered_layout, monkeypatch):
    built: list[Scene] = []
    original_init = Scene.__init__

    def recording_init(self, *args, **kwargs):
        original_init(self, *args, **kwargs)
        built.append(self)

    monkeypatch.setattr(Scene, "__init__", recording_init)
    simulate(layered_layout, [(-1.5, -1.5), (-0.5, -1.5)])
    assert len(built) == 1 and built[0].closed


# A U-shaped shelf opening to the west: the notch (x in 1..3, y in 1..3) is free space inside the convex hull.
U_SHAPE = Polygon([(0, 0), (4, 0), (4, 4), (0, 4), (0, 3), (3, 3), (3, 1), (0, 1)])
# A ring-shaped wall with a 4 m x 4 m hole in the middle.
RING = box(-3, -3, 3, 3).difference(box(-2, -2, 2, 2))


@pytest.mark.parametrize("representation", REPRESENTATIONS)
def test_robot_drives_into_the_notch_of_a_concave_polygon_without_contact(representation):
    layout = Layout.from_polygons({"SHELVES": U_SHAPE})
    with Scene(layout, representation=representation) as scene:
        result = simulate(layout, [(-1.5, 2.0), (2.2, 2.0)], scene=scene, bounds_margin_m=2.0)  # starts 1.5 m west
    assert result.reached and result.collisions == ()
    assert 0 < result.min_clearance_m < 0.8  # it really was inside the notch, close to the walls


@pytest.mark.parametrize("representation", REPRESENTATIONS)
def test_driving_into_an_arm_of_the_concave_polygon_is_a_contact(representation):
    layout = Layout.from_polygons({"SHELVES": U_SHAPE})
    result = simulate(layout, [(2.0, -1.0), (2.0, 2.0)], representation=representation, stuck_after_s=3)
    assert not result.reached
    assert {c.layer for c in result.collisions} == {"SHELVES"}
    first = result.collisions[0]
    assert first.y == pytest.approx(0.0, abs=0.05) and 1.6 < first.x < 2.4  # on the arm's south face


@pytest.mark.parametrize("representation", REPRESENTATIONS)
def test_the_hole_of_a_ring_is_free_and_its_inner_face_is_solid(representation):
    layout = Layout.from_polygons({"WALLS": RING})
    with Scene(layout, representation=representation) as scene:
        # start in the hole: free (a filled hole would be in contact at once), then drive east into the inner face
        result = simulate(layout, [(0.0, 0.0), (2.5, 0.0)], scene=scene, stuck_after_s=3)
    assert not result.reached and result.reason == "stuck"
    assert len(result.collisions) >= 1 and result.collisions[0].t > 1.0
    assert result.collisions[0].layer == "WALLS"
    assert result.collisions[0].x == pytest.approx(2.0, abs=0.05)  # the inner face of the ring
    assert result.trajectory[-1, 1] == pytest.approx(2.0 - RobotSpec().length_m / 2, abs=0.06)
