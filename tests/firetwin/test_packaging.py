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


def test_the_api_functions_named_like_modules_stay_callable_in_any_order():
    """``firetwin.coverage(...)`` and ``firetwin.sweep(...)`` share their names with modules of the package: once a
    call imported the module, the package's attribute was the module and a second call failed ("'module' object
    is not callable"). Both calls, the module's names and ``import ... as`` work in a fresh interpreter."""
    import subprocess
    import sys

    script = """if True:
        import inspect
        import firetwin
        first = firetwin.coverage(probes=["P-017"], sim="none", cell_m=0.3)
        again = firetwin.coverage(probes=["P-017"], sim="none", cell_m=0.3)
        assert first.probes[0].length_m == again.probes[0].length_m
        rows = firetwin.sweep(cells_m=(0.3,), safeties_m=(0.15,), methods="smoothed", probes="P-017").rows
        assert firetwin.sweep(cells_m=(0.3,), safeties_m=(0.15,), methods="smoothed", probes="P-017").rows[0].length_m == rows[0].length_m
        import firetwin.coverage as C
        assert callable(C.coverage) and firetwin.sweep.StartFields.__name__ == "StartFields"
        from firetwin import api
        assert inspect.signature(firetwin.coverage) == inspect.signature(api.coverage)
        print("ok")
    """
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]
