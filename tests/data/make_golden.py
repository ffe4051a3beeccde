"""Write tests/data/golden_paper_runs.json: seeded runs of the six paper optimizers.

    python tests/data/make_golden.py > tests/data/golden_paper_runs.json

The file was made with swarmpath 0.1.0 (commit 216b37c, before the `auto` planner, the
encodings and the warm start existed), once with the compiled cost and once with
``SWARMPATH_COST_BACKEND=numpy``; tests/test_golden.py checks that today's code gives the
same runs bit for bit (cost and every waypoint, as float hex), so stored campaign rows stay
reproducible.
"""

import json
import os
import subprocess
import sys

SCENARIOS = ("static-1", "static-3")
ALGORITHMS = ("pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa")
SEEDS = (0, 1)
SETTINGS = {"population": 30, "iterations": 60, "waypoints": 10}


def runs() -> list[dict]:
    import swarmpath

    out = []
    for scenario in SCENARIOS:
        for algorithm in ALGORITHMS:
            for seed in SEEDS:
                r = swarmpath.plan(scenario, algorithm=algorithm, seed=seed, **SETTINGS)
                out.append({"scenario": scenario, "algorithm": algorithm, "seed": seed, **SETTINGS,
                            "cost": r.cost.total.hex(),
                            "x": [float(v).hex() for v in r.waypoints[1:-1].reshape(-1)]})
    return out


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--runs":
        json.dump(runs(), sys.stdout)
        sys.exit(0)
    data = {}
    for backend in ("compiled", "numpy"):
        env = dict(os.environ, SWARMPATH_COST_BACKEND="numpy" if backend == "numpy" else "auto")
        text = subprocess.run([sys.executable, __file__, "--runs"], env=env, check=True,
                              capture_output=True, text=True).stdout
        data[backend] = json.loads(text)
    json.dump({"made_with": "swarmpath 0.1.0 (commit 216b37c)", **data}, sys.stdout, indent=1)
    print()
