"""``plan``: the one call most users need (scenario + algorithm + seed -> PlanResult)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swarmpath import __version__
from swarmpath.errors import UserError
from swarmpath.io import finite_or_none
from swarmpath.cost import CostBreakdown, PathCost
from swarmpath.auto import DEFAULT_EVALUATIONS, AutoPlanner
from swarmpath.encoding import get_encoding
from swarmpath.optimizers import available, get_optimizer
from swarmpath.optimizers.base import _check_count
from swarmpath.scenario import Scenario, load_scenario, parse_scenario

__all__ = ["PlanResult", "plan", "load_plan", "PlanFormatError", "algorithms", "make_solver", "solve"]

PLAN_FORMAT = "swarmpath.plan/1"


class PlanFormatError(UserError, ValueError):
    """A JSON file is not a swarmpath plan; the message names the file and field."""


@dataclass(frozen=True)
class PlanResult:
    """A planned path and everything needed to reproduce and judge it (docs/model.md §5)."""

    scenario: Scenario
    algorithm: str
    params: dict
    seed: int
    waypoints: np.ndarray  # (M, 3) ENU, start and goal included (over terrain: z above the origin, not the ground)
    cost: CostBreakdown
    curve: np.ndarray  # (iterations + 1,) best-so-far cost
    evaluations: int
    seconds: float
    mission: int = 0
    version: str = __version__
    route_exists: "bool | None" = None  # auto only: False when start or goal is walled in

    @property
    def feasible(self) -> bool:
        """Whether the path can be flown: clear of every obstacle, zone and the ground along
        every leg, in the band, whatever the cost model (docs/model.md §2.6, §6.2)."""
        return self.cost.feasible

    @property
    def model_feasible(self) -> bool:
        """The cost model's own verdict: ``feasible`` under the paper's model; under SPSO's,
        its finite cost (which sees the ground only at the nodes)."""
        return self.cost.feasible if self.cost.model_feasible is None else self.cost.model_feasible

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
            "model_feasible": self.model_feasible,
            "violation": self.cost.violation,
            "min_clearance": finite_or_none(self.min_clearance),  # null: no counted cylinder
            **self._terrain_fields(),
            "curve": self.curve.tolist(),
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "version": self.version,
            **({} if self.route_exists is None else {"route_exists": self.route_exists}),
            "scenario_definition": self.scenario.to_toml(),
        }

    def _terrain_fields(self) -> dict:
        """Over terrain: the altitude reference, the ground under each waypoint and the lowest
        height above it along the path (docs/plan-format.md)."""
        s = self.scenario
        if s.terrain is None:
            return {}
        w = self.waypoints
        return {
            "altitude_reference": s.altitude_reference,
            "ground": s.ground(w[:, 0], w[:, 1]).tolist(),
            "min_ground_clearance": self.cost.min_ground_clearance,
        }

    def save(self, path: "str | Path") -> Path:
        """Write the plan JSON atomically."""
        from swarmpath.io import write_json

        return write_json(path, self.to_dict())

    def _budget(self) -> str:
        if self.algorithm == "auto":
            return f"evaluations {self.params.get('evaluations')}"
        budget = f"  budget {self.params['evaluations']}" if "evaluations" in self.params else ""
        return f"population {self.params.get('population')}  iterations {self.params.get('iterations')}{budget}"

    def summary(self) -> str:
        c = self.cost
        return "\n".join(
            [
                f"scenario     {self.scenario.name} (mission {self.mission})",
                f"algorithm    {self.algorithm}  seed {self.seed}  {self._budget()}  "
                f"waypoints {self.waypoints.shape[0] - 2}"
                + (f"  encoding {self.params['encoding']}" if "encoding" in self.params else "")
                + ("  warm start" if self.params.get("warm_start") else ""),
                f"cost         {c.total:.3f}  (length {c.length:.2f}, threat {c.threat:.3f}, "
                f"altitude {c.altitude:.2f}, smoothness {c.smoothness:.3f})",
                f"path length  {c.length:.2f} m",
                f"feasible     {'yes' if c.feasible else f'no (violation {c.violation:.2f} m)'}  "
                f"min clearance {c.min_clearance:.2f} m"
                + ("" if c.min_ground_clearance is None else
                   f"  lowest above ground {c.min_ground_clearance:.2f} m"),
                *self._model_line(),
                f"evaluations  {self.evaluations}  optimizer {self.seconds:.3f} s (start-up not included)",
            ]
        )

    def _model_line(self) -> list:
        """Under a cost model other than the paper's, its own verdict (docs/model.md §6.2)."""
        model = self.scenario.cost.model
        if model == "paper":
            return []
        return [f"model        {model} cost: {'feasible' if self.model_feasible else 'infeasible'}"
                + ("" if self.model_feasible == self.feasible else
                   " (it sees the ground only at the nodes: a leg between them is not clear)")]


def algorithms() -> list[str]:
    """Every name ``plan`` takes: ``auto`` (the recommended planner), the six optimizers and SPSO."""
    return ["auto", *available()]


def make_solver(algorithm: str, population: "int | None" = None, iterations: "int | None" = None,
                evaluations: "int | None" = None, **params):
    """The planner ``algorithm`` names, validated: an AutoPlanner or a registered optimizer.

    ``evaluations``: the run's budget of cost evaluations, for every algorithm: auto's
    (default 1,000); an optimizer given one stops when it is spent, and without
    ``iterations`` runs as many as it pays for (docs/algorithms.md, "Budgets"). Without it
    the optimizers spend their initial population plus ``population x iterations``
    (HPSOBOA twice that per iteration). ``population`` and ``iterations`` default to the
    algorithm's own (30 x 200 for the paper's six, 500 x 200 for ``spso``).
    """
    if algorithm == "auto":
        _check_count("auto", "population", 30 if population is None else population, 2)  # unused, still checked
        _check_count("auto", "iterations", 200 if iterations is None else iterations, 1)
        return AutoPlanner(DEFAULT_EVALUATIONS if evaluations is None else evaluations, **params)
    if algorithm not in available():
        raise ValueError(f"unknown algorithm {algorithm!r}; choose from {', '.join(algorithms())}")
    counts = {k: v for k, v in (("population", population), ("iterations", iterations),
                                ("evaluations", evaluations)) if v is not None}
    return get_optimizer(algorithm, **counts, **params)


def default_encoding(solver) -> str:
    """The encoding a solver runs on unless told: ``spherical-spso`` for SPSO, else ``cartesian``."""
    return getattr(solver, "default_encoding", "cartesian")


def solve(cost: PathCost, solver, rng: np.random.Generator, encoding: str = "cartesian",
          warm_start: bool = False):
    """Run ``solver`` (from :func:`make_solver`) on ``cost``: (waypoint vector x, result).

    ``encoding``: the decision vector the solver sees (``swarmpath.encoding``); ``warm_start``
    (the six optimizers): the route seeds of ``auto`` (the best candidate of each homotopy
    class) replace the first rows of the initial population.
    """
    enc = get_encoding(encoding, cost)
    if isinstance(solver, AutoPlanner):
        if warm_start:
            raise ValueError("warm_start is for the six optimizers; 'auto' always starts from the route seeds")
        result = solver.run(cost, rng, encoding=enc)
        return result.x, result
    initial, used = None, 0
    if warm_start:
        seeds, used = route_seeds(cost, solver.population)
        initial = enc.encode(seeds)
    result = solver.minimize(enc, enc.lb, enc.ub, rng, initial=initial, spent=used)
    if used:  # scoring the route candidates is part of the run's budget
        result = dataclasses.replace(result, evaluations=result.evaluations + used)
    return enc.decode(result.x[None])[0], result


def route_seeds(cost: PathCost, count: int) -> "tuple[np.ndarray, int]":
    """Up to ``count`` waypoint vectors from the route seeding (the best candidate of each
    homotopy class, best first; docs/model.md §8) and the cost evaluations spent ranking them."""
    from swarmpath.routes import best_of_each_class, scored_candidates, seed_routes

    routes = seed_routes(cost)
    if not routes.paths.shape[0]:
        return np.zeros((0, cost.dimension)), 0
    X, F, _, classes = scored_candidates(cost, routes, cost, budget=10**9)
    return X[best_of_each_class(F, classes)[:count]], X.shape[0]


def plan(
    scenario: "str | Path | Scenario",
    algorithm: str = "auto",
    seed: "int | None" = 0,
    population: "int | None" = None,
    iterations: "int | None" = None,
    waypoints: "int | None" = None,
    mission: int = 0,
    evaluations: "int | None" = None,
    encoding: "str | None" = None,
    warm_start: bool = False,
    **params,
) -> PlanResult:
    """Plan a path for one mission of ``scenario`` (``waypoints`` free waypoints; default 10,
    and for ``auto`` as many as its shortest route needs when that is more).

    ``algorithm``: ``"auto"`` (the default: route seeding + CMA-ES refinement, ``evaluations``
    cost evaluations, docs/model.md §8) or one of the paper's six optimizers (``population``
    x ``iterations``; default 30 x 200, and 500 x 200 for ``spso``). ``evaluations``, for
    every algorithm, is a budget of cost evaluations the run never exceeds (auto's default
    1,000; docs/algorithms.md, "Budgets"). ``scenario`` is a
    built-in name, a TOML path or a :class:`Scenario`. ``seed`` seeds a
    ``numpy.random.Generator`` (``None`` draws fresh entropy and records it). ``encoding``:
    ``cartesian``, ``spherical`` or ``spherical-spso`` (docs/model.md §2.1.2); default
    ``cartesian``, and ``spherical-spso`` for ``spso``. ``warm_start``: seed the optimizer's
    initial population with the route seeds. Extra keyword arguments are the algorithm's
    parameters (docs/algorithms.md).
    """
    scenario = load_scenario(scenario)
    solver = make_solver(algorithm, population, iterations, evaluations, **params)
    if encoding is None:
        encoding = default_encoding(solver)
    cost = PathCost(scenario, waypoints=DEFAULT_WAYPOINTS if waypoints is None else waypoints, mission=mission)
    if waypoints is None and isinstance(solver, AutoPlanner):
        more = auto_waypoints(cost)
        if more != cost.n:
            cost = PathCost(scenario, waypoints=more, mission=mission)
    waypoints = cost.n
    cost.backend  # loads the compiled kernel now, before the optimizer's clock starts
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2**63))
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    x, result = solve(cost, solver, np.random.default_rng(int(seed)), encoding, warm_start)
    settings = dict(result.params, waypoints=int(waypoints))
    if encoding != "cartesian":
        settings["encoding"] = encoding
    if warm_start:
        settings["warm_start"] = True
    return PlanResult(
        scenario=scenario,
        algorithm=result.algorithm,
        params=settings,
        seed=int(seed),
        waypoints=cost.to_enu(cost.path(x)),
        cost=cost.breakdown(x),
        curve=np.asarray(result.curve, dtype=float),
        evaluations=int(result.evaluations),
        seconds=float(result.seconds),
        mission=mission,
        route_exists=getattr(result, "route_exists", None),
    )


DEFAULT_WAYPOINTS = 10
"""The paper's number of free waypoints, and auto's unless its route needs more."""

MAX_AUTO_WAYPOINTS = 200


def auto_waypoints(cost: PathCost) -> int:
    """The free waypoints ``auto`` plans with when none are given: the paper's 10, or when the
    shortest route turns more often than that (a city), as many as it needs plus two
    (docs/model.md §8.1), at most MAX_AUTO_WAYPOINTS."""
    from swarmpath.routes import waypoints_needed

    need = waypoints_needed(cost)
    return cost.n if need <= cost.n else min(need + 2, MAX_AUTO_WAYPOINTS)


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
    path_cost = PathCost(scenario, waypoints=max(1, wp.shape[0] - 2), mission=mission)
    cost = path_cost.breakdown_of_path(path_cost.from_enu(wp))  # waypoints are ENU, z above the origin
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
        route_exists=data.get("route_exists"),
    )
