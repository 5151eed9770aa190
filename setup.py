"""The wheel build compiles the route planner's numba kernels into the wheel (everything else is in pyproject.toml).

``pip install .`` builds a wheel in an isolated environment (``[build-system] requires``: numba, numpy, scipy and
shapely, the libraries the kernels' warm-up imports) and installs it. After the ordinary ``build_py`` this runs
``python -m firetwin.warmup --prebuild`` on the built tree: the kernels of a default run are compiled into numba's
cache beside their source (``planner/__pycache__/*.nbi``, ``*.nbc``, about 3 MB) and so become part of the wheel.
numba (0.59 and later) keys that cache on the source's content hash, the numba and Python versions and the CPU, and
checks all of them when it loads: the first ``firetwin run`` after the install loads the kernels (measured with
``benchmarks/bench_first_run.py --install``). Where anything differs (a wheel built on another CPU, an install that
resolved another numba, a read-only install folder) numba ignores the shipped cache and the first run compiles, as
without it: never wrong code.

``FIRETWIN_PREBUILD=0`` builds the wheel without the compiled kernels (e.g. a wheel meant for other machines); a
failed compile only warns, the wheel is then the same as with ``FIRETWIN_PREBUILD=0``. Editable installs
(``pip install -e .``) compile on the first run into the source tree's ``__pycache__``, as before.
"""
from __future__ import annotations

import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithKernels(build_py):  # type: ignore[misc]
    """``build_py``, then the default run's numba kernels compiled into the built tree's ``__pycache__``."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        self._clear_kernels()  # a build folder left by an earlier build (pip builds in ./build) holds its kernels
        if os.environ.get("FIRETWIN_PREBUILD", "1") == "0":
            return
        env = {key: value for key, value in os.environ.items() if key not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
        # the built tree first; pip's isolated build environment (on PYTHONPATH) provides the libraries
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [os.path.abspath(self.build_lib), env.get("PYTHONPATH")]))
        print("firetwin: compiling the route planner's kernels into the wheel (FIRETWIN_PREBUILD=0 skips this)",
              file=sys.stderr, flush=True)
        done = subprocess.run([sys.executable, "-m", "firetwin.warmup", "--prebuild"], cwd=self.build_lib, env=env,
                              check=False)
        lock = os.path.join(self.build_lib, "planner", "__pycache__", "firetwin-warm.lock")
        if os.path.exists(lock):  # the warm-up's compile lock: not part of the wheel
            os.remove(lock)
        if done.returncode != 0:
            self._clear_kernels()
            print("firetwin: WARNING: the kernels were not compiled into the wheel (exit "
                  f"{done.returncode}); the first run after the install compiles them instead", file=sys.stderr,
                  flush=True)

    def _clear_kernels(self) -> None:
        """Remove numba's cache files and the warm-up's stamps from the built tree."""
        for folder, _dirs, files in os.walk(self.build_lib):
            if os.path.basename(folder) == "__pycache__":
                for name in files:
                    if name.endswith((".nbi", ".nbc")) or name.startswith("firetwin-warm"):
                        os.remove(os.path.join(folder, name))


setup(cmdclass={"build_py": BuildPyWithKernels})
