"""Decision-vector encodings of a path: what an optimizer's coordinates mean.

An :class:`Encoding` wraps a :class:`~swarmpath.cost.PathCost` and is itself a vectorised
cost ``(P, d) -> (P,)`` over its own box ``[lb, ub]``, so any optimizer runs on it unchanged.
``decode`` turns its vectors into the Cartesian waypoint vectors of the cost
(``[x1, y1, z1, ..., xn, yn, zn]``), ``encode`` goes back (clipped into the box).

* ``cartesian`` (the default; docs/model.md §2.1): the waypoints themselves, bounded by the
  scenario's box and flight band. The identity.
* ``spherical`` (docs/model.md §2.1.2): per waypoint a step from the previous point (the start
  for the first), ``w_i = w_{i-1} + r_i (cos psi_i cos phi_i, cos psi_i sin phi_i, sin psi_i)``:
  length ``r`` in ``[0, 2 |goal - start| / n]``, elevation ``psi`` in ``[-pi/4, pi/4]``,
  azimuth ``phi`` (from the x axis) within ``pi/4`` of the start -> goal direction
  ``phi0 = atan2(dy, dx)``; each point is clipped to the box after its step. The layout is
  ``[r1, psi1, phi1, ..., rn, psin, phin]``.
* ``spherical-spso``: SPSO's form (Phung & Ha 2021, as its MATLAB code computes it): the same,
  but the step is ``r (cos psi sin phi, cos psi cos phi, sin psi)``, i.e. the azimuth is
  measured from the y axis while ``phi0`` is measured from the x axis, so the cone of
  directions is rotated by ``90 deg - 2 phi0`` away from the start -> goal direction (about
  9 deg on the paper's scenarios). Kept to reproduce SPSO.
* ``spherical-metabox``: MetaBox's UAV vector (docs/model.md §9), spherical-spso's steps with
  each coordinate's product in MetaBox's order, ``(r cos psi) sin phi``, so a vector decodes to
  MetaBox's waypoints to the bit.
"""

from __future__ import annotations

import math

import numpy as np

from swarmpath._defaults import ENCODINGS

__all__ = ["Encoding", "Cartesian", "Spherical", "SphericalMetaBox", "ENCODINGS", "get_encoding"]


class Encoding:
    """A vectorised cost over an encoding's box; ``decode``/``encode`` map to the waypoints."""

    name = ""

    def __init__(self, path_cost) -> None:
        self.path_cost = path_cost
        self.n = path_cost.n
        self.dimension = path_cost.dimension

    lb: np.ndarray
    ub: np.ndarray

    def decode(self, Y: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def encode(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, Y: np.ndarray) -> np.ndarray:
        return self.path_cost(self.decode(Y))

    def feasible(self, Y: np.ndarray) -> np.ndarray:
        """Whether each decoded path is feasible (from the geometry, as the cost's ``feasible``)."""
        return self.path_cost.fast_terms(self.decode(Y)).feasible

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, n={self.n})"


class Cartesian(Encoding):
    """The waypoints themselves (docs/model.md §2.1)."""

    name = "cartesian"

    def __init__(self, path_cost) -> None:
        super().__init__(path_cost)
        self.lb, self.ub = path_cost.lb.copy(), path_cost.ub.copy()

    def decode(self, Y):
        return np.asarray(Y, dtype=float)

    def encode(self, X):
        return np.clip(np.asarray(X, dtype=float), self.lb, self.ub)

    def __call__(self, Y):
        return self.path_cost(Y)


class Spherical(Encoding):
    """Steps (r, psi, phi) from the previous point (docs/model.md §2.1.2); ``spso=True``: SPSO's azimuth."""

    def __init__(self, path_cost, spso: bool = False) -> None:
        super().__init__(path_cost)
        self.spso = bool(spso)
        self.name = "spherical-spso" if spso else "spherical"
        start, goal = path_cost.start, path_cost.goal
        d = goal - start
        self.phi0 = math.atan2(d[1], d[0])
        r_max = 2.0 * float(np.linalg.norm(d)) / self.n
        lo = np.array([0.0, -math.pi / 4, self.phi0 - math.pi / 4])
        hi = np.array([r_max, math.pi / 4, self.phi0 + math.pi / 4])
        self.lb, self.ub = np.tile(lo, self.n), np.tile(hi, self.n)
        self.box_lo = path_cost.lb[:3].copy()
        self.box_hi = path_cost.ub[:3].copy()

    def _direction(self, psi, phi):
        c = np.cos(psi)
        if self.spso:
            return np.stack((c * np.sin(phi), c * np.cos(phi), np.sin(psi)), axis=-1)
        return np.stack((c * np.cos(phi), c * np.sin(phi), np.sin(psi)), axis=-1)

    def _steps(self, S):
        """The steps (P, n, 3) of the vectors' (r, psi, phi) triples ``S`` (P, n, 3)."""
        return S[..., :1] * self._direction(S[..., 1], S[..., 2])

    def decode(self, Y):
        Y = np.atleast_2d(np.asarray(Y, dtype=float))
        P = Y.shape[0]
        step = self._steps(Y.reshape(P, self.n, 3))  # each step from the point before, clipped to the box
        X = np.empty((P, self.n, 3))
        point = np.broadcast_to(self.path_cost.start, (P, 3))
        for i in range(self.n):
            point = np.clip(point + step[:, i], self.box_lo, self.box_hi)
            X[:, i] = point
        return X.reshape(P, -1)

    def encode(self, X):
        X = np.atleast_2d(np.asarray(X, dtype=float))
        P = X.shape[0]
        pts = np.concatenate((np.broadcast_to(self.path_cost.start, (P, 1, 3)), X.reshape(P, self.n, 3)), axis=1)
        delta = np.diff(pts, axis=1)
        r = np.linalg.norm(delta, axis=-1)
        horiz = np.hypot(delta[..., 0], delta[..., 1])
        psi = np.arctan2(delta[..., 2], horiz)
        if self.spso:
            phi = np.arctan2(delta[..., 0], delta[..., 1])
        else:
            phi = np.arctan2(delta[..., 1], delta[..., 0])
        phi = self.phi0 + (phi - self.phi0 + math.pi) % (2.0 * math.pi) - math.pi  # nearest to phi0
        Y = np.stack((r, psi, phi), axis=-1).reshape(P, -1)
        return np.clip(Y, self.lb, self.ub)


class SphericalMetaBox(Spherical):
    """MetaBox's spherical vector (docs/model.md §9): spherical-spso, its products in MetaBox's order."""

    def __init__(self, path_cost) -> None:
        super().__init__(path_cost, spso=True)
        self.name = "spherical-metabox"

    def _steps(self, S):
        r, psi, phi = S[..., 0], S[..., 1], S[..., 2]
        rc = r * np.cos(psi)
        return np.stack((rc * np.sin(phi), rc * np.cos(phi), r * np.sin(psi)), axis=-1)


def get_encoding(name: str, path_cost) -> Encoding:
    """The encoding ``name`` (one of :data:`ENCODINGS`) of ``path_cost``."""
    if name == "cartesian":
        return Cartesian(path_cost)
    if name == "spherical":
        return Spherical(path_cost)
    if name == "spherical-spso":
        return Spherical(path_cost, spso=True)
    if name == "spherical-metabox":
        return SphericalMetaBox(path_cost)
    raise ValueError(f"unknown encoding {name!r}; choose from {', '.join(ENCODINGS)}")
