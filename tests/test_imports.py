"""Importing rlsdrive does nothing but define names: no backend chosen, no file read."""

import os
import subprocess
import sys


def _run(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return done.stdout.strip()


def test_importing_everything_chooses_no_matplotlib_backend_and_reads_no_preset() -> None:
    code = (
        "import matplotlib, pkgutil, importlib, rlsdrive\n"
        "for m in pkgutil.walk_packages(rlsdrive.__path__, 'rlsdrive.'):\n"
        "    if not m.name.endswith('__main__'): importlib.import_module(m.name)\n"
        "from rlsdrive.sim import surface_presets as models\n"
        "print(matplotlib.rcParams._get_backend_or_none(), models.surfaces.cache_info().currsize)"
    )
    assert _run(code) == "None 0"
    # Negative control: the probe sees a backend chosen at import, and presets once read.
    code = "import matplotlib; matplotlib.use('Agg'); print(matplotlib.rcParams._get_backend_or_none())"
    assert _run(code) == "Agg"
    assert (
        _run(
            "from rlsdrive.sim import surface_presets as models; "
            "models.surfaces(); print(models.surfaces.cache_info().currsize)"
        )
        == "1"
    )
