"""MetaBox's UAV instances as swarmpath scenarios (docs/metabox.md).

* ``metabox-uav-0`` .. ``metabox-uav-55``: MetaBox's custom mode (:mod:`swarmpath.metabox.generator`);
  each terrain is computed on first use (about a minute) and kept in the cache folder.
* ``metabox-uav-standard-0`` .. : the instances of a ``Model56.pkl`` (MetaBox's standard mode,
  downloaded by MetaBox from its data hub; it ships with neither MetaBox nor swarmpath), named by
  the environment variable ``SWARMPATH_METABOX_MODELS`` (:mod:`swarmpath.metabox.models`).

The cache folder is ``$SWARMPATH_CACHE/metabox-uav`` (default ``$XDG_CACHE_HOME/swarmpath``, else
``~/.cache/swarmpath``). A scenario's TOML names its map there by absolute path.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from swarmpath.metabox.generator import COUNT, MAP_SIZE, SEED, instance_draws

__all__ = [
    "PREFIX", "STANDARD_PREFIX", "MODELS_ENV", "names", "plannable", "cache_dir", "terrain_file",
    "scenario_text", "load", "TERRAIN_SHA256",
]

PREFIX = "metabox-uav-"
STANDARD_PREFIX = "metabox-uav-standard-"
MODELS_ENV = "SWARMPATH_METABOX_MODELS"
_NAME = re.compile(r"metabox-uav-(standard-)?(\d+)")

from swarmpath.metabox._digests import TERRAIN_SHA256  # noqa: E402  (a computed map that differs: a warning)


def names(count: int = COUNT) -> list[str]:
    """``metabox-uav-0`` .. ``metabox-uav-55``."""
    return [f"{PREFIX}{i}" for i in range(count)]


def plannable(count: int = COUNT) -> list[int]:
    """The custom-mode instances whose start and goal are both clear of the threats (all but 33 and 36:
    MetaBox checks only the start), from the draws alone."""
    out = []
    for i in range(count):
        inst = instance_draws(i)
        d = np.hypot(*(inst.center - np.asarray(inst.goal[:2])).T)
        if np.all(d > inst.radius + 1.0):  # the scenario's own rule: farther than D + R from every axis
            out.append(i)
    return out


def cache_dir() -> Path:
    """Where generated maps are kept (created on demand)."""
    root = os.environ.get("SWARMPATH_CACHE")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = Path(xdg) / "swarmpath" if xdg else Path.home() / ".cache" / "swarmpath"
    return Path(root) / "metabox-uav"


def _scenario_error(name: str, key: str, problem: str):
    from swarmpath.scenario import ScenarioError

    return ScenarioError(name, key, problem)


def _atomic_save(path: Path, array: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        np.save(f, np.ascontiguousarray(array, dtype=float))
    os.replace(tmp, path)


def _compute(index: int, path: str) -> None:
    _atomic_save(Path(path), instance_draws(index).heights())


def terrain_file(index: int) -> Path:
    """The cached ``.npy`` map of custom-mode instance ``index``, computed first if missing
    (5-10 s of CPU)."""
    instance_draws(index)  # range check
    path = cache_dir() / f"uav-{index:02d}.npy"
    if not path.is_file():
        _compute(index, str(path))
        _check_digest(index, path)
    return path


def prepare(indices, workers: "int | None" = None, progress=None) -> None:
    """Compute the missing maps of custom-mode ``indices``, ``workers`` child processes at a time
    (default: the CPU count); ``progress(message)`` is told of each one finished."""
    import time

    todo = [i for i in dict.fromkeys(int(i) for i in indices) if not (cache_dir() / f"uav-{i:02d}.npy").is_file()]
    workers = max(1, workers or os.cpu_count() or 1)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    running = {}
    t0 = time.monotonic()
    done = 0
    while todo or running:
        while todo and len(running) < workers:
            i = todo.pop(0)
            path = cache_dir() / f"uav-{i:02d}.npy"
            cmd = [sys.executable, "-c", "import sys; from swarmpath.metabox.scenarios import _compute; "
                   "_compute(int(sys.argv[1]), sys.argv[2])", str(i), str(path)]
            running[i] = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        for i, proc in list(running.items()):
            if proc.poll() is None:
                continue
            err = proc.stderr.read() if proc.stderr else ""
            del running[i]
            if proc.returncode != 0:
                for other in running.values():
                    other.kill()
                tail = (err.strip().splitlines() or ["no message"])[-1]
                raise RuntimeError(f"computing the terrain of {PREFIX}{i} failed: {tail}")
            _check_digest(i, cache_dir() / f"uav-{i:02d}.npy")
            done += 1
            if progress is not None:
                progress(f"terrain of {PREFIX}{i} computed ({done} done, {len(todo) + len(running)} to go, "
                         f"{time.monotonic() - t0:.0f} s)")
        time.sleep(0.2)


def _check_digest(index: int, path: Path) -> None:
    want = TERRAIN_SHA256.get(index)
    if want is None:
        return
    got = hashlib.sha256(np.ascontiguousarray(np.load(path), dtype=float).tobytes()).hexdigest()
    if got != want:
        from swarmpath.scenario import ScenarioWarning

        warnings.warn(ScenarioWarning(
            f"{PREFIX}{index}: the computed terrain is not bit for bit MetaBox's (SHA-256 {got[:12]}, "
            f"MetaBox's {want[:12]}); scipy's triangulation may differ in this install"), stacklevel=3)


# --------------------------------------------------------------------------- TOML


def _toml_number(v: float) -> str:
    v = float(v)
    return repr(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)


def _toml_path(p: Path) -> str:
    return '"' + p.resolve().as_posix().replace("\\", "\\\\").replace('"', '\\"') + '"'


def scenario_text(name: str, description: str, bounds, start, goal, threats, terrain: "Path | None",
                  drone=(1.0, 10.0), penalty: float = 1e4, model: str = "metabox") -> str:
    """The TOML of one instance: threats ``(K, >=4)`` rows (x, y, height, R) as infinitely tall
    no-fly zones, every z above the ground, MetaBox's cost (``terrain`` None: no map, for checks)."""
    (x0, x1), (y0, y1), (z0, z1) = bounds
    out = [f"name = \"{name}\"", f"description = \"{description}\"", "",
           "[bounds]", f"x = [{_toml_number(x0)}, {_toml_number(x1)}]",
           f"y = [{_toml_number(y0)}, {_toml_number(y1)}]",
           f"z = [{_toml_number(z0)}, {_toml_number(z1)}]      # above the ground", "",
           "[drone]", f"diameter = {_toml_number(drone[0])}", f"safety_distance = {_toml_number(drone[1])}", "",
           "[[missions]]", "start = [" + ", ".join(_toml_number(v) for v in start) + "]",
           "goal = [" + ", ".join(_toml_number(v) for v in goal) + "]", ""]
    for t in np.asarray(threats, dtype=float):
        out += ["[[no_fly_zones]]", f"center = [{_toml_number(t[0])}, {_toml_number(t[1])}]",
                f"radius = {_toml_number(t[3])}", ""]
    if terrain is not None:
        out += ["[terrain]", f"file = {_toml_path(terrain)}", "cell_size = 1.0", "origin = [1, 1]",
                "altitude_reference = \"ground\"",
                "ground_clearance = 0.0     # MetaBox asks only that a path stay above the ground", ""]
    out += ["[cost]", f"model = \"{model}\"", "weights = [5, 1, 10, 1]", f"infeasible_penalty = {penalty!r}", ""]
    return "\n".join(out)


def custom_text(index: int, with_terrain: bool = True) -> str:
    """The TOML of ``metabox-uav-INDEX`` (the map is computed first if it is not cached;
    ``with_terrain=False``: without the map)."""
    inst = instance_draws(index)
    path = terrain_file(index) if with_terrain else None
    desc = (f"MetaBox's UAV instance {index} (custom mode, RandomState({SEED})): {inst.radius.size} threats "
            f"on a {MAP_SIZE} x {MAP_SIZE} fractal terrain, MetaBox's cost")
    return scenario_text(f"{PREFIX}{index}", desc, ((1, MAP_SIZE), (1, MAP_SIZE), (100, 200)), inst.start,
                         inst.goal, inst.threats(), path)


# --------------------------------------------------------------------------- loading


def _parse(name: str, text: str):
    from swarmpath.scenario import ScenarioError, parse_scenario

    try:
        return parse_scenario(text, source=name)
    except ScenarioError as exc:
        if exc.key.startswith("missions[0].goal") and "inside" in exc.problem:
            raise _scenario_error(name, exc.key, exc.problem + " (MetaBox's generator checks only the start "
                                  "against the threats)") from None
        raise


@functools.lru_cache(maxsize=64)
def _load_cached(name: str, models: str):
    m = _NAME.fullmatch(name)
    if m is None:
        raise _scenario_error(name, "", f"not one of MetaBox's UAV instances: {PREFIX}0 .. {PREFIX}{COUNT - 1}"
                              f" (custom mode) or {STANDARD_PREFIX}N (a Model56.pkl, ${MODELS_ENV})")
    index = int(m.group(2))
    if m.group(1):
        if not models:
            raise _scenario_error(name, "", f"MetaBox's standard instances come from its Model56.pkl (a download "
                                  f"from its data hub, not shipped): set {MODELS_ENV}=FILE")
        from swarmpath.metabox.models import standard_text

        return _parse(name, standard_text(models, index))
    if not 0 <= index < COUNT:
        raise _scenario_error(name, "", f"MetaBox's UAV set has {COUNT} instances: {PREFIX}0 .. {PREFIX}{COUNT - 1}")
    _parse(name, custom_text(index, with_terrain=False))  # a goal inside a threat is refused before any map
    return _parse(name, custom_text(index))


def load(name: str):
    """The scenario ``name`` (``metabox-uav-N`` or ``metabox-uav-standard-N``), parsed once per process."""
    return _load_cached(str(name), os.environ.get(MODELS_ENV, ""))


def text(name: str) -> str:
    """The TOML text of ``name`` (``swarmpath scenarios show``)."""
    return load(name).to_toml()
