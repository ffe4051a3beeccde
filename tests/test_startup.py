"""Start-up stays lean: `swarmpath --help` imports nothing heavy, and `swarmpath plan` only
what planning (and, with the figure, drawing) needs.

Checked by the modules a fresh process loads (an import is a yes/no fact), not by timing;
the times are measured by benchmarks/startup.py (docs/performance.md).
"""

import json
import subprocess
import sys

from swarmpath.cost import kernel_available

HEAVY = ("matplotlib", "plotly", "dask", "distributed", "numba", "scipy", "pandas", "importlib.metadata")
# what a plan without a figure needs none of: plotting, reports, campaigns, flights, the
# exporters, pymap3d (static-3 has no [origin]), the cma package (auto refines with swarmpath.cmaes;
# cma is only the reference engine, engine="cma"), and the geometry libraries of polygon volumes
# and importers (shapely, osmium, pyproj): static-3 has circles only
NOT_FOR_A_PLAN = HEAVY + ("pymap3d", "PIL", "swarmpath.viz", "swarmpath.report", "swarmpath.bench", "swarmpath.dynamic",
                          "swarmpath.export", "cma", "shapely", "osmium", "pyproj")

PROBE = """
import json, sys
from swarmpath.cli import main
try:
    status = main(json.loads(sys.argv[1]))
except SystemExit as exc:
    status = exc.code
print(json.dumps({"status": status, "modules": sorted(sys.modules)}))
"""


def loaded(*argv):
    out = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(list(argv))], capture_output=True, text=True, check=True
    ).stdout
    result = json.loads(out.strip().splitlines()[-1])
    return result["status"], set(result["modules"])


def under(modules, prefixes):
    return sorted(m for m in modules for p in prefixes if m == p or m.startswith(p + "."))


def test_help_imports_nothing_heavy():
    status, modules = loaded("--help")
    assert status == 0
    assert under(modules, HEAVY + ("numpy",)) == []


def test_plan_without_figure_imports_only_what_planning_needs(tmp_path):
    status, modules = loaded("plan", "static-3", "--iterations", "5", "--no-figure", "--out", str(tmp_path))
    assert status == 0 and (tmp_path / "plan.json").exists()
    assert under(modules, NOT_FOR_A_PLAN) == []
    assert "numpy" in modules and "swarmpath.optimizers.ipsoboa" in modules  # it did plan
    assert "swarmpath.cmaes" in modules  # with auto, the default, which refined with its own CMA-ES
    assert ("swarmpath._ckernel" in modules) == kernel_available()  # the compiled kernel when built


def test_plan_figure_uses_matplotlib_without_pyplot(tmp_path):
    status, modules = loaded("plan", "static-3", "--iterations", "5", "--out", str(tmp_path))
    assert status == 0 and (tmp_path / "plan.png").exists()
    assert "matplotlib.figure" in modules and "matplotlib.backends.backend_agg" in modules
    assert under(modules, ("matplotlib.pyplot", "scipy", "plotly", "numba", "importlib.metadata")) == []


def test_version_still_reported():
    from importlib.metadata import version

    from swarmpath import __version__

    out = subprocess.run(
        [sys.executable, "-m", "swarmpath.cli", "--version"], capture_output=True, text=True
    )
    assert out.returncode == 0 and out.stdout.strip() == f"swarmpath {__version__}"
    assert version("swarmpath") == __version__  # the installed metadata reads the same constant
