"""``plan``: the one call most users need (scenario + algorithm + seed -> PlanResult)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swarmpath import __version__
from swarmpath.errors import UserError
from swarmpath.cost import CostBreakdown, PathCost
from swarmpath.optimizers import get_optimizer
from swarmpath.scenario import Scenario, load_scenario, parse_scenario

__all__ = ["PlanResult", "plan", "load_plan", "PlanFormatError"]

PLAN_FORMAT = "swarmpath.plan/1"


class PlanFormatError(UserError, ValueError):
    """A JSON file is not a swarmpath plan; the message names the file and field."""


@dataclass(frozen=True)
class PlanResult:
    """A planned path and everything needed to reproduce and judge it (SPEC 5)."""

    scenario: Scenario
    algorithm: str
    params: dict
    seed: int
    waypoints: np.ndarray  # (M, 3), start and goal included
    cost: CostBreakdown
    curve: np.ndarray  # (iterations + 1,) best-so-far cost
    evaluations: int
    seconds: float
    mission: int = 0
    version: str = __version__

    @property
    def feasible(self) -> bool:
        return self.cost.feasible

    @property
    def path_length(self) -> float:
        return self.cost.length

    @property
    def min_clearance(self) -> float:
        return self.cost.min_clearance

    def to_dict(self) -> dict:
        return {
            "format": PLAN_FORMAT,
            "scenario": self.scenario.name,
            "algorithm": self.algorithm,
            "params": self.params,
            "seed": self.seed,
            "mission": self.mission,
            "waypoints": self.waypoints.tolist(),
            "cost": self.cost.as_dict(),
            "path_length": self.path_length,
            "feasible": self.feasible,
            "violation": self.cost.violation,
            "min_clearance": self.min_clearance,
            "curve": self.curve.tolist(),
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "version": self.version,
            "scenario_definition": self.scenario.to_toml(),
        }

    def save(self, path: "str | Path") -> Path:
        """Write the plan JSON atomically."""
        from swarmpath.io import write_json

        return write_json(path, self.to_dict())

    def summary(self) -> str:
        c = self.cost
        return "\n".join(
            [
                f"scenario     {self.scenario.name} (mission {self.mission})",
                f"algorithm    {self.algorithm}  seed {self.seed}  "
                f"population {self.params.get('population')}  iterations {self.params.get('iterations')}  "
                f"waypoints {self.waypoints.shape[0] - 2}",
                f"cost         {c.total:.3f}  (length {c.length:.2f}, threat {c.threat:.3f}, "
                f"altitude {c.altitude:.2f}, smoothness {c.smoothness:.3f})",
                f"path length  {c.length:.2f} m",
                f"feasible     {'yes' if c.feasible else f'no (violation {c.violation:.2f} m)'}  "
                f"min clearance {c.min_clearance:.2f} m",
                f"evaluations  {self.evaluations}  optimizer {self.seconds:.3f} s (start-up not included)",
            ]
        )


def plan(
    scenario: "str | Path | Scenario",
    algorithm: str = "ipsoboa",
    seed: "int | None" = 0,
    population: int = 30,
    iterations: int = 200,
    waypoints: int = 10,
    mission: int = 0,
    **params,
) -> PlanResult:
    """Plan a path for one mission of ``scenario`` with a registered optimizer.

    ``scenario`` is a built-in name, a TOML path or a :class:`Scenario`. ``seed`` seeds a
    ``numpy.random.Generator`` (``None`` draws fresh entropy and records it). Extra keyword
    arguments are the algorithm's parameters (see ``docs/algorithms.md``).
    """
    scenario = load_scenario(scenario)
    optimizer = get_optimizer(algorithm, population=population, iterations=iterations, **params)
    cost = PathCost(scenario, waypoints=waypoints, mission=mission)
    cost.backend  # loads the compiled kernel now, before the optimizer's clock starts
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2**63))
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    result = optimizer.minimize(cost, cost.lb, cost.ub, np.random.default_rng(int(seed)))
    return PlanResult(
        scenario=scenario,
        algorithm=result.algorithm,
        params=dict(result.params, waypoints=int(waypoints)),
        seed=int(seed),
        waypoints=cost.path(result.x),
        cost=cost.breakdown(result.x),
        curve=np.asarray(result.curve, dtype=float),
        evaluations=int(result.evaluations),
        seconds=float(result.seconds),
        mission=mission,
    )


def load_plan(path: "str | Path") -> PlanResult:
    """Read a plan JSON written by :meth:`PlanResult.save` (errors name the file and field)."""
    path = Path(path)

    def fail(field: str, problem: str):
        raise PlanFormatError(f"{path}: {field}: {problem}" if field else f"{path}: {problem}")

    from swarmpath.io import read_json

    data = read_json(path, PlanFormatError)
    if not isinstance(data, dict) or data.get("format") != PLAN_FORMAT:
        fail("format", f"not a swarmpath plan (expected format {PLAN_FORMAT!r})")
    for key in ("scenario_definition", "waypoints", "algorithm", "seed", "cost", "curve"):
        if key not in data:
            fail(key, "missing")
    scenario = parse_scenario(data["scenario_definition"], source=f"{path}: scenario_definition")
    try:
        wp = np.asarray(data["waypoints"], dtype=float)
    except (TypeError, ValueError):
        fail("waypoints", "expected a list of [x, y, z]")
    if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2 or not np.all(np.isfinite(wp)):
        fail("waypoints", "expected a list of at least two finite [x, y, z]")
    mission = int(data.get("mission", 0))
    cost = PathCost(scenario, waypoints=max(1, wp.shape[0] - 2), mission=mission).breakdown_of_path(wp)
    return PlanResult(
        scenario=scenario,
        algorithm=str(data["algorithm"]),
        params=dict(data.get("params", {})),
        seed=int(data["seed"]),
        waypoints=wp,
        cost=cost,
        curve=np.asarray(data["curve"], dtype=float),
        evaluations=int(data.get("evaluations", 0)),
        seconds=float(data.get("seconds", 0.0)),
        mission=mission,
        version=str(data.get("version", "")),
    )
