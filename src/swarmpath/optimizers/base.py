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
  inf/NaN positions).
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
        curve: ``(iterations + 1,)`` best-so-far cost; entry 0 is after
            initialisation.
        evaluations: number of cost evaluations (rows evaluated).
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


class Evaluator:
    """Calls the user's cost on a population, counts the rows, sanitises the values."""

    __slots__ = ("cost", "count")

    def __init__(self, cost: CostFunction) -> None:
        self.cost = cost
        self.count = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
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
    and implement ``_run(evaluate, lb, ub, rng) -> (x, cost, curve)``.
    """

    name: ClassVar[str] = ""
    parameters: ClassVar[Mapping[str, Param]] = {}
    default_encoding: ClassVar[str] = "cartesian"  # what planner.plan runs it on unless told
    _initial: "np.ndarray | None" = None  # the warm-start rows of the running minimize call

    def __init__(self, population: int = 30, iterations: int = 200, **params) -> None:
        owner = type(self).__name__
        self.population = _check_count(owner, "population", population, 2)
        self.iterations = _check_count(owner, "iterations", iterations, 1)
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

    @property
    def settings(self) -> dict:
        """Every setting, JSON-serialisable: population, iterations, parameters."""
        return {"population": self.population, "iterations": self.iterations, **self.params}

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v!r}" for k, v in self.settings.items())
        return f"{type(self).__name__}({body})"

    def minimize(self, cost: CostFunction, lb, ub, rng: np.random.Generator,
                 initial: "np.ndarray | None" = None) -> OptimizeResult:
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
        evaluate = Evaluator(cost)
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
