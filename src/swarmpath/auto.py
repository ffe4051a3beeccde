"""The recommended planner, ``algorithm="auto"``: route seeding, then CMA-ES refinement.

1. :func:`swarmpath.routes.seed_routes` finds the shortest routes of a few distinct homotopy
   classes around the obstacles (no cost evaluation), as candidate paths at a few inflations
   and waypoint placements; all candidates are scored with the full cost in one call.
2. The best candidate of each of the best classes (those within ``seed_slack`` of the best
   seed's cost, at most ``seeds``) is refined with CMA-ES (:func:`swarmpath.refine.cma_refine`;
   ``engine``: swarmpath's own vectorised sep-CMA-ES, :mod:`swarmpath.cmaes`, or the ``cma``
   package), step ``sigma`` (a fraction of the box), the remaining evaluation budget split
   evenly.
3. The result is the best path evaluated: never worse than the best seed.

When no route exists (start or goal walled in by volumes that cannot be flown over or under), the
straight line is refined instead and the result says ``route_exists = False``.

See docs/model.md §8 for the method and docs/quality.md for how close it gets to the best
known paths.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from swarmpath._defaults import AUTO_EVALUATIONS as DEFAULT_EVALUATIONS
from swarmpath.optimizers.base import Evaluator, OptimizeResult, Param, _check_count
from swarmpath.refine import ENGINES

__all__ = ["AutoPlanner", "AutoResult", "DEFAULT_EVALUATIONS"]

FEW_EVALUATIONS = 100  # below this budget the automatic ``classes`` is 1


@dataclass(frozen=True)
class AutoResult(OptimizeResult):
    """An :class:`OptimizeResult` plus what the seeding found."""

    route_exists: bool = True
    seeds: tuple = field(default_factory=tuple)  # (label, cost) of each refined seed


class AutoPlanner:
    """Route seeding + CMA-ES refinement under an evaluation budget.

    Parameters:
        evaluations: total cost evaluations (seed scoring included), >= 1.
        classes = 0: homotopy classes searched for seeds, >= 0; 0 picks by the budget: 1 below
            100 evaluations (the seeding's time is then most of the plan's, and the
            shortest class's candidates fill the budget), 2 from 100 on (measured in
            docs/quality.md: 2 is as good as 4 on the 23 quality scenarios and faster).
        seeds = 2: at most this many seeds are refined, >= 1.
        seed_slack = 0.01: a seed is refined when its cost is within this fraction of the
            best seed's, in [0, inf).
        sigma = 0.001: CMA-ES's initial step, a fraction of each coordinate's range, (0, 1]
            (1 m on a 1 km map: the seeds sit in the basin of a good local optimum, and
            larger steps waste the budget; docs/quality.md measures 0.1 %, 0.3 %, 1 %).
        popsize = 30: CMA-ES's population (0: its default, 4 + 3 ln d = 14 for 10 waypoints),
            >= 0.
        diagonal = 1: CMA-ES with a diagonal covariance matrix (sep-CMA-ES, R. Ros and N.
            Hansen, PPSN 2008; ``cma``'s ``CMA_diagonal``), 0: the full matrix. Measured in
            docs/quality.md: as good here and faster (no eigendecomposition).
        engine = "own": the CMA-ES that runs the refinement: ``"own"``, swarmpath's vectorised
            numpy CMA-ES (:mod:`swarmpath.cmaes`, tens of microseconds a generation), or
            ``"cma"``, the ``cma`` package (the reference it is tested against; about 1.5 ms
            of Python a generation, and imported only for this engine).
    """

    name = "auto"
    parameters = {
        "classes": Param(0, 0, doc="homotopy classes searched for seeds (0: 1 below 100 evaluations, else 2)"),
        "seeds": Param(2, 1, doc="seeds refined at most"),
        "seed_slack": Param(0.01, 0.0, doc="refine seeds within this fraction of the best seed's cost"),
        "sigma": Param(0.001, 0.0, 1.0, low_open=True, doc="CMA-ES initial step, fraction of the box"),
        "popsize": Param(30, 0, doc="CMA-ES population (0: 4 + 3 ln d)"),
        "diagonal": Param(1, 0, 1, doc="1: diagonal covariance (sep-CMA-ES), 0: full"),
    }
    _integers = ("classes", "seeds", "popsize", "diagonal")
    engines = ENGINES  # the values of the one text parameter, ``engine`` (default: the first)

    def __init__(self, evaluations: int = DEFAULT_EVALUATIONS, engine: str = ENGINES[0], **params) -> None:
        owner = type(self).__name__
        self.evaluations = _check_count(owner, "evaluations", evaluations, 1)
        unknown = [k for k in params if k not in self.parameters]
        if unknown:
            valid = ", ".join(["evaluations", "engine", *self.parameters])
            raise TypeError(f"{owner}() got an unexpected keyword argument {unknown[0]!r}; valid: {valid}")
        if engine not in self.engines:
            raise ValueError(f"{owner}: parameter 'engine' must be one of {', '.join(map(repr, self.engines))}, "
                             f"got {engine!r}")
        self.engine = engine
        values = {}
        for key, spec in self.parameters.items():
            v = spec.validate(owner, key, params.get(key, spec.default))
            if key in self._integers:
                if v != int(v):
                    raise ValueError(f"{owner}: parameter {key!r} must be an integer, got {params[key]!r}")
                v = int(v)
            values[key] = v
        self.params = values

    @property
    def classes(self) -> int:
        """The homotopy classes searched: ``classes``, or when it is 0, 1 below 100 evaluations
        and 2 from 100 on."""
        if self.params["classes"]:
            return self.params["classes"]
        return 1 if self.evaluations < FEW_EVALUATIONS else 2

    @property
    def settings(self) -> dict:
        return {"evaluations": self.evaluations, **self.params, "engine": self.engine}

    def __repr__(self) -> str:
        return f"AutoPlanner({', '.join(f'{k}={v!r}' for k, v in self.settings.items())})"

    def run(self, path_cost, rng: np.random.Generator, encoding=None) -> AutoResult:
        """Plan for ``path_cost`` (a :class:`~swarmpath.cost.PathCost`).

        ``encoding``: an :class:`~swarmpath.encoding.Encoding` of ``path_cost`` to refine in
        (default: the Cartesian waypoints themselves).
        """
        from swarmpath.encoding import get_encoding
        from swarmpath.refine import cma_refine
        from swarmpath.routes import best_of_each_class, scored_candidates, seed_routes

        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        enc = encoding if encoding is not None else get_encoding("cartesian", path_cost)
        p = self.params
        t0 = time.perf_counter()
        evaluate = Evaluator(enc)
        budget = self.evaluations

        routes = seed_routes(path_cost, classes=self.classes, limit=budget)  # no more than can be scored
        if routes.paths.shape[0]:
            # every candidate at its cruise altitude, then the altitude profiles of the best
            X, F, labels, classes = scored_candidates(path_cost, routes, lambda X: evaluate(enc.encode(X)), budget)
        else:  # no route: start from the straight line
            X = path_cost.encode(_straight_line(path_cost))[None]
            labels, classes = ["straight line"], np.zeros(1, int)
            F = evaluate(enc.encode(X))
        Y = enc.encode(X)
        heads = best_of_each_class(F, classes)  # the best candidate of each class, best first
        best_f = float(F[heads[0]])
        best_y = Y[heads[0]].copy()
        curve = [best_f]
        chosen = [i for i in heads[: p["seeds"]] if F[i] <= best_f + p["seed_slack"] * abs(best_f)]
        remaining = budget - evaluate.count
        refined = []
        for m, i in enumerate(chosen):
            share = remaining // (len(chosen) - m)
            res = cma_refine(evaluate, Y[i], enc.lb, enc.ub, share, rng, sigma=p["sigma"],
                             popsize=p["popsize"] or None, f0=float(F[i]), diagonal=bool(p["diagonal"]),
                             engine=self.engine)
            remaining -= res.evaluations
            refined.append((labels[i], float(F[i]), res.cost))
            curve.extend(np.minimum(res.curve, curve[-1]).tolist())
            if res.cost < best_f:
                best_f, best_y = res.cost, res.x
        seconds = time.perf_counter() - t0
        return AutoResult(
            algorithm=self.name,
            x=enc.decode(best_y[None])[0],
            cost=best_f,
            curve=np.asarray(curve),
            evaluations=evaluate.count,
            seconds=seconds,
            params=self.settings,
            route_exists=routes.route_exists,
            seeds=tuple(refined),
        )


def _straight_line(path_cost) -> np.ndarray:
    """The straight start -> goal path with ``n`` evenly spaced waypoints, clipped to the box."""
    t = np.linspace(0.0, 1.0, path_cost.n + 2)[:, None]
    path = path_cost.start + t * (path_cost.goal - path_cost.start)
    path[1:-1] = np.clip(path[1:-1], path_cost.lb[:3], path_cost.ub[:3])
    return path
