"""The contract every optimizer shares: settings, validation, evaluation, result.

An optimizer minimises a vectorised cost ``(P, d) -> (P,)`` over box bounds
``lb <= x <= ub``. Subclasses implement ``_run`` (the algorithm's loop over
iterations) and keep each update equation in a pure function of arrays, with
every random array passed in, so one step can be checked by hand.

Shared rules (docs/model.md §3.1):

* randomness comes only from the ``numpy.random.Generator`` given to
  ``minimize``; one seed gives one result, bit for bit;
* updates are synchronous: the whole population moves from iteration t's
  positions;
* positions are clipped to ``[lb, ub]`` after every move;
* the user's costs are sanitised (:func:`sanitize_costs`), so infinity and NaN
  never enter the arithmetic (the fragrance ``c * |I|**a`` would turn them into
  inf/NaN positions);
* an evaluation budget (``evaluations``) is never overrun: the :class:`Evaluator`
  counts every row and refuses rows beyond the budget, and each loop evaluates in
  its last iteration only the individuals the budget still covers (the first ones,
  in population order; the others keep their position and cost). Without one a run
  spends its fixed ``initial + per_iteration x iterations`` (docs/algorithms.md).
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, ClassVar, Mapping

import numpy as np

CostFunction = Callable[[np.ndarray], np.ndarray]
"""A cost over a whole population: ``(P, d) -> (P,)``."""

BIG_COST = 1e30
"""What NaN and +inf costs become (and the clamp for any |cost| above it)."""


@dataclass(frozen=True)
class OptimizeResult:
    """What one ``minimize`` call found.

    Attributes:
        algorithm: registry name, e.g. ``"ipsoboa"``.
        x: ``(d,)`` best position found.
        cost: its (sanitised) cost.
        curve: best-so-far cost, entry 0 after initialisation and one entry per
            iteration run: ``(iterations + 1,)``, shorter only where a budget ended
            the run early (SPSO's redraws of its initial population).
        evaluations: number of cost evaluations (rows evaluated), never above the
            budget.
        seconds: wall time of ``minimize``.
        params: every setting used: population, iterations and all algorithm
            parameters (JSON-serialisable).
    """

    algorithm: str
    x: np.ndarray
    cost: float
    curve: np.ndarray
    evaluations: int
    seconds: float
    params: dict


@dataclass(frozen=True)
class Param:
    """One algorithm setting: its default and the interval it must lie in."""

    default: float
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    doc: str = ""

    @property
    def interval(self) -> str:
        """The allowed range in interval notation, e.g. ``(0, 4]``."""
        lo = "(" if self.low_open or math.isinf(self.low) else "["
        hi = ")" if self.high_open or math.isinf(self.high) else "]"
        return f"{lo}{_fmt(self.low)}, {_fmt(self.high)}{hi}"

    def validate(self, owner: str, key: str, value) -> float:
        """Return ``value`` as a float, or raise ValueError naming ``key``."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{owner}: parameter {key!r} must be a real number, got {value!r}")
        v = float(value)
        ok = math.isfinite(v) and (
            (v > self.low if self.low_open else v >= self.low)
            and (v < self.high if self.high_open else v <= self.high)
        )
        if not ok:
            raise ValueError(
                f"{owner}: parameter {key!r} must be in {self.interval}, got {value!r}"
            )
        return v


def _fmt(v: float) -> str:
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:g}"


def _check_count(owner: str, key: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{owner}: {key!r} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{owner}: {key!r} must be >= {minimum}, got {value!r}")
    return int(value)


def sanitize_costs(f: np.ndarray) -> np.ndarray:
    """NaN -> ``BIG_COST``; values clamped to ``[-BIG_COST, BIG_COST]`` (so +-inf too).

    A finite cost keeps the fragrance ``c * |I|**a`` and every position finite.
    """
    return np.where(np.isnan(f), BIG_COST, np.clip(f, -BIG_COST, BIG_COST))


class BudgetError(RuntimeError):
    """An optimizer asked for more cost evaluations than its budget (a bug in its loop)."""


class Evaluator:
    """Calls the user's cost on a population, counts the rows, sanitises the values.

    ``budget``: the most rows it evaluates (None: no limit); :meth:`allowance` says how
    many of the next ``n`` rows still fit, and a call beyond the budget raises
    :class:`BudgetError` instead of evaluating.
    """

    __slots__ = ("cost", "count", "budget")

    def __init__(self, cost: CostFunction, budget: "int | None" = None) -> None:
        self.cost = cost
        self.count = 0
        self.budget = budget

    def allowance(self, n: int) -> int:
        """How many of ``n`` rows may still be evaluated: ``n``, or what the budget leaves (>= 0)."""
        if self.budget is None:
            return n
        return max(0, min(n, self.budget - self.count))

    def __call__(self, X: np.ndarray) -> np.ndarray:
        if self.budget is not None and self.count + X.shape[0] > self.budget:
            raise BudgetError(f"{X.shape[0]} more cost evaluations would overrun the budget of {self.budget} "
                              f"({self.count} spent)")
        # A copy: the cost may hand back a buffer it reuses on the next call.
        f = np.array(self.cost(X), dtype=float)
        if f.shape != (X.shape[0],):
            raise ValueError(
                f"the cost function must return shape ({X.shape[0]},) for a population of "
                f"shape {X.shape}, got {f.shape}"
            )
        self.count += X.shape[0]
        if not np.abs(f).max() <= BIG_COST:  # False for NaN as well
            f = sanitize_costs(f)
        return f


def as_bounds(lb, ub) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast ``lb``, ``ub`` to two fresh float arrays of shape ``(d,)``."""
    try:
        lo, hi = np.broadcast_arrays(np.asarray(lb, dtype=float), np.asarray(ub, dtype=float))
    except ValueError:
        raise ValueError(
            f"bounds lb {np.shape(lb)} and ub {np.shape(ub)} do not broadcast to one shape"
        ) from None
    lo = np.atleast_1d(lo).astype(float)
    hi = np.atleast_1d(hi).astype(float)
    if lo.ndim != 1:
        raise ValueError(f"bounds must be scalars or 1-D arrays, got shape {lo.shape}")
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError("bounds must be finite")
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"lower bound exceeds upper bound at index {i}: {lo[i]} > {hi[i]}")
    return lo, hi


def clip_to_bounds(X: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """Clip ``X`` to ``[lb, ub]`` in place and return it (X must be a fresh array)."""
    np.maximum(X, lb, out=X)
    np.minimum(X, ub, out=X)
    return X


def uniform_population(
    rng: np.random.Generator, n: int, lb: np.ndarray, ub: np.ndarray
) -> np.ndarray:
    """``n`` positions drawn uniformly in the box."""
    return clip_to_bounds(lb + rng.random((n, lb.size)) * (ub - lb), lb, ub)


def random_partners(u: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random indices ``j != k`` in ``range(n)``, one pair per column of ``u``.

    ``u`` has shape ``(2, m)`` with entries in [0, 1). ``j = floor(u[0] n)`` is
    uniform over ``range(n)``; ``k`` takes one of the other ``n - 1`` indices
    uniformly (``floor(u[1] (n - 1))``, stepping over j): the vectorised form of
    the first two entries of MATLAB's ``randperm(n)``. Built from floats, as
    ``Generator.integers`` costs more than the rest of a BOA step here.
    """
    j = (u[0] * n).astype(np.intp)
    k = (u[1] * (n - 1)).astype(np.intp)
    # u within an ulp of 1 can round u * n up to n itself.
    np.minimum(j, n - 1, out=j)
    np.minimum(k, n - 2, out=k)
    k += k >= j
    return j, k


def evaluate_covered(evaluate, S: np.ndarray, X: np.ndarray, I: np.ndarray, n: int,
                     V_new: "np.ndarray | None" = None, V: "np.ndarray | None" = None) -> np.ndarray:
    """The costs of the moved population ``S`` when the budget covers only its first ``n``
    individuals (a budget's last iteration): the others are put back where they were (``X``,
    and their velocity ``V`` into ``V_new``, in place) and keep their cost ``I``, unevaluated.
    With ``n == len(S)`` it is ``evaluate(S)``."""
    if n == S.shape[0]:
        return evaluate(S)
    S[n:] = X[n:]
    if V_new is not None:
        V_new[n:] = V[n:]
    return np.concatenate((evaluate(S[:n]), I[n:]))


def update_personal_best(
    X: np.ndarray, F: np.ndarray, pbest: np.ndarray, pcost: np.ndarray
) -> None:
    """Where ``F < pcost`` (strict improvement), copy the rows of X and F in place."""
    improved = F < pcost
    np.copyto(pbest, X, where=improved[:, None])
    np.copyto(pcost, F, where=improved)


def update_global_best(pbest: np.ndarray, pcost: np.ndarray, g: np.ndarray, gcost: float):
    """The best personal best if it strictly improves on ``(g, gcost)``; else ``(g, gcost)``."""
    i = int(pcost.argmin())
    if pcost[i] < gcost:
        return pbest[i].copy(), pcost[i]
    return g, gcost


class Optimizer:
    """Base class: validated settings plus the ``minimize`` driver.

    Subclasses set ``name`` (the registry key), ``parameters`` (name -> Param)
    and implement ``_run(evaluate, lb, ub, rng) -> (x, cost, curve)``; a loop asks
    ``evaluate.allowance(N)`` before each population it evaluates (see the module's
    budget rule).

    ``evaluations``: a budget of cost evaluations, or None. With a budget and no
    ``iterations``, the iterations are as many as the budget pays for, the last one
    partial: ``T = ceil((E - initial) / per_iteration)`` (at least 1), so the schedules
    that depend on t / T end where they would in a run of T iterations. With both, the
    run stops after T iterations or when the budget is spent, whichever comes first.
    A budget below the initial population's evaluations is an error.
    """

    name: ClassVar[str] = ""
    parameters: ClassVar[Mapping[str, Param]] = {}
    default_encoding: ClassVar[str] = "cartesian"  # what planner.plan runs it on unless told
    default_population: ClassVar[int] = 30
    default_iterations: ClassVar[int] = 200
    _initial: "np.ndarray | None" = None  # the warm-start rows of the running minimize call

    def __init__(self, population: "int | None" = None, iterations: "int | None" = None,
                 evaluations: "int | None" = None, **params) -> None:
        owner = type(self).__name__
        population = self.default_population if population is None else population
        self.population = _check_count(owner, "population", population, 2)
        self.evaluations = None if evaluations is None else _check_count(owner, "evaluations", evaluations, 1)
        if self.evaluations is not None:
            first = self.initial_evaluations(self.population)
            if self.evaluations < first:
                raise ValueError(
                    f"{owner}: evaluations {self.evaluations} do not cover the initial population's {first} "
                    f"evaluations (population {self.population}); give more evaluations or a smaller population")
            if iterations is None:
                per = self.iteration_evaluations(self.population)
                iterations = max(1, -(-(self.evaluations - first) // per))
        self.iterations = _check_count(owner, "iterations", self.default_iterations if iterations is None
                                       else iterations, 1)
        unknown = [k for k in params if k not in self.parameters]
        if unknown:
            valid = ", ".join(["population", "iterations", *self.parameters])
            raise TypeError(
                f"{owner}() got an unexpected keyword argument {unknown[0]!r}; valid: {valid}"
            )
        values = {
            key: spec.validate(owner, key, params.get(key, spec.default))
            for key, spec in self.parameters.items()
        }
        self._check_params(values)
        self.params: Mapping[str, float] = MappingProxyType(values)

    def _check_params(self, values: dict[str, float]) -> None:
        """Constraints between parameters (e.g. w_min <= w_max); raise ValueError."""

    def _require_order(self, values: dict[str, float], low: str, high: str) -> None:
        if values[low] > values[high]:
            raise ValueError(
                f"{type(self).__name__}: parameter {low!r} ({values[low]:g}) must not exceed "
                f"{high!r} ({values[high]:g})"
            )

    def initial_evaluations(self, population: int) -> int:
        """Cost evaluations of the initial population (before the first iteration)."""
        return population

    def iteration_evaluations(self, population: int) -> int:
        """Cost evaluations of one whole iteration."""
        return population

    @property
    def budget(self) -> int:
        """The most cost evaluations a run spends: ``evaluations``, or without it
        ``initial + per_iteration x iterations``."""
        if self.evaluations is not None:
            return self.evaluations
        N = self.population
        return self.initial_evaluations(N) + self.iteration_evaluations(N) * self.iterations

    @property
    def settings(self) -> dict:
        """Every setting, JSON-serialisable: population, iterations, parameters, and the
        evaluation budget when one was given."""
        budget = {} if self.evaluations is None else {"evaluations": self.evaluations}
        return {"population": self.population, "iterations": self.iterations, **budget, **self.params}

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v!r}" for k, v in self.settings.items())
        return f"{type(self).__name__}({body})"

    def minimize(self, cost: CostFunction, lb, ub, rng: np.random.Generator,
                 initial: "np.ndarray | None" = None, spent: int = 0) -> OptimizeResult:
        """Minimise ``cost`` over the box ``[lb, ub]``.

        Args:
            cost: vectorised cost ``(P, d) -> (P,)``; it must not modify its
                argument. NaN and +inf are read as ``BIG_COST``.
            lb, ub: bounds, arrays ``(d,)`` or anything that broadcasts to them.
            rng: the only source of randomness.
            initial: optional ``(s, d)`` positions (a warm start, e.g. route seeds),
                clipped to the box, that replace the first ``s`` rows of the initial
                population (of the 2N candidates for IPSOBOA) before it is evaluated;
                the random draws are the same as without them.
            spent: cost evaluations of this run already spent outside the
                optimizer (scoring the warm start's route seeds): with an
                ``evaluations`` budget, the optimizer has what they leave.
        """
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"rng must be a numpy.random.Generator (numpy.random.default_rng(seed)), "
                f"got {type(rng).__name__}"
            )
        if not callable(cost):
            raise TypeError("cost must be callable: (P, d) array -> (P,) array")
        lb, ub = as_bounds(lb, ub)
        if initial is not None:
            initial = np.atleast_2d(np.asarray(initial, dtype=float))
            if initial.ndim != 2 or initial.shape[1] != lb.size:
                raise ValueError(f"initial must have shape (s, {lb.size}), got {initial.shape}")
            if not np.isfinite(initial).all():
                raise ValueError("initial positions must be finite")
            initial = clip_to_bounds(initial.copy(), lb, ub)
        budget = self._run_budget()
        if self.evaluations is not None and spent:  # an explicit budget covers the seeds too
            first = self.initial_evaluations(self.population)
            if budget - spent < first:
                raise ValueError(f"{type(self).__name__}: {spent} of the {budget} evaluations were spent before "
                                 f"the run (the warm start's seeds); its initial population needs {first}")
            budget -= spent
        evaluate = Evaluator(cost, budget)
        start = time.perf_counter()
        self._initial = initial
        try:
            x, fx, curve = self._run(evaluate, lb, ub, rng)
        finally:
            self._initial = None
        seconds = time.perf_counter() - start
        return OptimizeResult(
            algorithm=self.name,
            x=x,
            cost=float(fx),
            curve=curve,
            evaluations=evaluate.count,
            seconds=seconds,
            params=self.settings,
        )

    def _run_budget(self) -> "int | None":
        """The Evaluator's budget: ``evaluations`` when given (None: the loops' own count)."""
        return self.evaluations

    def seeded(self, X: np.ndarray) -> np.ndarray:
        """The initial population ``X`` with its first rows replaced by the warm start."""
        if self._initial is None or not len(self._initial):
            return X
        s = min(self._initial.shape[0], X.shape[0])
        X = X.copy()
        X[:s] = self._initial[:s]
        return X

    def _run(self, evaluate: Evaluator, lb: np.ndarray, ub: np.ndarray, rng: np.random.Generator):
        raise NotImplementedError
