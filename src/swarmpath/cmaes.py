"""swarmpath's own CMA-ES: numpy only, one generation in a few vectorised array operations.

Written from the update equations of

* N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772 (2016): sampling
  ``x_k = m + sigma B D z_k``, weighted recombination of the best half, cumulative step-size
  adaptation (``p_sigma``, ``d_sigma``), the rank-one (``p_c``, with the ``h_sigma`` stall)
  and rank-mu covariance updates, negative weights for the worse half ("active" CMA, with
  the tutorial's rescaling that keeps C positive definite), and the default parameters of
  its Table 1;
* R. Ros and N. Hansen, "A Simple Modification in CMA-ES Achieving Linear Time and Space
  Complexity", PPSN X, LNCS 5199 (2008): sep-CMA-ES, the covariance matrix restricted to
  its diagonal (no eigendecomposition; a generation costs O(lambda n)), with the learning
  rates ``c_1`` and ``c_mu`` multiplied by ``(n + 2) / 3``.

``diagonal=True`` (the default) is sep-CMA-ES; ``diagonal=False`` the full covariance
matrix, decomposed (``numpy.linalg.eigh``) after every update.

Randomness: the only random numbers are ``rng.standard_normal((lambda, n))``, one call per
:meth:`CMAES.ask`, from the ``numpy.random.Generator`` given; numpy's global random state
is never touched, and the same generator state gives the same run bit for bit.

Stopping (:attr:`CMAES.stop`, checked after every :meth:`CMAES.tell`), by the criteria the
``cma`` package names so, with the same meaning:

* ``tolfun``: the fitness range of the last generation and the range of the best fitness of
  each of the last ``10 + 30 n / lambda`` generations both below ``tolfun``;
* ``tolfunhist``: that history (at least 10 generations) has a range below ``tolfunhist``;
* ``tolx``: every ``sigma sqrt(C_ii)`` and every ``sigma |p_c,i|`` below ``tolx``;
* ``tolfacupx``: some ``sigma sqrt(C_ii)`` grew ``tolfacupx`` times beyond the initial
  ``sigma`` (a diverging step);
* ``tolconditioncov``: the condition number of C above ``tolconditioncov``.

One safeguard of our own: sigma grows by at most a factor e in one generation (the
exponent of the step-size update is capped at 1).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

__all__ = ["CMAES"]


class CMAES:
    """Minimise by ask/tell: ``X = es.ask()``, ``es.tell(f(X))`` until ``es.stop``.

    ``x0``: the initial mean (n,); ``sigma``: the initial step size; ``popsize``: lambda, >= 2;
    ``rng``: a ``numpy.random.Generator``; ``diagonal``: sep-CMA-ES (True) or the full matrix;
    ``active``: negative recombination weights in the covariance update (the tutorial's
    default); ``tol*``: the stop criteria of the module's docstring (0 turns one off).
    """

    def __init__(self, x0, sigma: float, popsize: int, rng: np.random.Generator, diagonal: bool = True,
                 active: bool = True, tolfun: float = 1e-9, tolfunhist: float = 1e-10, tolx: float = 1e-9,
                 tolfacupx: float = 1e3, tolconditioncov: float = 1e14) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        m = np.array(x0, dtype=float).reshape(-1)
        n = m.size
        lam = int(popsize)
        if n < 1 or lam < 2:
            raise ValueError(f"CMAES needs n >= 1 and popsize >= 2, got n = {n}, popsize = {lam}")
        if not (sigma > 0 and math.isfinite(sigma)):
            raise ValueError(f"CMAES: sigma must be positive and finite, got {sigma!r}")
        self.n, self.lam, self.rng, self.diagonal = n, lam, rng, bool(diagonal)
        self.mean, self.sigma, self.sigma0 = m, float(sigma), float(sigma)

        # recombination weights (tutorial, Table 1): w'_i = ln((lambda + 1) / 2) - ln i
        mu = lam // 2
        raw = math.log((lam + 1) / 2) - np.log(np.arange(1, lam + 1))
        pos, neg = raw[:mu], raw[mu:]
        mueff = pos.sum() ** 2 / np.sum(pos ** 2)
        self.mu, self.mueff = mu, float(mueff)

        # step size: cumulation and damping
        self.cs = (mueff + 2) / (n + mueff + 5)
        self.ds = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + self.cs
        self.chi = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))  # E||N(0, I)||
        # covariance: cumulation, rank-one and rank-mu learning rates (alpha_cov = 2)
        self.cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
        c1 = 2 / ((n + 1.3) ** 2 + mueff)
        cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
        if self.diagonal:  # Ros & Hansen 2008: learning rates times (n + 2) / 3
            c1 *= (n + 2) / 3
            cmu = min(1 - c1, cmu * (n + 2) / 3)
        self.c1, self.cmu = c1, cmu

        w = np.empty(lam)
        w[:mu] = pos / pos.sum()
        w[mu:] = 0.0
        if active and cmu > 0 and np.any(neg < 0):
            mueff_neg = neg.sum() ** 2 / np.sum(neg ** 2)
            scale = min(1 + c1 / cmu,  # alpha_mu^-
                        1 + 2 * mueff_neg / (mueff + 2),  # alpha_mueff^-
                        (1 - c1 - cmu) / (n * cmu))  # alpha_posdef^-
            w[mu:] = scale * neg / np.abs(neg).sum()
        self.weights = w
        self._wpos = w[:mu].copy()
        self._wneg_n = n * w[mu:]
        self._wsum = float(w.sum())
        self._has_neg = bool(np.any(w[mu:] < 0))
        self._w = w.copy()  # the weights of the covariance update (the negative ones rescaled)
        self._ps_factor = math.sqrt(self.cs * (2 - self.cs) * mueff)
        self._pc_factor = math.sqrt(self.cc * (2 - self.cc) * mueff)
        self._hs_limit = (1.4 + 2 / (n + 1)) * self.chi

        self.ps = np.zeros(n)
        self.pc = np.zeros(n)
        if self.diagonal:
            self.c = np.ones(n)  # the diagonal of C
            self.sqrt_c = np.ones(n)
        else:
            self.C = np.eye(n)
            self.B = np.eye(n)
            self.D = np.ones(n)  # sqrt of C's eigenvalues
        self.generation = 0
        self.evaluations = 0
        self._z = None

        self.tolfun, self.tolfunhist, self.tolx = tolfun, tolfunhist, tolx
        self.tolfacupx, self.tolconditioncov = tolfacupx, tolconditioncov
        self._history: deque = deque(maxlen=int(10 + 30 * n / lam))  # best fitness per generation
        self.stop: "str | None" = None  # the criterion that fired, or None

    # ------------------------------------------------------------------ sampling

    def ask(self) -> np.ndarray:
        """``lambda`` new candidates, shape (lambda, n): ``m + sigma y_k``, ``y_k ~ N(0, C)``."""
        z = self.rng.standard_normal((self.lam, self.n))
        self._z = z
        if self.diagonal:
            return self.mean + z * (self.sigma * self.sqrt_c)
        return self.mean + self.sigma * ((z * self.D) @ self.B.T)  # rows m + sigma B D z_k

    # ------------------------------------------------------------------ update

    def tell(self, fitness) -> None:
        """Update from the fitness of the last :meth:`ask`'s candidates (lower is better)."""
        if self._z is None:
            raise RuntimeError("tell() without ask()")
        f = np.asarray(fitness, dtype=float)
        if f.shape != (self.lam,):
            raise ValueError(f"tell() needs {self.lam} fitness values, got shape {f.shape}")
        order = f.argsort(kind="stable")
        z = self._z[order]  # best first
        self._z = None
        n, mu = self.n, self.mu
        self.generation += 1
        self.evaluations += self.lam

        z_w = self._wpos @ z[:mu]
        if self.diagonal:
            y_w = z_w * self.sqrt_c  # (m' - m) / sigma
            step = z_w  # C^(-1/2) y_w
        else:
            y = (z * self.D) @ self.B.T
            y_w = self._wpos @ y[:mu]
            step = self.B @ z_w
        self.mean += self.sigma * y_w
        self.ps *= 1 - self.cs
        self.ps += self._ps_factor * step
        ps_norm = math.sqrt(float(self.ps @ self.ps))
        hs = ps_norm / math.sqrt(1 - (1 - self.cs) ** (2 * self.generation)) < self._hs_limit
        self.pc *= 1 - self.cc
        if hs:
            self.pc += self._pc_factor * y_w
        decay = 1 + self.c1 * (0.0 if hs else self.cc * (2 - self.cc)) - self.c1 - self.cmu * self._wsum

        zz = z * z
        w = self._w
        if self._has_neg:  # the negative weights times n / ||C^(-1/2) y_i||^2 = n / ||z_i||^2
            w[mu:] = self._wneg_n / np.maximum(zz[mu:].sum(axis=1), 1e-300)
        if self.diagonal:  # y_i^2 = C_jj z_ij^2 coordinate by coordinate
            self.c *= decay + self.cmu * (w @ zz)
            self.c += self.c1 * (self.pc * self.pc)
            self.sqrt_c = np.sqrt(self.c)
        else:
            C = decay * self.C + self.c1 * np.outer(self.pc, self.pc) + self.cmu * ((y.T * w) @ y)
            C = (C + C.T) / 2
            ev, B = np.linalg.eigh(C)
            self.C, self.B, self.D = C, B, np.sqrt(np.maximum(ev, 1e-300))
        self.sigma *= math.exp(min(1.0, (self.cs / self.ds) * (ps_norm / self.chi - 1)))

        self._history.append(float(f[order[0]]))
        self.stop = self._check(float(f[order[-1]] - f[order[0]]))

    # ------------------------------------------------------------------ stopping

    def std(self) -> np.ndarray:
        """``sigma sqrt(C_ii)``: the standard deviation of each coordinate's samples."""
        return self.sigma * (self.sqrt_c if self.diagonal else np.sqrt(np.diag(self.C)))

    def _check(self, frange: float) -> "str | None":
        hist = self._history
        if self.tolfun and frange < self.tolfun and max(hist) - min(hist) < self.tolfun:
            return "tolfun"
        if self.tolfunhist and len(hist) > 9 and max(hist) - min(hist) < self.tolfunhist:
            return "tolfunhist"
        d = self.sqrt_c if self.diagonal else self.D
        d_max = float(d.max())
        if not (math.isfinite(self.sigma) and math.isfinite(d_max) and d_max > 0):
            return "numerical"
        std_max = self.sigma * (d_max if self.diagonal else math.sqrt(float(np.diag(self.C).max())))
        if self.tolx and std_max < self.tolx and self.sigma * float(np.abs(self.pc).max()) < self.tolx:
            return "tolx"
        if self.tolfacupx and std_max > self.sigma0 * self.tolfacupx:
            return "tolfacupx"
        if self.tolconditioncov and d_max > math.sqrt(self.tolconditioncov) * float(d.min()):
            return "tolconditioncov"
        return None
