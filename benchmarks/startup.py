"""Start-up: the wall time of whole ``swarmpath`` commands in fresh processes.

    python benchmarks/startup.py [--runs 15] [--algorithm ipsoboa] [--scenario static-3]

Each round runs every entry once as a new process, in a shuffled order (seeded), so
machine noise hits every entry alike; the table gives the median, min and max over the
rounds and each median's ratio to ``python -c "import numpy"`` measured in the same run
(the floor any numpy program pays). Entries:

* ``python -c pass`` and ``python -c "import numpy"``;
* importing what any matplotlib figure needs (``matplotlib.figure``, which loads the 3D
  toolkit too, and the Agg canvas): the floor under ``plan`` with its figure;
* ``swarmpath --help``;
* ``swarmpath plan SCENARIO --algorithm A --no-figure`` (plan.json only) and the same with
  the figure (plan.png too); outputs go to a temporary folder. The optimizer's own time
  (what the plan's summary reports as ``optimizer ... s``) is given apart.

``--baseline NAME=SRC`` adds the ``swarmpath`` commands once more with ``PYTHONPATH=SRC``
(the ``src`` folder of another checkout, e.g. of main), interleaved with the others, so
before and after are measured side by side in one run; its rows are marked ``[NAME]``.

The ``swarmpath`` script beside this Python is used (``python -m swarmpath.cli``
when there is none), so the numbers are what a user of that environment waits for. The
commands run with Python's bytecode cache on, as by default (``PYTHONDONTWRITEBYTECODE``
is removed from their environment): one untimed run of each writes the cache first.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, stats_ms, table  # noqa: E402

# "optimizer 0.019 s" in the plan summary (older summaries: "seconds 0.019")
OPTIMIZER_TIME = re.compile(r"(?:optimizer|seconds) +([0-9.]+)")


def swarmpath_command() -> list[str]:
    script = Path(sys.executable).with_name("swarmpath")
    return [str(script)] if script.exists() else [sys.executable, "-m", "swarmpath.cli"]


def entries(algorithm: str, scenario: str, out: Path, baseline: "tuple[str, str] | None"):
    """``{label: (command, extra environment)}``."""
    sp = swarmpath_command()
    plan = [*sp, "plan", scenario, "--algorithm", algorithm, "--seed", "0"]
    commands = {
        "swarmpath --help": [*sp, "--help"],
        f"swarmpath plan {scenario} --algorithm {algorithm} --no-figure": [*plan, "--no-figure", "--out"],
        f"swarmpath plan {scenario} --algorithm {algorithm} (with plan.png)": [*plan, "--out"],
    }
    todo = {
        "python -c pass": ([sys.executable, "-c", "pass"], {}),
        'python -c "import numpy"': ([sys.executable, "-c", "import numpy"], {}),
        'python -c "import matplotlib.figure, ...backend_agg"': (
            [sys.executable, "-c", "import matplotlib.figure, matplotlib.backends.backend_agg"], {}),
    }
    versions = [("", {})] + ([(f" [{baseline[0]}]", {"PYTHONPATH": baseline[1]})] if baseline else [])
    for i, (tag, env) in enumerate(versions):
        for j, (label, cmd) in enumerate(commands.items()):
            if cmd[-1] == "--out":
                cmd = [*cmd, str(out / f"{i}-{j}")]
            todo[label + tag] = (cmd, env)
    return todo


ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run_once(cmd: list[str], env: dict) -> tuple[float, "float | None"]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**ENV, **env})
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 3):  # 3: planned, but the path is infeasible
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    m = OPTIMIZER_TIME.search(proc.stdout)
    return wall, (float(m.group(1)) if m else None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15, help="rounds (fresh processes per entry)")
    ap.add_argument("--algorithm", default="ipsoboa", help="the plan's --algorithm (default: %(default)s)")
    ap.add_argument("--scenario", default="static-3")
    ap.add_argument("--baseline", metavar="NAME=SRC",
                    help="also time the swarmpath commands with PYTHONPATH=SRC, labelled [NAME]")
    args = ap.parse_args()
    baseline = None
    if args.baseline:
        name, sep, src = args.baseline.partition("=")
        if not sep or not Path(src, "swarmpath", "__init__.py").is_file():
            ap.error(f"--baseline {args.baseline}: expected NAME=SRC, SRC a folder holding swarmpath/")
        baseline = (name, str(Path(src).resolve()))
    out = Path(tempfile.mkdtemp(prefix="swarmpath-startup-"))
    try:
        todo = entries(args.algorithm, args.scenario, out, baseline)
        for cmd, env in todo.values():  # once untimed: bytecode (and matplotlib's font cache) written
            run_once(cmd, env)
        load_before = os.getloadavg()
        walls = {label: [] for label in todo}
        optimizer = {label: [] for label in todo}
        order = list(todo)
        shuffle = random.Random(0)
        for _ in range(args.runs):
            shuffle.shuffle(order)
            for label in order:
                wall, opt = run_once(*todo[label])
                walls[label].append(wall)
                if opt is not None:
                    optimizer[label].append(opt)
        load_after = os.getloadavg()
    finally:
        shutil.rmtree(out, ignore_errors=True)

    numpy_median = statistics.median(walls['python -c "import numpy"'])
    rows = []
    for label, ts in walls.items():
        med, lo, hi = stats_ms(ts)
        opt = f"{1e3 * statistics.median(optimizer[label]):.0f}" if optimizer[label] else "-"
        rows.append([label, f"{med:.0f}", f"{lo:.0f}-{hi:.0f}", f"{statistics.median(ts) / numpy_median:.2f}", opt])
    print(f"# {machine()}")
    print(f"# {args.runs} rounds, load average {load_before[0]:.2f} before, {load_after[0]:.2f} after; "
          f"swarmpath run as {'its script' if len(swarmpath_command()) == 1 else 'python -m swarmpath.cli'}")
    print()
    print(table(["command (fresh process)", "median (ms)", "min-max (ms)", "x import numpy", "optimizer (ms)"], rows))


if __name__ == "__main__":
    main()
