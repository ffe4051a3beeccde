"""The compiled (numba) path cost equals the numpy reference, term by term.

``PathCost.terms`` (numpy) is the reference; ``PathCost.__call__`` and ``fast_terms`` use
the numba kernel when it is installed (the ``fast`` and ``test`` extras install it). The
two are independent implementations of docs/model.md §2 (array broadcasting vs. one scalar loop per
path), so agreement to rounding on random populations checks both.
"""

import numpy as np
import pytest

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.scenario import builtin_names, load_scenario

from helpers import scenario

numba = pytest.importorskip("numba")

TERMS = ("total", "length", "threat", "altitude", "smoothness", "violation", "min_clearance")

# A short obstacle (counts only below 30 + D + C = 41 m), a radar whose r_min sphere the
# straight line crosses, and a tall no-fly zone: every branch of the kernel.
EDGE = """
[[obstacles]]
center = [50, 0]
radius = 5
height = 30
[[no_fly_zones]]
center = [50, 60]
radius = 10
[[radars]]
center = [20, 0, 50]
r_min = 15
r_max = 60
"""


def populations(cost: PathCost, rng: np.random.Generator, base=None) -> np.ndarray:
    """Uniform paths (mostly infeasible), paths out of the band, small perturbations of
    ``base`` (default: the straight line; many feasible), repeated and vertical waypoints."""
    lb, ub, n = cost.lb, cost.ub, cost.n
    span = ub - lb
    uniform = lb + rng.random((40, cost.dimension)) * span
    out_of_band = uniform[:10].copy()
    out_of_band[:, 2::3] += rng.choice([-1.0, 1.0], (10, n)) * rng.uniform(0.1, 1.0, (10, n)) * span[2]
    s = (np.arange(1, n + 1) / (n + 1))[:, None]
    line = (cost.start + s * (cost.goal - cost.start)).reshape(-1)
    base = line if base is None else base
    near = base + rng.normal(0.0, 1.0, (40, cost.dimension)) * 0.005 * span
    near[:, 2::3] = np.clip(near[:, 2::3], lb[2], ub[2])
    odd = np.repeat(line[None], 4, axis=0)
    odd[0, 3:6] = odd[0, 0:3]  # zero-length segment
    odd[1, 3:5] = odd[1, 0:2]  # vertical segment
    odd[1, 5] = lb[2] + 0.9 * span[2]
    odd[2] = lb  # a corner of the box
    return np.concatenate((uniform, out_of_band, near, odd))


def assert_agree(cost: PathCost, X: np.ndarray) -> None:
    ref = cost.terms(X)
    fast = cost.fast_terms(X)
    for name in TERMS:
        a, b = getattr(fast, name), getattr(ref, name)
        assert a.shape == b.shape == (X.shape[0],)
        finite = np.isfinite(b)
        assert np.array_equal(np.isfinite(a), finite), name
        np.testing.assert_allclose(a[finite], b[finite], rtol=1e-9, atol=1e-9, err_msg=name)
    assert np.array_equal(fast.feasible, ref.feasible)
    # what optimizers see (the kernel's pruned mode, no clearance)
    np.testing.assert_allclose(cost(X), ref.total, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", builtin_names())
def test_numba_equals_numpy_on_builtin_scenarios(name):
    rng = np.random.default_rng(7)
    scen = load_scenario(name)
    for mission in range(len(scen.missions)):
        # a feasible path to perturb: a short IPSOBOA plan
        r = swarmpath.plan(scen, seed=mission, iterations=100, mission=mission)
        assert r.feasible
        for n in (10, 3):
            cost = PathCost(scen, waypoints=n, mission=mission, backend="numba")
            assert cost.backend == "numba"
            X = populations(cost, rng, cost.encode(r.waypoints) if n == 10 else None)
            feasible = cost.terms(X).feasible
            assert not feasible.all()
            if n == 10:
                assert feasible.any()  # both kinds are compared
            assert_agree(cost, X)


def test_numba_equals_numpy_on_every_branch():
    cost = PathCost(scenario(EDGE, goal=(100, 0, 50)), waypoints=4, backend="numba")
    rng = np.random.default_rng(3)
    X = populations(cost, rng)
    t = cost.terms(X)
    assert t.feasible.any() and not t.feasible.all()
    assert (t.threat > 0).any()
    assert_agree(cost, X)
    # the straight line at 50 m: above the short obstacle (it does not count),
    # through the radar's r_min sphere: P_r = 1 on the segments within 15 m of it.
    line = np.array([[20, 0, 50, 40, 0, 50, 60, 0, 50, 80, 0, 50]], dtype=float)
    ref, fast = cost.terms(line), cost.fast_terms(line)
    assert ref.feasible[0] and fast.feasible[0]
    # segments 0-20, 20-40 touch the radar centre (P_r = 1); 40-60, 60-80, 80-100 pass at
    # 20, 40, 60 m: (15/d)^4; the short obstacle and the no-fly zone (d = 60 > 21) add 0
    radar = 2 + (15 / 20) ** 4 + (15 / 40) ** 4 + (15 / 60) ** 4
    assert fast.threat[0] == pytest.approx(100 * radar) and ref.threat[0] == pytest.approx(100 * radar)
    assert fast.min_clearance[0] == pytest.approx(50.0)  # to the no-fly zone wall: 60 - 10


def test_backend_choice():
    X = np.random.default_rng(0).random((5, 30)) * 100
    numpy_cost = PathCost("static-1", backend="numpy")
    assert numpy_cost.backend == "numpy"
    assert np.array_equal(numpy_cost(X), numpy_cost.terms(X).total)
    assert PathCost("static-1").backend == "numba"  # auto: numba when installed
    with pytest.raises(ValueError, match="backend"):
        PathCost("static-1", backend="fortran")


def test_ctrl_c_inside_numba_stays_a_keyboard_interrupt():
    # what CPython raises when SIGINT is handled inside numba's dispatcher: nested
    # SystemErrors with the KeyboardInterrupt at the bottom of the cause chain
    from swarmpath.errors import raise_if_interrupted

    inner = SystemError("<function _numba_unpickle> returned a result with an exception set")
    inner.__cause__ = KeyboardInterrupt()
    outer = SystemError("CPUDispatcher(...) returned a result with an exception set")
    outer.__cause__ = inner
    with pytest.raises(KeyboardInterrupt):
        raise_if_interrupted(outer)
    assert raise_if_interrupted(SystemError("something else")) is None


def test_ctrl_c_during_the_kernel_is_a_keyboard_interrupt():
    import os
    import signal
    import threading
    import time

    cost = PathCost("static-1", waypoints=6, backend="numba")
    X = np.tile(cost.lb, (16, 1))
    cost(X)
    # Python's own Ctrl-C handler, even when this process started with SIGINT ignored
    # (a shell's background job does).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    try:
        timer.start()
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            while time.monotonic() - t0 < 10:
                cost(X)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
