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
import json
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from swarmpath.metabox.generator import COUNT, MAP_SIZE, SEED, instance_draws

__all__ = [
    "PREFIX", "STANDARD_PREFIX", "MODELS_ENV", "is_metabox_name", "names", "cache_dir", "terrain_file",
    "scenario_text", "load", "TERRAIN_SHA256",
]

PREFIX = "metabox-uav-"
STANDARD_PREFIX = "metabox-uav-standard-"
MODELS_ENV = "SWARMPATH_METABOX_MODELS"
_NAME = re.compile(r"metabox-uav-(standard-)?(\d+)")

TERRAIN_SHA256 = {}
"""SHA-256 of each custom-mode terrain's float64 bytes, as MetaBox's own code computes it
(filled in below); a terrain that differs (another scipy's triangulation, say) is used with a warning."""


def is_metabox_name(name: str) -> bool:
    return bool(_NAME.fullmatch(str(name))) or str(name).startswith(PREFIX)


def names(count: int = COUNT) -> list[str]:
    """``metabox-uav-0`` .. ``metabox-uav-55``."""
    return [f"{PREFIX}{i}" for i in range(count)]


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


def _compute_in_child(index: int, path: Path) -> None:
    """Compute a terrain in a child process with one BLAS thread: scipy's barycentric transforms
    (thousands of tiny LAPACK calls) run tens of times slower with a multi-threaded OpenBLAS."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-c", "import sys; from swarmpath.metabox.scenarios import _compute; "
           "_compute(int(sys.argv[1]), sys.argv[2])", str(index), str(path)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0 or not path.is_file():
        tail = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"computing the terrain of {PREFIX}{index} failed: {tail}")


def _compute(index: int, path: str) -> None:
    _atomic_save(Path(path), instance_draws(index).heights())


def terrain_file(index: int, in_process: bool = False) -> Path:
    """The cached ``.npy`` map of custom-mode instance ``index``, computed first if missing."""
    instance_draws(index)  # range check
    path = cache_dir() / f"uav-{index:02d}.npy"
    if not path.is_file():
        if in_process:
            _compute(index, str(path))
        else:
            _compute_in_child(index, path)
        _check_digest(index, path)
    return path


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


def scenario_text(name: str, description: str, bounds, start, goal, threats, terrain: Path,
                  drone=(1.0, 10.0), penalty: float = 1e4, model: str = "metabox") -> str:
    """The TOML of one instance: threats ``(K, >=4)`` rows (x, y, height, R) as infinitely tall
    no-fly zones, every z above the ground, MetaBox's cost."""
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
    out += ["[terrain]", f"file = {_toml_path(terrain)}", "cell_size = 1.0", "origin = [1, 1]",
            "altitude_reference = \"ground\"",
            "ground_clearance = 0.0     # MetaBox asks only that a path stay above the ground", "",
            "[cost]", f"model = \"{model}\"", "weights = [5, 1, 10, 1]", f"infeasible_penalty = {penalty!r}", ""]
    return "\n".join(out)


def custom_text(index: int, in_process: bool = False) -> str:
    """The TOML of ``metabox-uav-INDEX`` (the map is computed first if it is not cached)."""
    inst = instance_draws(index)
    path = terrain_file(index, in_process=in_process)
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
    return _parse(name, custom_text(index))


def load(name: str):
    """The scenario ``name`` (``metabox-uav-N`` or ``metabox-uav-standard-N``), parsed once per process."""
    return _load_cached(str(name), os.environ.get(MODELS_ENV, ""))


def text(name: str) -> str:
    """The TOML text of ``name`` (``swarmpath scenarios show``)."""
    return load(name).to_toml()
