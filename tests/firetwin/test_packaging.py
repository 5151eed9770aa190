"""The installed distribution carries its package data: report templates, the robot URDF, the reference drawing."""
from __future__ import annotations

import importlib.metadata
import importlib.resources
import json

import pytest

NEEDED = ("reports/templates/report.html.j2", "reports/templates/report.css", "twin/assets/robot.urdf",
          "warehouse_cad/warehouse.dxf", "warehouse_cad/warehouse.png")


def test_package_data_is_reachable_through_importlib_resources():
    for item in NEEDED:
        package, _, rest = item.partition("/")
        assert importlib.resources.files(package).joinpath(rest).is_file(), item


def test_installed_wheel_lists_the_package_data():
    import sysconfig

    # look in site-packages only: the source tree's own firetwin.egg-info (a build by-product) is on sys.path too
    site = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    found = [d for d in importlib.metadata.distributions(path=site) if d.metadata["Name"] == "firetwin"]
    if not found:
        pytest.skip("firetwin is not installed in this environment's site-packages")
    dist = found[0]
    direct = dist.read_text("direct_url.json")
    if direct and json.loads(direct).get("dir_info", {}).get("editable"):
        pytest.skip("editable install: package data is read from the source tree")
    files = {str(f) for f in dist.files or ()}
    for item in NEEDED:
        assert item in files, item
    assert importlib.metadata.entry_points(group="console_scripts", name="firetwin")
