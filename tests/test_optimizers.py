"""Tests of swarmpath.optimizers: the shared contract over the whole registry,
hand-worked single steps of every update equation, and measured behaviour on
shifted spheres (docs/algorithms.md has the bias table these bounds come from)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from swarmpath.optimizers import REGISTRY, Optimizer, OptimizeResult, available, get_optimizer
from swarmpath.optimizers.base import BIG_COST, Evaluator, random_partners, sanitize_costs
from swarmpath.optimizers.boa import (
    boa_global_move,
    boa_local_move,
    butterfly_move,
    fragrance,
    update_sensory_modality,
)
from swarmpath.optimizers.chaos import (
    cubic_map,
    cubic_sequence,
    improved_tent_map,
    improved_tent_sequence,
    logistic_map,
    logistic_sequence,
)
from swarmpath.optimizers.hpsoboa import cubic_population, power_exponent_schedule
from swarmpath.optimizers.iboa import IBOA
from swarmpath.optimizers.ipsoboa import (
    inertia_w1,
    inertia_w2,
    ipsoboa_global_move,
    ipsoboa_local_move,
    ipsoboa_velocity,
    power_exponent,
    switch_probability,
)
from swarmpath.optimizers.opposition import lens_factor, lens_opposition
from swarmpath.optimizers.pso import inertia_weight, pso_equation

NAMES = list(REGISTRY)

# Small runs for the contract tests: fast, but every phase of every algorithm runs.
N_SMALL, T_SMALL = 12, 25


def expected_evaluations(name: str, N: int, T: int) -> int:
    """Worked out from the algorithm descriptions (docs/model.md §3), not read from the code."""
    if name == "ipsoboa":
        return 2 * N + N * T  # Tent + opposition: 2N at initialisation
    if name == "hpsoboa":
        return N + 2 * N * T  # greedy BOA trial, then the PSO step, both evaluated
    return N + N * T  # spso: its first initial population is accepted on a cost without infinities


class Recorder:
    """A cost wrapper that keeps a copy of every population it is called with."""

    def __init__(self, cost):
        self.cost = cost
        self.calls: list[np.ndarray] = []

    def __call__(self, X):
        self.calls.append(np.array(X, copy=True))
        return self.cost(X)

    @property
    def rows(self) -> np.ndarray:
        return np.concatenate(self.calls)


def sphere_at(o):
    o = np.asarray(o, dtype=float)
    return lambda X: ((X - o) ** 2).sum(axis=1)


# Box with mixed signs and a cost whose optimum lies outside it, so that
# every algorithm pushes hard against the bounds.
LB = np.array([-5.0, 0.0, 100.0, -200.0, 0.5])
UB = np.array([10.0, 1.0, 300.0, -100.0, 0.5])  # last coordinate fixed: lb == ub
OUTSIDE = sphere_at([20.0, -1.0, 50.0, 0.0, 0.5])


def run(name, cost, lb, ub, seed, **kwargs):
    return get_optimizer(name, **kwargs).minimize(cost, lb, ub, np.random.default_rng(seed))


# --------------------------------------------------------------------------- registry


def test_registry_order_and_lookup():
    assert NAMES == ["pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa", "spso"]
    assert available() == NAMES
    for name, cls in REGISTRY.items():
        assert cls.name == name
        assert issubclass(cls, Optimizer)
        assert isinstance(get_optimizer(name), cls)
        assert cls.__doc__ and "Source" in cls.__doc__


def test_unknown_algorithm_lists_choices():
    with pytest.raises(ValueError) as err:
        get_optimizer("gwo")
    msg = str(err.value)
    assert "unknown algorithm 'gwo'" in msg
    assert "pso, boa, iboa, hpsoboa, hpsba, ipsoboa" in msg


# --------------------------------------------------------------------------- contract


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_identical_different_seed_differs(name):
    kw = dict(population=N_SMALL, iterations=T_SMALL)
    a = run(name, OUTSIDE, LB, UB, 7, **kw)
    b = run(name, OUTSIDE, LB, UB, 7, **kw)
    c = run(name, OUTSIDE, LB, UB, 8, **kw)
    assert np.array_equal(a.x, b.x)
    assert a.cost == b.cost
    assert np.array_equal(a.curve, b.curve)
    assert not (np.array_equal(a.x, c.x) and np.array_equal(a.curve, c.curve))


@pytest.mark.parametrize("name", NAMES)
def test_bounds_curve_and_evaluation_count(name):
    rec = Recorder(OUTSIDE)
    res = run(name, rec, LB, UB, 3, population=N_SMALL, iterations=T_SMALL)
    rows = rec.rows
    # Every row ever evaluated lies in the box (clipping after every move).
    assert np.all(rows >= LB) and np.all(rows <= UB)
    assert np.all(res.x >= LB) and np.all(res.x <= UB)
    # Evaluations: counted exactly, and as the algorithm prescribes. SPSO's particle-by-particle
    # loop runs speculatively in blocks (tests/test_spso.py): its cost sees the moves redone
    # after a new global best too, which its count (SPSO's own) leaves out.
    if name == "spso":
        assert res.evaluations == expected_evaluations(name, N_SMALL, T_SMALL) < rows.shape[0]
    else:
        assert res.evaluations == rows.shape[0] == expected_evaluations(name, N_SMALL, T_SMALL)
    # Best-so-far curve.
    assert isinstance(res, OptimizeResult)
    assert res.algorithm == name
    assert res.curve.shape == (T_SMALL + 1,)
    assert np.all(np.diff(res.curve) <= 0)
    assert res.curve[-1] == res.cost
    # The reported best really is the cost of the reported position, and the
    # best of everything evaluated.
    assert res.cost == pytest.approx(float(OUTSIDE(res.x[None])[0]), rel=1e-12)
    assert res.cost == pytest.approx(OUTSIDE(rows).min(), rel=1e-12)
    assert res.curve[0] == pytest.approx(OUTSIDE(rec.calls[0]).min(), rel=1e-12)
    assert res.seconds > 0


@pytest.mark.parametrize("name", NAMES)
def test_params_record_every_setting(name):
    opt = get_optimizer(name, population=N_SMALL, iterations=T_SMALL)
    res = opt.minimize(OUTSIDE, LB, UB, np.random.default_rng(0))
    assert json.loads(json.dumps(res.params)) == res.params
    assert res.params["population"] == N_SMALL and res.params["iterations"] == T_SMALL
    assert set(res.params) == {"population", "iterations", *REGISTRY[name].parameters}
    for key, spec in REGISTRY[name].parameters.items():
        assert res.params[key] == spec.default


@pytest.mark.parametrize("name", NAMES)
def test_nan_and_inf_costs_are_sanitised(name):
    def bad(X):
        f = ((X - 3.0) ** 2).sum(axis=1)
        f[X[:, 0] > 5.0] = np.nan
        f[X[:, 1] > 5.0] = np.inf
        return f

    res = run(name, bad, -10.0, np.full(3, 10.0), 1, population=N_SMALL, iterations=T_SMALL)
    assert np.all(np.isfinite(res.curve)) and np.all(np.isfinite(res.x))
    assert math.isfinite(res.cost) and res.cost < 1e3


@pytest.mark.parametrize("name", NAMES)
def test_scalar_bounds_broadcast(name):
    a = run(name, sphere_at([1.0, 2.0]), -5.0, np.array([5.0, 5.0]), 2, population=6, iterations=5)
    b = run(name, sphere_at([1.0, 2.0]), [-5.0, -5.0], [5.0, 5.0], 2, population=6, iterations=5)
    assert a.x.shape == (2,)
    assert np.array_equal(a.x, b.x)


def test_sanitize_costs_values():
    f = np.array([1.0, np.nan, np.inf, -np.inf, 2e30, -3.0])
    assert sanitize_costs(f).tolist() == [1.0, BIG_COST, BIG_COST, -BIG_COST, BIG_COST, -3.0]
    ev = Evaluator(lambda X: np.array([np.nan, 4.0]))
    assert ev(np.zeros((2, 3))).tolist() == [BIG_COST, 4.0]
    assert ev.count == 2


def test_minimize_rejects_bad_inputs():
    opt = get_optimizer("pso", population=4, iterations=2)
    with pytest.raises(TypeError, match="Generator"):
        opt.minimize(OUTSIDE, LB, UB, 0)
    with pytest.raises(ValueError, match="shape"):
        opt.minimize(lambda X: np.zeros((X.shape[0], 1)), LB, UB, np.random.default_rng(0))
    with pytest.raises(ValueError, match="exceeds"):
        opt.minimize(OUTSIDE, [0.0, 2.0], [1.0, 1.0], np.random.default_rng(0))
    with pytest.raises(ValueError, match="finite"):
        opt.minimize(OUTSIDE, [0.0, 0.0], [1.0, np.inf], np.random.default_rng(0))


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize("name", NAMES)
def test_constructor_validation(name):
    cls = REGISTRY[name]
    with pytest.raises(TypeError, match="'colour'"):
        cls(colour=3)
    for bad in (0, -3, 1, 2.5, True, "30"):
        with pytest.raises(ValueError, match="population"):
            cls(population=bad)
    for bad in (0, -1, 1.0):
        with pytest.raises(ValueError, match="iterations"):
            cls(iterations=bad)
    cls(population=2, iterations=1)  # the smallest valid run
    first = next(iter(cls.parameters))
    for bad in (float("nan"), float("inf"), -1.0, "x", None):
        with pytest.raises(ValueError, match=repr(first)):
            cls(**{first: bad})


def test_parameter_ranges_and_order():
    with pytest.raises(ValueError, match=r"'switch_probability' must be in \[0, 1\], got 1.5"):
        get_optimizer("boa", switch_probability=1.5)
    with pytest.raises(ValueError, match="'sensory_modality'"):
        get_optimizer("boa", sensory_modality=0.0)  # c <- c + 0.025/(cT) divides by c
    with pytest.raises(ValueError, match="'logistic_mu'"):
        get_optimizer("iboa", logistic_mu=4.5)  # leaves [0, 1]
    with pytest.raises(ValueError, match="'cubic_rho'"):
        get_optimizer("hpsoboa", cubic_rho=2.6)  # 2.6 > 3 sqrt(3)/2 leaves (0, 1)
    with pytest.raises(ValueError, match="'a_min'.*'a_max'"):
        get_optimizer("ipsoboa", a_min=0.8, a_max=0.5)
    with pytest.raises(ValueError, match="'w_min'.*'w_max'"):
        get_optimizer("pso", w_min=0.95)
    opt = get_optimizer("ipsoboa", a_max=0.5, population=10)
    assert opt.params["a_max"] == 0.5 and opt.population == 10
    assert "a_max=0.5" in repr(opt)


# --------------------------------------------------------------------------- hand-checked steps


def test_pso_equation_by_hand():
    X = np.array([[1.0, 2.0]])
    pbest = np.array([[2.0, 2.0]])
    g = np.array([3.0, 0.0])
    V = np.array([[0.5, -0.5]])
    r1 = np.array([[0.5, 0.25]])
    r2 = np.array([[0.1, 0.5]])
    # v = 0.5 [0.5, -0.5] + 2 [0.5, 0.25] [1, 0] + 2 [0.1, 0.5] [2, -2]
    #   = [0.25, -0.25] + [1, 0] + [0.4, -2] = [1.65, -2.25]
    Xn, Vn = pso_equation(X, pbest, g, V, None, 0.5, 2.0, 2.0, r1, r2)
    np.testing.assert_allclose(Vn, [[1.65, -2.25]])
    np.testing.assert_allclose(Xn, [[2.65, -0.25]])
    # Clamped to +-[1, 2]: v = [1, -2], x = [2, 0].
    Xn, Vn = pso_equation(X, pbest, g, V, np.array([1.0, 2.0]), 0.5, 2.0, 2.0, r1, r2)
    np.testing.assert_allclose(Vn, [[1.0, -2.0]])
    np.testing.assert_allclose(Xn, [[2.0, 0.0]])
    assert X.tolist() == [[1.0, 2.0]] and V.tolist() == [[0.5, -0.5]]  # pure
    assert inertia_weight(0, 200, 0.9, 0.4) == 0.9
    assert inertia_weight(100, 200, 0.9, 0.4) == pytest.approx(0.65)
    assert inertia_weight(200, 200, 0.9, 0.4) == pytest.approx(0.4)


X3 = np.array([[1.0, 1.0], [2.0, 4.0], [3.0, 9.0]])


def test_boa_global_and_local_moves_by_hand():
    one = np.array
    # Global: x + (r1 r2 g - x) f with x = [2, 4], g = [1, 2], r1 r2 = 0.5 * 0.4,
    # f = 0.5: 0.2 [1, 2] - [2, 4] = [-1.8, -3.6]; x + 0.5 that = [1.1, 2.2].
    out = boa_global_move(one([[2.0, 4.0]]), one([1.0, 2.0]), one([0.5]), one([0.5]), one([0.4]))
    np.testing.assert_allclose(out, [[1.1, 2.2]])
    # HPSOBOA's form with w = 0.7: 0.7 x = [1.4, 2.8]; 0.2 g - 0.7 x = [-1.2, -2.4];
    # [1.4, 2.8] + 0.5 [-1.2, -2.4] = [0.8, 1.6].
    out = boa_global_move(one([[2.0, 4.0]]), one([1.0, 2.0]), one([0.5]), one([0.5]), one([0.4]), w=0.7)
    np.testing.assert_allclose(out, [[0.8, 1.6]])
    # Local for butterfly 0 with j = 1, k = 2, e = 0.5, f = 0.1:
    # 0.25 [2, 4] - [3, 9] = [-2.5, -8]; [1, 1] + 0.1 that = [0.75, 0.2].
    j, k = one([1, 0, 0]), one([2, 1, 2])
    e = one([0.5, 1.0, 0.0])
    f = one([0.1, 1.0, 0.5])
    out = boa_local_move(X3, j, k, f, e)
    np.testing.assert_allclose(out[0], [0.75, 0.2])
    # Butterfly 1: j = 0, k = 1, e = 1, f = 1: x + (x0 - x1) = x0 = [1, 1].
    np.testing.assert_allclose(out[1], [1.0, 1.0])
    # Butterfly 2: e = 0: x + (0 - x2) 0.5 = 0.5 x2.
    np.testing.assert_allclose(out[2], [1.5, 4.5])
    # HPSOBOA local, w = 0.5, butterfly 0: 0.5 [1, 1] + 0.1 (0.25 [2, 4] - 0.5 [3, 9])
    # = [0.5, 0.5] + 0.1 [-1, -3.5] = [0.4, 0.15].
    np.testing.assert_allclose(boa_local_move(X3, j, k, f, e, w=0.5)[0], [0.4, 0.15])
    # Switch: r < p global, else local.
    g = one([0.0, 0.0])
    mixed = butterfly_move(X3, g, f, 0.6, one([0.1, 0.9, 0.6]), one([1.0] * 3), one([1.0] * 3), e, j, k)
    np.testing.assert_allclose(mixed[0], X3[0] * (1 - f[0]))  # global toward g = 0
    np.testing.assert_allclose(mixed[1:], out[1:])


def test_random_partners_by_hand_and_distribution():
    u = np.array([[0.0, 0.999, 0.5, np.nextafter(1.0, 0.0)], [0.5, 0.5, 0.99, np.nextafter(1.0, 0.0)]])
    # j = floor(4u0) = [0, 3, 2, 3]; raw k = floor(3u1) = [1, 1, 2, 2];
    # step over j where raw k >= j: [2, 1, 3, 2].
    j, k = random_partners(u, 4)
    assert j.tolist() == [0, 3, 2, 3]
    assert k.tolist() == [2, 1, 3, 2]
    j, k = random_partners(np.random.default_rng(0).random((2, 60000)), 4)
    assert np.all(j != k)
    counts = np.bincount(4 * j + k, minlength=16).reshape(4, 4)
    assert np.all(np.diag(counts) == 0)
    off = counts[~np.eye(4, dtype=bool)]
    assert np.all(np.abs(off - 5000) < 5 * math.sqrt(5000))  # 12 pairs, 1/12 each
    j, k = random_partners(np.random.default_rng(1).random((2, 100)), 2)
    assert np.all(j + k == 1)


def test_fragrance_and_sensory_modality():
    # f = c |I|^a: 0.01 * 100^0.5 = 0.1; a negative cost uses |I|.
    np.testing.assert_allclose(fragrance(np.array([100.0, -100.0, 0.0]), 0.01, 0.5), [0.1, 0.1, 0.0])
    np.testing.assert_allclose(fragrance(np.array([16.0, 16.0]), 0.1, np.array([0.25, 0.5])), [0.2, 0.4])
    # c <- c + 0.025 / (c T): 0.01 + 0.025 / 2 = 0.0225, then + 0.025 / 4.5.
    c1 = update_sensory_modality(0.01, 200)
    assert c1 == pytest.approx(0.0225)
    assert update_sensory_modality(c1, 200) == pytest.approx(0.0225 + 0.025 / 4.5)


def test_logistic_map_by_hand():
    # 0.33 -> 4 * 0.33 * 0.67 = 0.8844 -> 4 * 0.8844 * 0.1156 = 0.40894656
    # -> 4 * 0.40894656 * 0.59105344 = 0.9668370842566656 (exact, in decimals)
    seq = logistic_sequence(0.33, 4.0, 3)
    np.testing.assert_allclose(seq, [0.8844, 0.40894656, 0.96683708425666], rtol=1e-12)
    assert logistic_map(0.33, 4.0) == pytest.approx(0.8844)
    # Table 1's mu = 0.4 decays: 0.4 * 0.33 * 0.67 = 0.08844, then smaller.
    weak = logistic_sequence(0.33, 0.4, 20)
    assert weak[0] == pytest.approx(0.08844) and weak[-1] < 1e-8


def test_cubic_map_by_hand():
    # 2.595 * 0.315 * (1 - 0.315^2) = 0.817425 * 0.900775 = 0.736316...
    assert cubic_map(0.315, 2.595) == pytest.approx(0.736316004, rel=1e-9)
    seq = cubic_sequence(0.315, 2.595, 2000)
    assert seq[0] == pytest.approx(0.736316004, rel=1e-9)
    assert 0.0 < seq.min() and seq.max() < 1.0 and np.unique(seq).size == 2000  # no cycle
    # Table 1's rho = 0.295 collapses: 0.295 * 0.315 * 0.900775 = 0.0837...
    assert cubic_sequence(0.315, 0.295, 30)[-1] < 1e-12
    # HPSOBOA's population fills one orbit row by row.
    pop = cubic_population(0.315, 2.595, 2, np.array([0.0, 0.0]), np.array([10.0, 100.0]))
    np.testing.assert_allclose(pop, [[10 * seq[0], 100 * seq[1]], [10 * seq[2], 100 * seq[3]]])


def test_improved_tent_map_by_hand():
    # N = 10: 0.2 -> 0.4 + 0.5/10 = 0.45; 0.7 -> 2 * 0.3 + 0.3/10 = 0.63;
    # 0.5 -> 2 * 0.5 + 0 = 1 -> mod 1 = 0; 0.45 -> 0.9 + 0.9/10 = 0.99; 0 -> 0.025.
    x = np.array([0.2, 0.7, 0.5, 0.45, 0.0])
    rand = np.array([0.5, 0.3, 0.0, 0.9, 0.25])
    np.testing.assert_allclose(improved_tent_map(x, rand, 10), [0.45, 0.63, 0.0, 0.99, 0.025])
    # N = 5 wraps: 0.45 -> 0.9 + 0.9/5 = 1.08 -> 0.08.
    assert improved_tent_map(np.array([0.45]), np.array([0.9]), 5)[0] == pytest.approx(0.08)
    seq = improved_tent_sequence(np.array([0.2, 0.7]), np.array([[0.5, 0.3], [0.0, 0.0]]), 10)
    np.testing.assert_allclose(seq, [[0.2, 0.7], [0.45, 0.63], [0.9, 0.74]])


def test_lens_opposition_by_hand():
    # k = (1 + (1/T)^0.5)^10 at t = 1: T = 100 -> 1.1^10 = 25937424601 / 1e10.
    assert lens_factor(1, 100) == pytest.approx(2.5937424601, rel=1e-12)
    assert lens_factor(1, 200) == pytest.approx(1.98025600456, rel=1e-10)
    # lb = 0, ub = 10, x = 2, k = 1.1^10: 5 + 5/k - 2/k = 5 + 3e10 / 11^10 = 6.15662987...
    out = lens_opposition(np.array([[2.0, 0.0]]), np.zeros(2), np.array([10.0, 4.0]), 2.5937424601)
    np.testing.assert_allclose(out[0, 0], 6.156629868, rtol=1e-9)
    # Second coordinate: mid 2, x = 0: 2 + 2/k = 2.77108...
    np.testing.assert_allclose(out[0, 1], 2.0 + 2.0 / 2.5937424601, rtol=1e-12)
    # k = 1 is the classic opposite lb + ub - x.
    classic = lens_opposition(np.array([[2.0]]), np.array([0.0]), np.array([10.0]), 1.0)
    np.testing.assert_allclose(classic, [[8.0]])


def test_ipsoboa_schedules():
    T = 200
    # t = 0
    assert power_exponent(0, T, np.array([0.3, 1.0]), 0.1, 0.9).tolist() == [0.1, 0.1]
    assert switch_probability(0, T, 0.9, 0.4) == 0.9
    assert inertia_w1(0, T, 0.9, 0.4) == 0.9
    assert inertia_w2(0, T) == pytest.approx(0.0, abs=1e-15)
    # t = T/2: a = 0.1 + 0.8 sin(pi/4) = 0.1 + 0.4 sqrt(2) for r3 = 1,
    # 0.1 + 0.8 sin(pi/8) = 0.40615 for r3 = 0.5; p = 0.9 - 0.5/4 = 0.775;
    # w1 = 0.65; w2 = 1 - cos(pi/4) = 0.29289.
    np.testing.assert_allclose(
        power_exponent(100, T, np.array([1.0, 0.5]), 0.1, 0.9),
        [0.1 + 0.4 * math.sqrt(2), 0.1 + 0.8 * 0.38268343236509],
    )
    assert switch_probability(100, T, 0.9, 0.4) == pytest.approx(0.775)
    assert inertia_w1(100, T, 0.9, 0.4) == pytest.approx(0.65)
    assert inertia_w2(100, T) == pytest.approx(1 - math.sqrt(0.5))
    # t = T: a = 0.9 for r3 = 1; p = 0.4; w1 = 0.4; w2 = 1 + cos(3 pi / 2) = 1.
    assert power_exponent(T, T, np.array([1.0]), 0.1, 0.9)[0] == pytest.approx(0.9)
    assert switch_probability(T, T, 0.9, 0.4) == pytest.approx(0.4)
    assert inertia_w1(T, T, 0.9, 0.4) == pytest.approx(0.4)
    assert inertia_w2(T, T) == pytest.approx(1.0)


def test_hpsoboa_power_exponent_schedule():
    # a(t) = 0.1 - (0.1 - 0.3) sin((pi/2)(t/T)^2): 0.1, 0.1 + 0.2 sin(pi/8), 0.3.
    assert power_exponent_schedule(0, 200, 0.1, 0.3) == 0.1
    assert power_exponent_schedule(100, 200, 0.1, 0.3) == pytest.approx(0.1 + 0.2 * 0.38268343236509)
    assert power_exponent_schedule(200, 200, 0.1, 0.3) == pytest.approx(0.3)


def test_ipsoboa_moves_by_hand():
    one = np.array
    # Velocity: x = [2, 4], v = [1, -1], pbest = [1, 3], g = [0, 2], w1 = 0.5,
    # c1 = c2 = 0.5, r1 = [0.2, 0.4], r2 = [1, 0.5]:
    # [0.5, -0.5] + 0.5 [0.2, 0.4] [-1, -1] + 0.5 [1, 0.5] [-2, -2] = [-0.6, -1.2].
    V = ipsoboa_velocity(
        one([[2.0, 4.0]]), one([[1.0, -1.0]]), one([[1.0, 3.0]]), one([0.0, 2.0]),
        0.5, 0.5, 0.5, one([[0.2, 0.4]]), one([[1.0, 0.5]]),
    )
    np.testing.assert_allclose(V, [[-0.6, -1.2]])
    # Global: w1 = 0.8, r2 = 0.5, f = 0.5:
    # (0.5 [1, 3] - [2, 4]) + (0.5 [0, 2] - [2, 4]) = [-3.5, -5.5];
    # 0.8 [2, 4] + 0.5 [-3.5, -5.5] = [-0.15, 0.45].
    x, pbest, g = one([[2.0, 4.0]]), one([[1.0, 3.0]]), one([0.0, 2.0])
    out = ipsoboa_global_move(x, pbest, g, one([0.5]), 0.8, one([0.5]))
    np.testing.assert_allclose(out, [[-0.15, 0.45]], atol=1e-15)
    # Local, butterfly 0: w2 = 0.5, j = 1, k = 2, r2 = 0.5, f = 0.1, v = [0.1, -0.1]:
    # 0.5 [1, 1] + 0.1 (0.5 [2, 4] - [3, 9]) + v = [0.5, 0.5] + [-0.2, -0.7] + [0.1, -0.1].
    Vs = np.zeros_like(X3)
    Vs[0] = [0.1, -0.1]
    j, k = one([1, 0, 0]), one([2, 2, 1])
    out = ipsoboa_local_move(X3, j, k, one([0.1, 0.0, 0.0]), 0.5, one([0.5, 0.0, 0.0]), Vs)
    np.testing.assert_allclose(out[0], [0.4, -0.3])
    np.testing.assert_allclose(out[1:], 0.5 * X3[1:])  # f = 0, v = 0: only w2 x


# --------------------------------------------------------------------------- initialisations


def test_ipsoboa_initialisation_is_tent_plus_lens_opposites():
    N, T = 8, 5
    lb, ub = np.array([-5.0, 100.0, 0.0]), np.array([10.0, 200.0, 1.0])
    rec = Recorder(sphere_at([9.0, 190.0, 0.9]))
    opt = get_optimizer("ipsoboa", population=N, iterations=T)
    res = opt.minimize(rec, lb, ub, np.random.default_rng(4))
    first = rec.calls[0]
    assert first.shape == (2 * N, 3)
    assert res.curve[0] == rec.cost(first).min()  # the best of all 2N starts
    # Rows N.. are the clipped lens opposites of rows ..N, k = (1 + (1/T)^0.5)^10.
    k = (1 + (1 / T) ** 0.5) ** 10
    mid = (lb + ub) / 2
    np.testing.assert_allclose(first[N:], np.clip(mid + mid / k - first[:N] / k, lb, ub), rtol=1e-12)
    # Rows ..N follow the improved Tent recurrence: x_{i+1} - (2 min(x_i, 1 - x_i)) mod 1
    # is a rand/N term in [0, 1/N) (mod 1).
    x = (first[:N] - lb) / (ub - lb)
    step = np.mod(x[1:] - 2 * np.minimum(x[:-1], 1 - x[:-1]), 1.0)
    assert np.all((step < 1 / N + 1e-9) | (step > 1 - 1e-9))


def test_hpsoboa_initial_population_is_the_cubic_orbit_for_every_seed():
    N = 5
    lb, ub = np.zeros(4), np.full(4, 10.0)
    firsts = []
    for seed in (0, 1):
        rec = Recorder(sphere_at([7.0] * 4))
        opt = get_optimizer("hpsoboa", population=N, iterations=2)
        opt.minimize(rec, lb, ub, np.random.default_rng(seed))
        firsts.append(rec.calls[0])
    np.testing.assert_array_equal(firsts[0], firsts[1])
    np.testing.assert_allclose(firsts[0], 10 * cubic_sequence(0.315, 2.595, 4 * N).reshape(N, 4))


def test_iboa_scalars_come_from_one_logistic_orbit():
    opt = IBOA(population=3, iterations=2)
    chaos = opt._chaotic_scalars(3, 2)
    seq = logistic_sequence(0.33, 4.0, 18)
    assert chaos.shape == (2, 3, 3)  # (iteration, (r1, r2, e), butterfly)
    np.testing.assert_array_equal(chaos[0][:, 0], seq[0:3])  # butterfly 0 at t = 1
    np.testing.assert_array_equal(chaos[0][:, 2], seq[6:9])  # butterfly 2 at t = 1
    np.testing.assert_array_equal(chaos[1][:, 0], seq[9:12])  # butterfly 0 at t = 2
    assert chaos[0][0, 0] == pytest.approx(0.8844)


# --------------------------------------------------------------------------- shifted spheres
#
# Minimum over seeds 0-2 of curve[0] / cost, measured with the defaults
# (N = 30, T = 200) on a sphere whose optimum sits at 0.7 of each coordinate
# range of [-5, 10]^d (x* = 5.5): d = 10 | d = 30.
#   pso 3.9 | 3.3    boa 1.30 | 1.30    iboa 1.83 | 1.60
#   hpsoboa 6.9e6 | 10.7    hpsba 1.42 | 1.47    ipsoboa 221 | 616
# BOA, IBOA and HPSBA barely move off a shifted optimum in 200 iterations:
# their global move aims at r1 r2 g, i.e. between the origin and g (the bias
# table in docs/algorithms.md). The bounds below are about half the measured
# minimum (in log terms for the large ones), so a regression fails them.
MIN_FACTOR = {
    "pso": (2.0, 2.0),
    "boa": (1.12, 1.12),
    "iboa": (1.3, 1.25),
    "hpsoboa": (1e4, 4.0),
    "hpsba": (1.15, 1.2),
    "ipsoboa": (50.0, 100.0),
    "spso": (1e20, 1e20),  # N 500 x T 200 with damped inertia: 0 exactly (d = 10) or ~1e-32 of the start
}


@pytest.mark.parametrize("d", [10, 30])
@pytest.mark.parametrize("name", NAMES)
def test_shifted_sphere_improvement(name, d):
    lb, ub = np.full(d, -5.0), np.full(d, 10.0)
    cost = sphere_at(lb + 0.7 * (ub - lb))
    factors = [r.curve[0] / r.cost for r in (run(name, cost, lb, ub, s) for s in range(3))]
    assert min(factors) > MIN_FACTOR[name][d == 30], factors


# RMS distance to the optimum per coordinate, as a fraction of the range, d = 10,
# max over seeds 0-1, in three settings: (a) optimum at 0.7 of [-5, 10]; (b) the
# same box with the optimum at the origin; (c) box [100, 200], which does not
# contain the origin, optimum at 0.7. Measured:
#              (a)      (b)       (c)
#   pso       0.095    4.0e-5    0.095     translation invariant: (a) == (c)
#   boa       0.165    7.2e-6    0.177
#   iboa      0.139    7.1e-6    0.170
#   hpsoboa   8.4e-5   2.7e-28   2.3e-3
#   hpsba     0.158    0.043     0.187
#   ipsoboa   0.012    1.5e-37   0.099
#   spso      0        2.6e-44   0         (its own N 500 x T 200: exact)
# Every BOA-family algorithm is orders of magnitude more precise when the
# optimum is at the origin; IPSOBOA's error is ~8x larger when the box excludes
# the origin. Bounds: about twice the measured error (for the tiny origin
# errors, within two orders of magnitude).
MAX_ERROR = {
    "pso": (0.2, 1e-4, 0.2),
    "boa": (0.3, 2e-5, 0.35),
    "iboa": (0.3, 2e-5, 0.35),
    "hpsoboa": (2e-4, 1e-26, 5e-3),
    "hpsba": (0.3, 0.1, 0.35),
    "ipsoboa": (0.025, 1e-35, 0.2),
    "spso": (1e-12, 1e-30, 1e-12),
}
SETTINGS = [(-5.0, 10.0, 0.7), (-5.0, 10.0, 1.0 / 3.0), (100.0, 200.0, 0.7)]


@pytest.mark.parametrize("name", NAMES)
def test_origin_bias_measured(name):
    d = 10
    errors = []
    for lo, hi, frac in SETTINGS:
        lb, ub = np.full(d, lo), np.full(d, hi)
        o = lb + frac * (ub - lb)
        worst = max(
            np.sqrt(np.mean((run(name, sphere_at(o), lb, ub, s).x - o) ** 2)) / (hi - lo) for s in (0, 1)
        )
        errors.append(worst)
    for err, bound in zip(errors, MAX_ERROR[name]):
        assert err < bound, (name, errors)
    if name not in ("pso", "spso"):  # the BOA family finds an origin optimum far more precisely
        assert errors[1] < 0.5 * errors[0], errors
