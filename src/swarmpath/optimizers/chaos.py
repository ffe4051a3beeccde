"""Chaotic maps used by the BOA variants (docs/model.md §3).

* logistic map ``r <- mu r (1 - r)`` (IBOA's random scalars, HPSBA's sensory
  modality). Chaotic for mu = 4; the paper's Table 1 prints mu = 0.4, for
  which every orbit decays to 0, so the project reads it as 4.
* cubic map ``z <- rho z (1 - z^2)`` (HPSOBOA's initial population). Chaotic
  near rho = 2.595 (Zhang et al. 2020); Table 1's 0.295 decays to 0. It maps
  (0, 1) into itself for rho <= 3 sqrt(3) / 2 = 2.598.
* improved Tent map ``x <- 2x + rand/N`` (x < 0.5) or ``2(1 - x) + rand/N``
  (x >= 0.5), taken mod 1 (IPSOBOA's initial population; the rand/N term breaks
  the short cycles of the plain Tent map in floating point).

The logistic and cubic orbits are inherently sequential scalar recurrences;
they are generated once per run by a short Python loop over plain floats (much
faster than numpy calls on one element at a time).
"""

from __future__ import annotations

import math

import numpy as np

CUBIC_RHO_MAX = 3.0 * math.sqrt(3.0) / 2.0
"""Largest rho for which the cubic map keeps (0, 1) inside (0, 1)."""


def logistic_map(r, mu: float = 4.0):
    """One step of the logistic map, ``mu r (1 - r)`` (scalar or array)."""
    return mu * r * (1.0 - r)


def logistic_sequence(r0: float, mu: float, n: int) -> np.ndarray:
    """The ``n`` values after ``r0`` of the logistic orbit: ``r1, ..., rn``."""
    out = [0.0] * n
    r = float(r0)
    for i in range(n):
        r = mu * r * (1.0 - r)
        out[i] = r
    return np.array(out)


def cubic_map(z, rho: float = 2.595):
    """One step of the cubic map, ``rho z (1 - z^2)`` (scalar or array)."""
    return rho * z * (1.0 - z * z)


def cubic_sequence(z0: float, rho: float, n: int) -> np.ndarray:
    """The ``n`` values after ``z0`` of the cubic orbit: ``z1, ..., zn``."""
    out = [0.0] * n
    z = float(z0)
    for i in range(n):
        z = rho * z * (1.0 - z * z)
        out[i] = z
    return np.array(out)


def improved_tent_map(x: np.ndarray, rand: np.ndarray, n: int) -> np.ndarray:
    """One step of the improved Tent map, element-wise, with ``rand`` in [0, 1).

    ``2 min(x, 1 - x)`` is exactly ``2x`` for x < 0.5 and ``2(1 - x)`` for
    x >= 0.5; ``n`` is the population size N of the paper's ``rand(0,1)/N``.
    """
    return np.mod(2.0 * np.minimum(x, 1.0 - x) + rand / n, 1.0)


def improved_tent_sequence(first: np.ndarray, rand: np.ndarray, n: int) -> np.ndarray:
    """Rows ``x_0 = first`` and ``x_{i+1} = tent(x_i, rand[i])``: shape ``(len(rand) + 1, d)``.

    The recurrence runs over the population index (it is sequential by
    definition) and is vectorised over the d dimensions.
    """
    first = np.asarray(first, dtype=float)
    rand = np.asarray(rand, dtype=float)
    out = np.empty((rand.shape[0] + 1,) + first.shape)
    out[0] = first
    step = rand / n
    for i in range(rand.shape[0]):
        x = out[i]
        np.mod(2.0 * np.minimum(x, 1.0 - x) + step[i], 1.0, out=out[i + 1])
    return out
