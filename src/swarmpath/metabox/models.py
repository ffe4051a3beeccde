"""A user's own ``Model56.pkl``: MetaBox's standard-mode UAV instances (docs/metabox.md).

MetaBox's standard mode reads a pickled list of model dicts (one per instance, the dict its
generator returns: ``H`` the terrain, ``threats`` rows x, y, height, R, ``start`` and ``end``
(x, y, z), the bounds ``xmin`` .. ``zmax``, ``drone_size``, ``danger_dist``, ...). MetaBox
downloads it from its data hub at run time; neither MetaBox's package nor swarmpath ships it.
With ``SWARMPATH_METABOX_MODELS=FILE`` the names ``metabox-uav-standard-N`` are its instances.

The file is read with a restricted unpickler: only numpy arrays, numpy scalars and Python's
containers and numbers are rebuilt, so a pickle that is not MetaBox's models (or that would run
code) is refused with one line. Each terrain is written once to the cache folder as ``.npy``
with an index of the rest, keyed by the file's path, size and modification time.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import pickle
from pathlib import Path

import numpy as np

from swarmpath.errors import UserError

__all__ = ["ModelsError", "read_models", "check_model", "standard_text", "REQUIRED"]

REQUIRED = ("H", "threats", "start", "end", "xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "drone_size",
            "danger_dist")
"""The keys of a model dict that MetaBox's UAV problem reads."""

_ALLOWED = {
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    ("numpy", "ndarray"), ("numpy", "dtype"), ("numpy.core.numeric", "_frombuffer"),
    ("numpy._core.numeric", "_frombuffer"), ("builtins", "dict"), ("builtins", "list"), ("builtins", "tuple"),
    ("builtins", "float"), ("builtins", "int"), ("builtins", "complex"), ("builtins", "set"),
    ("builtins", "frozenset"), ("builtins", "bytearray"), ("_codecs", "encode"), ("collections", "OrderedDict"),
}


class ModelsError(UserError, ValueError):
    """The file is not MetaBox's UAV models; one line naming it."""


class _Refused(pickle.UnpicklingError):
    pass


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if (module, name) in _ALLOWED:
            return super().find_class(module, name)
        raise _Refused(f"it pickles {module}.{name}, which MetaBox's models do not hold")


def read_models(path: "str | Path") -> list:
    """The model dicts in ``path``, each checked and normalised (:func:`check_model`); one-line errors."""
    path = Path(path)
    label = path.name
    if not path.is_file():
        raise ModelsError(f"{path}: no such file (MetaBox's Model56.pkl)")
    try:
        with open(path, "rb") as f:
            data = _Unpickler(io.BufferedReader(f)).load()
    except _Refused as exc:
        raise ModelsError(f"{label}: not MetaBox's UAV models: {exc}") from None
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError, IndexError, ImportError, MemoryError,
            OSError) as exc:
        raise ModelsError(f"{label}: not a readable pickle ({type(exc).__name__}: {exc})") from None
    if isinstance(data, dict) and data and all(isinstance(k, int) for k in data):
        data = [data[k] for k in sorted(data)]
    if not isinstance(data, (list, tuple)) or not data:
        raise ModelsError(f"{label}: not MetaBox's UAV models: expected a list of model dicts, got "
                          f"{type(data).__name__}{'' if data else ' (empty)'}")
    return [check_model(m, f"{label}: model {i}") for i, m in enumerate(data)]


def _number(m: dict, key: str, where: str) -> float:
    v = m[key]
    if isinstance(v, np.ndarray) and v.size == 1:
        v = v.reshape(()).item()
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
        raise ModelsError(f"{where}: {key}: expected a finite number, got {v!r:.40}")
    return float(v)


def _point(m: dict, key: str, where: str) -> tuple:
    try:
        v = np.asarray(m[key], dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ModelsError(f"{where}: {key}: expected 3 numbers (x, y, z), got {m[key]!r:.40}") from None
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise ModelsError(f"{where}: {key}: expected 3 finite numbers (x, y, z), got shape {np.shape(m[key])}")
    return tuple(float(c) for c in v)


def check_model(m, where: str) -> dict:
    """One model dict as MetaBox's problem reads it, normalised: numbers as floats, ``start`` and
    ``end`` as 3-tuples, ``H`` a finite 2-D float array covering the bounds, ``threats`` ``(K, 4)``."""
    if not isinstance(m, dict):
        raise ModelsError(f"{where}: not MetaBox's UAV models: expected a dict, got {type(m).__name__}")
    missing = [k for k in REQUIRED if k not in m]
    if missing:
        raise ModelsError(f"{where}: not MetaBox's UAV models: missing {', '.join(missing)}")
    out = {k: _number(m, k, where) for k in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "drone_size",
                                             "danger_dist")}
    H = m["H"]
    if not isinstance(H, np.ndarray) or H.ndim != 2 or not np.issubdtype(H.dtype, np.number) or min(H.shape) < 2:
        raise ModelsError(f"{where}: H: expected a 2-D array of heights, got "
                          f"{getattr(H, 'shape', type(H).__name__)}")
    H = np.asarray(H, dtype=float)
    if not np.all(np.isfinite(H)):
        raise ModelsError(f"{where}: H: {int((~np.isfinite(H)).sum())} cells are not finite")
    rows, cols = H.shape
    if not (out["xmin"] >= 1 and out["ymin"] >= 1 and out["xmax"] <= cols and out["ymax"] <= rows
            and out["xmin"] < out["xmax"] and out["ymin"] < out["ymax"] and out["zmin"] < out["zmax"]):
        raise ModelsError(f"{where}: the bounds x [{out['xmin']:g}, {out['xmax']:g}], y [{out['ymin']:g}, "
                          f"{out['ymax']:g}], z [{out['zmin']:g}, {out['zmax']:g}] are empty or off the "
                          f"{rows} x {cols} map H (its node (i, j) at x = j + 1, y = i + 1)")
    threats = m["threats"]
    try:
        threats = np.asarray(threats, dtype=float)
    except (TypeError, ValueError):
        raise ModelsError(f"{where}: threats: expected rows of x, y, height, R") from None
    if threats.ndim != 2 or threats.shape[1] < 4 or not np.all(np.isfinite(threats[:, [0, 1, 3]])) \
            or np.any(threats[:, 3] <= 0):
        raise ModelsError(f"{where}: threats: expected rows of x, y, height, R > 0, got shape {threats.shape}")
    out.update(H=H, threats=threats, start=_point(m, "start", where), end=_point(m, "end", where))
    return out


def _cache_key(path: Path) -> str:
    st = path.stat()
    return hashlib.sha256(f"{path.resolve()}\0{st.st_size}\0{st.st_mtime_ns}".encode()).hexdigest()[:16]


def _cached(path: Path) -> "tuple[Path, list]":
    """The cache folder of ``path``'s terrains and its index (written on first use)."""
    from swarmpath.metabox.scenarios import _atomic_save, cache_dir

    folder = cache_dir() / f"standard-{_cache_key(path)}"
    index_file = folder / "index.json"
    if index_file.is_file():
        return folder, json.loads(index_file.read_text(encoding="utf-8"))
    models = read_models(path)
    index = []
    for i, m in enumerate(models):
        _atomic_save(folder / f"uav-{i:02d}.npy", m["H"])
        index.append({k: m[k] for k in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "drone_size",
                                        "danger_dist", "start", "end")}
                     | {"threats": m["threats"][:, :4].tolist()})
    tmp = index_file.with_name(f".index.{os.getpid()}.tmp")
    tmp.write_text(json.dumps({"source": path.name, "models": index}), encoding="utf-8")
    os.replace(tmp, index_file)
    return folder, {"source": path.name, "models": index}


def standard_text(models: "str | Path", index: int) -> str:
    """The TOML of ``metabox-uav-standard-INDEX``: instance ``index`` (0-based, MetaBox's id - 1) of
    the file ``models``."""
    from swarmpath.metabox.scenarios import STANDARD_PREFIX, scenario_text
    from swarmpath.scenario import ScenarioError

    path = Path(models).expanduser()
    name = f"{STANDARD_PREFIX}{index}"
    try:
        folder, data = _cached(path)
    except ModelsError as exc:
        raise ScenarioError(name, "", str(exc)) from None
    count = len(data["models"])
    if not 0 <= index < count:
        raise ScenarioError(name, "", f"{data['source']} has {count} instances: {STANDARD_PREFIX}0 .. "
                            f"{STANDARD_PREFIX}{count - 1}")
    m = data["models"][index]
    desc = (f"MetaBox's UAV instance {index} of {data['source']} (standard mode): {len(m['threats'])} threats, "
            "MetaBox's cost")
    return scenario_text(name, desc, ((m["xmin"], m["xmax"]), (m["ymin"], m["ymax"]), (m["zmin"], m["zmax"])),
                         m["start"], m["end"], m["threats"], folder / f"uav-{index:02d}.npy",
                         drone=(m["drone_size"], m["danger_dist"]))
