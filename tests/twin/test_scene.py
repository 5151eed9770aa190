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


def _mesh_check(geometry, height):  # type: ignore[no-untyped-def]
    import trimesh

    from twin.scene import extrude_layer

    mesh = extrude_layer(geometry, height)
    solid = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    return mesh, solid


@pytest.mark.parametrize("geometry", [
    box(0, 0, 2, 1),
    # collinear ring vertices (earcut leaves them out of the caps) and a hole
    Polygon([(0, 0), (1, 0), (2, 0), (3, 0), (3, 3), (0, 3), (0, 3), (0, 0)],
            [[(1, 1), (2, 1), (2, 2), (1.5, 2), (1, 2)]]),
    # a concave outline and, beside it, a second polygon of the layer
    Polygon([(0, 0), (4, 0), (4, 4), (3, 4), (3, 1), (1, 1), (1, 4), (0, 4)]).union(box(6, 6, 7, 9)),
])
def test_extruded_layer_is_a_closed_solid_of_the_polygons_area_times_the_height(geometry):  # type: ignore[no-untyped-def]
    """The twin's layer mesh (no trimesh in the twin's import) is watertight, wound outwards, and holds exactly the
    layer's area times its height, as trimesh's own extrusion of the same polygons does."""
    import trimesh

    mesh, solid = _mesh_check(geometry, 2.5)
    assert solid.is_watertight and solid.is_winding_consistent and solid.is_volume
    assert solid.volume == pytest.approx(geometry.area * 2.5, rel=1e-12)
    assert mesh.vertices[:, 2].min() == 0.0 and mesh.vertices[:, 2].max() == 2.5
    parts = getattr(geometry, "geoms", [geometry])
    reference = trimesh.util.concatenate([trimesh.creation.extrude_polygon(g, 2.5) for g in parts])
    assert solid.volume == pytest.approx(reference.volume, rel=1e-12)
    assert solid.bounds.ravel().tolist() == pytest.approx(reference.bounds.ravel().tolist())


def test_the_twin_builds_its_scene_without_importing_trimesh() -> None:
    """trimesh (0.6-0.9 s of import) is left to ``export``: a process that builds and drives the twin never loads it."""
    import subprocess
    import sys

    code = ("import sys; from shapely.geometry import box; from cad_import.layout import Layout; from twin import Scene\n"
            "with Scene(Layout.from_polygons({'SHELVES': box(1, 1, 2, 2)})) as s: pass\n"
            "print('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_an_invalid_polygon_is_a_clear_error_not_a_wrong_mesh() -> None:
    """A self-crossing outline (a bow tie: a Layout built without repair) cannot be triangulated: a one-line
    ConfigError naming where it is, not a GEOS traceback and not a mesh of the wrong solid."""
    from twin.scene import extrude_layer

    bow_tie = Polygon([(0, 0), (3, 3), (3, 0), (0, 2)])
    assert not bow_tie.is_valid
    with pytest.raises(ConfigError, match=r"obstacle polygon at \(0\.000, 0\.000\) m is not valid geometry"):
        extrude_layer(bow_tie, 2.0)
