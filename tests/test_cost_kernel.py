"""The compiled (C) path cost equals the numpy reference, term by term, and the scalar
arithmetic it was written to (numba's kernel before it) bit for bit.

``PathCost.terms`` (numpy) is the reference; ``PathCost.__call__`` and ``fast_terms`` use
the C kernel of the extension ``swarmpath._ckernel`` where it was built (``pip install``
compiles it). The two are independent implementations of docs/model.md §2 (array broadcasting
vs. one scalar loop per path), so agreement to rounding on random populations checks both.
Reproducibility needs more: :func:`scalar_path_terms` below is the kernel's loop in plain
Python floats (IEEE double, no fused multiply-add, the same libm ``sqrt``/``atan2``/``pow``),
and the C kernel must equal it in every bit, which a compiler that contracted ``a * b + c``
or reordered a sum would break.
"""

import math
import shutil
import sysconfig

import numpy as np
import pytest

import swarmpath
from swarmpath import _kernels
from swarmpath.cost import PathCost, kernel_available
from swarmpath.scenario import builtin_names, load_scenario

from helpers import scenario

requires_c = pytest.mark.skipif(not kernel_available(), reason="the C extension swarmpath._ckernel was not built")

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


def feasible_plan(scen, mission: int, iterations: int):
    """A short IPSOBOA plan, or where it finds no feasible path (helsinki: hundreds of
    buildings in a 45 m band) auto's plan: a path to perturb, either way."""
    r = swarmpath.plan(scen, algorithm="ipsoboa", seed=mission, iterations=iterations, mission=mission)
    return r if r.feasible else swarmpath.plan(scen, seed=mission, mission=mission)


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


@requires_c
@pytest.mark.parametrize("name", builtin_names())
def test_c_equals_numpy_on_builtin_scenarios(name):
    rng = np.random.default_rng(7)
    scen = load_scenario(name)
    for mission in range(len(scen.missions)):
        # a feasible path to perturb: a short IPSOBOA plan
        r = feasible_plan(scen, mission, iterations=100)
        assert r.feasible
        for n in (10, 3):
            cost = PathCost(scen, waypoints=n, mission=mission, backend="c")
            assert cost.backend == "c"
            X = populations(cost, rng, cost.encode(r.waypoints) if n == 10 else None)
            feasible = cost.terms(X).feasible
            assert not feasible.all()
            if n == 10:
                assert feasible.any()  # both kinds are compared
            assert_agree(cost, X)


@requires_c
def test_c_equals_numpy_on_every_branch():
    cost = PathCost(scenario(EDGE, goal=(100, 0, 50)), waypoints=4, backend="c")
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


def scalar_path_terms(cost: PathCost, X: np.ndarray, clearance_too: bool):
    """The C kernel's loop (``path_cost`` in _ckernel.c) in Python floats, same operation order."""
    out = np.empty((8, X.shape[0]))
    cyl = [(x, y, r, r_in, r_out, h, f) for (x, y), r, r_in, r_out, h, f in
           zip(cost.cyl_xy.tolist(), cost.cyl_r.tolist(), cost.r_in.tolist(), cost.r_out.tolist(), cost.h_count.tolist(),
               cost.f_count.tolist())]
    radar = [(*c, lo, hi) for c, lo, hi in zip(cost.radar_xyz.tolist(), cost.radar_rmin.tolist(), cost.radar_rmax.tolist())]
    w = cost.weights.tolist()
    for p, x in enumerate(X.tolist()):
        pts = [cost.start.tolist()] + [x[3 * i:3 * i + 3] for i in range(cost.n)] + [cost.goal.tolist()]
        f1 = t_cyl = v_cyl = radar_sum = f4 = 0.0
        clearance = math.inf
        collide = False
        prev_sx = prev_sy = prev_theta = 0.0
        for j in range(len(pts) - 1):
            (ax, ay, az), (bx, by, bz) = pts[j], pts[j + 1]
            sx, sy, sz = bx - ax, by - ay, bz - az
            f1 += math.sqrt(sx * sx + sy * sy + sz * sz)
            low, high = min(az, bz), max(az, bz)
            denom = sx * sx + sy * sy
            if not denom > 0.0:
                denom = 1.0
            for cx, cy, r, r_in, r_out, h, f in cyl:
                if not low < h or not high > f:
                    continue
                if not clearance_too and (cx < min(ax, bx) - r_out or cx > max(ax, bx) + r_out
                                          or cy < min(ay, by) - r_out or cy > max(ay, by) + r_out):
                    continue
                px, py = cx - ax, cy - ay
                t = min(max((px * sx + py * sy) / denom, 0.0), 1.0)
                dx, dy = px - t * sx, py - t * sy
                d = math.sqrt(dx * dx + dy * dy)
                if d <= r_out:
                    t_cyl += r_out - max(d, r_in)
                if d <= r_in:
                    collide = True
                    v_cyl += r_in - d
                clearance = min(clearance, d - r)
            if radar:
                denom3 = sx * sx + sy * sy + sz * sz
                if not denom3 > 0.0:
                    denom3 = 1.0
                for qx, qy, qz, r_min, r_max in radar:
                    px, py, pz = qx - ax, qy - ay, qz - az
                    t = min(max((px * sx + py * sy + pz * sz) / denom3, 0.0), 1.0)
                    dx, dy, dz = px - t * sx, py - t * sy, pz - t * sz
                    d = math.sqrt(dx * dx + dy * dy + dz * dz)
                    if d > r_max:
                        continue
                    radar_sum += math.pow(r_min / max(d, 1e-300), 4.0) if d >= r_min else 1.0
            theta = math.atan2(sz, math.sqrt(sx * sx + sy * sy))
            if j > 0:
                cross = abs(prev_sx * sy - prev_sy * sx)
                dot = 0.0 + prev_sx * sx + prev_sy * sy
                f4 += math.atan2(cross, dot) + abs(theta - prev_theta)
            prev_sx, prev_sy, prev_theta = sx, sy, theta
        f3 = v_alt = 0.0
        for pt in pts:
            f3 += abs(pt[2] - cost.h_mid)
            v_alt += max(cost.h_min - pt[2], 0.0) + max(pt[2] - cost.h_max, 0.0)
        threat = t_cyl + cost.radar_constant * radar_sum
        violation = v_cyl + v_alt
        ok = not collide and not v_alt > 0.0
        total = w[0] * f1 + w[1] * threat + w[2] * f3 + w[3] * f4
        if not ok:
            total = cost.penalty + total + 100.0 * violation
        out[:, p] = (total, f1, threat, f3, f4, violation, clearance, 1.0 if ok else 0.0)
    return out


# terrain: test_terrain.py; helsinki's buildings are polygons, which scalar_path_terms (cylinders) does not transcribe
FLAT = [n for n in builtin_names() if n not in ("spso", "helsinki") and not n.endswith("-terrain")]


@requires_c
@pytest.mark.parametrize("name", [*FLAT, "edge"])
def test_c_equals_its_scalar_arithmetic_bit_for_bit(name):
    rng = np.random.default_rng(11)
    scen = scenario(EDGE, goal=(100, 0, 50)) if name == "edge" else load_scenario(name)
    for mission in range(len(scen.missions)):
        r = feasible_plan(scen, mission, iterations=30)
        cost = PathCost(scen, waypoints=10, mission=mission, backend="c")
        X = populations(cost, rng, cost.encode(r.waypoints))
        assert 0 < cost.terms(X).feasible.sum() < X.shape[0]
        for clearance_too in (True, False):
            out = cost._compiled(X, clearance_too=clearance_too)
            assert out.tobytes() == scalar_path_terms(cost, X, clearance_too).tobytes()  # every bit, -0.0 and inf too


@requires_c
def test_c_kernel_refuses_bad_arrays():
    cost = PathCost("static-1", waypoints=3, backend="c")
    X = np.tile(cost.lb, (4, 1))
    cost._compiled(X)
    ends, cyl, radar, params = cost._kernel_args
    shapes = cost._shape_args
    kernel = _kernels.load()
    out = np.empty((8, 4))
    kernel.path_terms(X, ends, cyl, radar, params, out, True, *shapes)
    assert np.array_equal(out[0], cost.terms(X).total)  # the call itself works
    with pytest.raises(TypeError, match="X: expected a float64 array"):
        kernel.path_terms(X.astype(np.float32), ends, cyl, radar, params, out, True, *shapes)
    with pytest.raises(TypeError, match="X: expected a C-contiguous"):
        kernel.path_terms(np.asfortranarray(np.tile(cost.lb, (4, 1)) + 1.0), ends, cyl, radar, params, out, True,
                          *shapes)
    with pytest.raises(ValueError, match="out: \\(8, 4\\) expected"):
        kernel.path_terms(X, ends, cyl, radar, params, np.empty((8, 3)), True, *shapes)
    with pytest.raises(TypeError, match="out: expected a C-contiguous writable"):
        ro = np.empty((8, 4))
        ro.flags.writeable = False
        kernel.path_terms(X, ends, cyl, radar, params, ro, True, *shapes)
    with pytest.raises(ValueError, match="params"):
        kernel.path_terms(X, ends, cyl, radar, params[:5], out, True, *shapes)
    with pytest.raises(TypeError, match="takes 9 or 13 arguments"):
        kernel.path_terms(X, ends, cyl, radar, params, out, True)
    with pytest.raises(ValueError, match="prisms: a footprint's edges lie outside edges"):
        kernel.path_terms(X, ends, cyl, radar, params, out, True, np.array([[0, 0, 1, 1, 0, 1, 1, 2, 0, 3.0]]),
                          np.zeros((2, 4)))
    # what PathCost hands over: any float input, converted once
    assert np.array_equal(cost(np.asfortranarray(X)), cost(X)) and np.array_equal(cost(X.tolist()), cost(X))


def test_extension_is_built_where_there_is_a_compiler():
    # pip compiles the extension at install; only an install without a C compiler lacks it
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc}) on this machine")
    assert kernel_available(), "swarmpath._ckernel is missing: reinstall (pip install -e .) to compile it"


def test_backend_choice(monkeypatch):
    X = np.random.default_rng(0).random((5, 30)) * 100
    numpy_cost = PathCost("static-1", backend="numpy")
    assert numpy_cost.backend == "numpy"
    assert np.array_equal(numpy_cost(X), numpy_cost.terms(X).total)
    with pytest.raises(ValueError, match="backend"):
        PathCost("static-1", backend="fortran")
    monkeypatch.setenv("SWARMPATH_COST_BACKEND", "numba")
    with pytest.raises(swarmpath.errors.UserError, match="SWARMPATH_COST_BACKEND=numba: choose one of auto, numpy, c"):
        PathCost("static-1")
    monkeypatch.setenv("SWARMPATH_COST_BACKEND", "numpy")
    assert PathCost("static-1").backend == "numpy"
    monkeypatch.delenv("SWARMPATH_COST_BACKEND")
    assert PathCost("static-1").backend == ("c" if kernel_available() else "numpy")  # auto


def test_without_the_extension_numpy_is_used(monkeypatch):
    # what an install without a C compiler gets: auto falls back, "c" says what is missing
    monkeypatch.delenv("SWARMPATH_COST_BACKEND", raising=False)
    monkeypatch.setattr(_kernels, "_MODULE", False)
    cost = PathCost("static-2", waypoints=4)
    assert cost.backend == "numpy"
    X = np.random.default_rng(1).random((6, 12)) * 100
    assert np.array_equal(cost(X), cost.terms(X).total)
    with pytest.raises(ImportError, match="swarmpath._ckernel, which was not built"):
        PathCost("static-2", backend="c").backend
    from swarmpath.optimizers import ipsoboa

    calls = []
    numpy_velocity = ipsoboa.ipsoboa_velocity
    monkeypatch.setattr(ipsoboa, "ipsoboa_velocity", lambda *a: calls.append(1) or numpy_velocity(*a))
    r = swarmpath.plan("static-2", algorithm="ipsoboa", seed=3, iterations=20, waypoints=4)
    assert len(calls) == 20 and r.evaluations == 2 * 30 + 20 * 30  # IPSOBOA's numpy loop ran


@requires_c
def test_ctrl_c_during_the_kernel_is_a_keyboard_interrupt():
    # The C kernel runs microseconds per call and never checks signals itself: a Ctrl-C
    # is raised as KeyboardInterrupt right after the call returns, and nothing swallows it.
    import os
    import signal
    import threading
    import time

    cost = PathCost("static-1", waypoints=6, backend="c")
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
