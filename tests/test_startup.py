"""`swarmpath --help` stays fast: it must not import plotting, Dask, numba or scipy.

Checked by the modules it loads (an import is a yes/no fact), not by timing.
"""

import subprocess
import sys

HEAVY = ("matplotlib", "plotly", "dask", "distributed", "numba", "scipy", "pandas", "importlib.metadata")

PROBE = """
import sys
from swarmpath.cli import main
try:
    main(["--help"])
except SystemExit:
    pass
heavy = %r
print(sorted({m for m in sys.modules for h in heavy if m == h or m.startswith(h + ".")}))
"""


def test_help_imports_nothing_heavy():
    out = subprocess.run(
        [sys.executable, "-c", PROBE % (HEAVY,)], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_version_still_reported():
    from swarmpath import __version__

    out = subprocess.run(
        [sys.executable, "-m", "swarmpath.cli", "--version"], capture_output=True, text=True
    )
    assert out.returncode == 0 and out.stdout.strip() == f"swarmpath {__version__}"
