"""Scenarios: immutable description of the airspace, loaded from TOML (docs/model.md §1).

A scenario holds the search bounds (z is the allowed flight band), the drone's size
and safety distance, one mission (start, goal) per drone, static cylinders
(obstacles standing on the ground and no-fly zones over all altitudes), radars,
the cost weights, and, for dynamic scenarios, moving spheres and the local
planner's dynamics settings.

Every problem in a file is reported as ``FILE: key.path: what is wrong`` through
:class:`ScenarioError`, so the CLI can print one line and exit with status 2.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from swarmpath.airspace.volumes import KINDS, REFERENCES, Cylinder, Prism, normalise_parts
from swarmpath.errors import UserError
from swarmpath.geodesy import Origin, geodetic_to_local

__all__ = [
    "ScenarioError",
    "Bounds",
    "Drone",
    "Mission",
    "Cylinder",
    "Prism",
    "ScenarioWarning",
    "Radar",
    "MovingObstacle",
    "CostSettings",
    "Dynamics",
    "Fleet",
    "Origin",
    "Scenario",
    "builtin_names",
    "builtin_text",
    "load_scenario",
    "parse_scenario",
    "map_diagonal",
    "COST_MODELS",
]


MAX_COORDINATE = 1e7
"""Largest magnitude of a ``[bounds]`` coordinate or an altitude (m): 10,000 km, beyond any local ENU frame."""
MAX_COST_CONSTANT = 1e15
"""Largest radar constant T and infeasibility penalty P: far above any path cost, so sums stay finite."""
MAX_STEPS = 10**6
"""Most control periods in a flight (``dynamics.time_limit / dynamics.dt``)."""


class ScenarioWarning(UserWarning):
    """Something in a scenario that works but is probably not what was meant (a source with
    nothing inside the bounds, say); the CLI prints it as one ``warning:`` line."""


class ScenarioError(UserError, ValueError):
    """A scenario file or object is invalid. ``str(err)`` is one line: file, key path, problem."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {problem}")


# --------------------------------------------------------------------------- objects


@dataclass(frozen=True)
class Bounds:
    """Axis-aligned search box in metres; ``z`` is the flight band ``(h_min, h_max)``."""

    x: tuple[float, float]
    y: tuple[float, float]
    z: tuple[float, float]

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.x[0], self.y[0], self.z[0]], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.x[1], self.y[1], self.z[1]], dtype=float)

    def contains(self, p) -> bool:
        lo, hi = self.lower, self.upper
        p = np.asarray(p, dtype=float)
        return bool(np.all(p >= lo) and np.all(p <= hi))


@dataclass(frozen=True)
class Drone:
    diameter: float = 1.0  # D (m)
    safety_distance: float = 10.0  # C (m)


@dataclass(frozen=True)
class Mission:
    start: tuple[float, float, float]
    goal: tuple[float, float, float]


@dataclass(frozen=True)
class Radar:
    center: tuple[float, float, float]
    r_min: float
    r_max: float


@dataclass(frozen=True)
class MovingObstacle:
    """A sphere moving start -> goal -> start ... at constant ``speed`` (m/s)."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    radius: float = 20.0
    speed: float = 6.0

    def _phase(self, t):
        """Ends as arrays, segment length, ``t`` as an array and the distance travelled mod a
        round trip (``None`` for a sphere that stands still)."""
        a = np.asarray(self.start, dtype=float)
        b = np.asarray(self.goal, dtype=float)
        length = float(np.linalg.norm(b - a))
        t = np.asarray(t, dtype=float)
        if length == 0.0 or self.speed == 0.0:
            return a, b, length, t, None
        return a, b, length, t, np.mod(self.speed * t, 2.0 * length)

    def position(self, t):
        """Centre at time(s) ``t`` (s), shape ``(..., 3)``: a triangle wave along the segment."""
        a, b, length, t, s = self._phase(t)
        if s is None:
            return np.broadcast_to(a, t.shape + (3,)).copy()
        s = np.where(s > length, 2.0 * length - s, s)
        return a + (s / length)[..., None] * (b - a)

    def velocity(self, t):
        """Velocity (m/s) at time(s) ``t``, shape ``(..., 3)``."""
        a, b, length, t, s = self._phase(t)
        if s is None:
            return np.zeros(t.shape + (3,))
        sign = np.where(s > length, -1.0, 1.0)
        return sign[..., None] * (self.speed / length) * (b - a)


COST_MODELS = ("paper", "spso", "metabox", "metabox-corrected")
"""``[cost] model``: the paper's cost (docs/model.md §2, the default), SPSO's (§6) or MetaBox's UAV
cost as written and with its terrain term read at the right cell (§9)."""

_MODEL_SOURCE = {"spso": "SPSO's model, docs/model.md §6", "metabox": "MetaBox's model, docs/model.md §9",
                 "metabox-corrected": "MetaBox's model, docs/model.md §9"}

SPSO_WEIGHTS = (5.0, 1.0, 10.0, 1.0)
"""SPSO's b1..b4 (length, threat, altitude, smoothness), used as they are (not normalised)."""


@dataclass(frozen=True)
class CostSettings:
    """Weights c1..c4 (length, threat, altitude, smoothness), radar constant T, penalty P, and
    the cost model (``paper``, docs/model.md §2, or ``spso``, §6)."""

    weights: tuple[float, float, float, float] = (10.0, 18.0, 1.0, 5.0)
    radar_constant: float = 100.0
    infeasible_penalty: float = 1e4
    model: str = "paper"

    @property
    def normalised_weights(self) -> np.ndarray:
        w = np.asarray(self.weights, dtype=float)
        if not math.isfinite(sum(self.weights)):  # huge weights: scale first so the sum does not overflow
            w = w / w.max()
        return w / w.sum()

    @property
    def effective_weights(self) -> np.ndarray:
        """The weights the cost multiplies by: normalised to sum 1 (paper), as given (spso, metabox)."""
        if self.model != "paper":
            return np.asarray(self.weights, dtype=float)
        return self.normalised_weights


def _positive(v):
    return v > 0


def _within_max(v):
    return abs(v) <= MAX_COORDINATE


_WITHIN_MAX = f"must be within +-{MAX_COORDINATE:g} m"


def _non_negative(v):
    return v >= 0


@dataclass(frozen=True)
class Dynamics:
    """Drone limits and local-planner (DWA / IDWA) settings, docs/model.md §4.

    Every field can be set in the scenario's ``[dynamics]`` table; units in the comments.
    """

    dt: float = field(default=0.1, metadata={"check": _positive, "doc": "control period (s)"})
    v_min: float = field(default=0.0, metadata={"check": _non_negative, "doc": "minimum speed (m/s)"})
    v_max: float = field(default=15.0, metadata={"check": _positive, "doc": "maximum speed (m/s)"})
    yaw_rate_max: float = field(default=0.8, metadata={"check": _positive, "doc": "|w1| limit (rad/s)"})
    pitch_rate_max: float = field(default=0.5, metadata={"check": _positive, "doc": "|w2| limit (rad/s)"})
    gamma_max: float = field(default=0.5, metadata={"check": _positive, "doc": "|flight-path angle| limit (rad)"})
    accel_max: float = field(default=3.0, metadata={"check": _positive, "doc": "speed change limit (m/s^2)"})
    yaw_accel_max: float = field(default=1.5, metadata={"check": _positive, "doc": "yaw-rate change limit (rad/s^2)"})
    pitch_accel_max: float = field(default=1.0, metadata={"check": _positive, "doc": "pitch-rate change limit (rad/s^2)"})
    initial_speed: float = field(default=0.0, metadata={"check": _non_negative, "doc": "speed at the start (m/s)"})
    # -- local planner (DWA / IDWA), docs/dynamic.md
    window: tuple[int, int, int] = field(default=(7, 11, 7), metadata={"doc": "window grid: samples of (v, w1, w2)"})
    horizon: float = field(default=3.0, metadata={"check": _positive, "doc": "rollout horizon (s)"})
    alpha: float = field(default=1.0, metadata={"check": _non_negative, "doc": "heading weight"})
    beta: float = field(default=1.0, metadata={"check": _non_negative, "doc": "dist (clearance) weight"})
    gamma: float = field(default=1.0, metadata={"check": _non_negative, "doc": "vel (speed) weight"})
    delta: float = field(default=0.1, metadata={"check": _non_negative, "doc": "IDWA speed-change weight"})
    change_eps: float = field(default=0.1, metadata={"check": _positive, "doc": "eps in change = 1/(|dv| + eps) (m/s)"})
    mu: float = field(default=0.1, metadata={"check": _non_negative, "doc": "IDWA constant in the adaptive heading weight"})
    heading_adapt: str = field(
        default="sentence", metadata={"choices": ("sentence", "formula"), "doc": "IDWA heading-weight reading"}
    )
    detection_range: float = field(default=100.0, metadata={"check": _positive, "doc": "radius of the detection disk (m)"})
    lookahead: float = field(default=80.0, metadata={"check": _positive, "doc": "lookahead distance on the global path (m)"})
    clearance_cap: float = field(default=30.0, metadata={"check": _positive, "doc": "cap of the dist score (m)"})
    time_limit: float = field(default=300.0, metadata={"check": _positive, "doc": "simulation time limit (s)"})
    goal_tolerance: float = field(default=10.0, metadata={"check": _positive, "doc": "a drone this close to its goal lands (m)"})

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


DEFAULT_EPOCH = "2030-01-01T00:00:00Z"
"""``[fleet] epoch``: the UTC time of t = 0 a fleet plan's absolute times (4D volumes) are counted from."""
MAX_FLEET_TIME = 1e6
"""Largest ``[fleet]`` departure time or delay (s): about 11.6 days."""


@dataclass(frozen=True)
class Fleet:
    """The ``[fleet]`` table: how ``swarmpath plan --fleet`` times the missions together
    (docs/fleet.md). ``None`` is the default that depends on the rest of the scenario:
    ``separation`` 2 (D + C), ``speed`` 0.8 ``dynamics.v_max``; ``depart`` empty: every
    mission asks to leave at t = 0."""

    separation: "float | None" = None  # m between any two drones' centres, at every instant
    speed: "float | None" = None  # cruise speed (m/s) of the timed trajectories
    depart: tuple = ()  # requested departure time (s) of each mission, in mission order
    max_delay: float = 300.0  # s a drone's arrival may be later than flying its path at once
    epoch: str = DEFAULT_EPOCH  # RFC 3339 time of t = 0


@dataclass(frozen=True)
class Scenario:
    """An immutable scenario. Build one with :func:`load_scenario` or :func:`parse_scenario`."""

    name: str
    bounds: Bounds
    missions: tuple[Mission, ...]
    description: str = ""
    drone: Drone = Drone()
    obstacles: tuple = ()  # Cylinder | Prism (swarmpath.airspace.volumes)
    no_fly_zones: tuple = ()
    radars: tuple[Radar, ...] = ()
    cost: CostSettings = CostSettings()
    moving_obstacles: tuple[MovingObstacle, ...] = ()
    dynamics: Dynamics = Dynamics()
    fleet: Fleet = Fleet()  # [fleet]: the missions planned together (docs/fleet.md)
    origin: "Origin | None" = None  # geodetic origin of the ENU frame (WGS-84), if the scenario has one
    terrain: "Terrain | None" = None  # the ground under the scenario (docs/model.md §7), if it has one
    sources: tuple = ()  # the [[sources]] tables, as (key, value) pairs (their volumes are in obstacles / no_fly_zones)
    source: str = field(default="<scenario>", compare=False)  # where it was loaded from, for messages

    @property
    def altitude_reference(self) -> str:
        """``ground`` (z above the terrain) or ``origin`` (ENU z): docs/model.md §7.2."""
        return self.terrain.altitude_reference if self.terrain is not None else "origin"

    @property
    def ground_clearance(self) -> float:
        """Margin above the terrain besides the drone's diameter (default the safety distance C)."""
        if self.terrain is not None and self.terrain.ground_clearance is not None:
            return self.terrain.ground_clearance
        return self.drone.safety_distance

    def ground(self, x, y) -> np.ndarray:
        """The terrain height (ENU z) at ``(x, y)``; 0 without terrain."""
        if self.terrain is None:
            return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)
        return self.terrain.height(x, y)

    def enu(self, p) -> np.ndarray:
        """A position ``(x, y, z)`` given in the scenario's altitude reference (a mission's start,
        a radar's centre) in ENU: ``(x, y, z + ground)`` above the ground, else as given."""
        x, y, z = (float(v) for v in p)
        return np.array([x, y, z + float(self.ground(x, y)) if self.altitude_reference == "ground" else z + 0.0])

    @property
    def volumes(self) -> tuple:
        """Obstacles and no-fly zones together, circles and polygons (the threat term treats
        them alike)."""
        return self.obstacles + self.no_fly_zones

    @property
    def cylinders(self) -> tuple[Cylinder, ...]:
        """The circular volumes (obstacles first, then no-fly zones)."""
        return tuple(v for v in self.volumes if isinstance(v, Cylinder))

    @property
    def prisms(self) -> tuple[Prism, ...]:
        """The polygon volumes (obstacles first, then no-fly zones)."""
        return tuple(v for v in self.volumes if isinstance(v, Prism))

    def volume_label(self, volume) -> str:
        """How messages name a volume: ``obstacles[3]``, or its source, identifier and name."""
        for group in ("obstacles", "no_fly_zones"):
            for k, v in enumerate(getattr(self, group)):
                if v is volume:
                    return volume.describe(f"{group}[{k}]")
        return volume.describe()

    def vertical_extent(self, volume, frame: str = "enu") -> tuple[float, float]:
        """``(floor, ceiling)`` of a volume as heights in ``frame``: ``"enu"`` (ENU z) or
        ``"decision"`` (the scenario's altitude reference, the decision vector's z).

        Over terrain a height above the ground becomes a height above the origin with the
        ground at a circle's axis (docs/model.md §2.3); for a polygon, with the lowest ground
        under its footprint for the floor and the highest for the ceiling (the volume then
        never looks smaller than it is). ``-inf`` / ``inf`` stay as they are.
        """
        floor, ceiling = volume.floor, volume.ceiling
        t = self.terrain
        ref = volume.reference or self.altitude_reference
        target = "origin" if frame == "enu" else self.altitude_reference
        if t is None or ref == target:
            return floor, ceiling
        if isinstance(volume, Cylinder):
            lo = hi = float(t.height(volume.center[0], volume.center[1]))
        else:
            x0, y0, x1, y1 = volume.bbox
            lo, hi = t.min_over(x0, x1, y0, y1), t.max_over(x0, x1, y0, y1)
        if ref == "ground":  # -> above the origin
            return floor + lo, ceiling + hi
        return floor - hi, ceiling - lo  # above the origin -> above the ground

    @property
    def is_dynamic(self) -> bool:
        return bool(self.moving_obstacles)

    def replace(self, **changes) -> "Scenario":
        """A validated copy with some fields changed."""
        new = dataclasses.replace(self, **changes)
        _check_semantics(new)
        return new

    def to_toml(self) -> str:
        """The scenario as TOML text that :func:`parse_scenario` reads back to an equal object."""
        return _to_toml(self)


# --------------------------------------------------------------------------- built-ins

# Package data beside this file (the package is always installed as files, never zipped):
# a plain path, as importlib.resources costs ~7 ms to import and resolve on every start.
_BUILTIN_DIR = Path(__file__).with_name("scenarios")


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with the package."""
    root = _BUILTIN_DIR
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str, absolute_paths: bool = False) -> str:
    """The TOML text of a built-in scenario.

    ``absolute_paths``: a ``[terrain]`` map (package data, relative to the built-ins' folder)
    given by its absolute path, so a copy of the text works from any folder.
    """
    if name.startswith("metabox-uav-"):  # MetaBox's instances, generated (docs/metabox.md)
        from swarmpath.metabox.scenarios import text

        return text(name)
    if name not in builtin_names():
        raise ScenarioError(
            name, "", f"no such built-in scenario; choose from {', '.join(builtin_names())}"
        )
    text = (_BUILTIN_DIR / f"{name}.toml").read_text(encoding="utf-8")
    if absolute_paths:
        import re

        def absolute(m):
            path = (_BUILTIN_DIR / m.group(2)).resolve().as_posix()
            return m.group(1) + '"' + path.replace("\\", "\\\\").replace('"', '\\"') + '"'

        text = re.sub(r'^(file\s*=\s*)"([^"]+)"', absolute, text, flags=re.M)
    return text


@functools.lru_cache(maxsize=None)
def _builtin_set() -> frozenset:
    return frozenset(builtin_names())


@functools.lru_cache(maxsize=None)
def _builtin_scenario(name: str) -> Scenario:
    # Parsed once per process (a Scenario is immutable): saves a TOML parse per plan().
    return parse_scenario(builtin_text(name), source=name, base=_BUILTIN_DIR)


def load_scenario(spec: "str | Path | Scenario") -> Scenario:
    """A scenario from a built-in name, a TOML path, or a :class:`Scenario` (returned as is)."""
    if isinstance(spec, Scenario):
        return spec
    text_spec = str(spec)
    if not isinstance(spec, Path) and text_spec in _builtin_set():
        return _builtin_scenario(text_spec)
    if not isinstance(spec, Path) and text_spec.startswith("metabox-uav-"):  # generated on demand (docs/metabox.md)
        from swarmpath.metabox.scenarios import load

        return load(text_spec)
    path = Path(spec)
    if not path.exists():
        if path.suffix == "" and "/" not in text_spec:
            raise ScenarioError(
                text_spec,
                "",
                f"not a built-in scenario or a file; built-ins are {', '.join(builtin_names())}",
            )
        raise ScenarioError(text_spec, "", "no such file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(text_spec, "", f"cannot read: {exc}") from None
    return parse_scenario(text, source=text_spec, base=path.parent)


def parse_scenario(text: str, source: str = "<scenario>", base: "str | Path | None" = None) -> Scenario:
    """Parse and validate scenario TOML text; errors name ``source`` and the key path.

    ``base``: the folder a relative ``terrain.file`` is read from (the scenario file's;
    default the current directory).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, "", f"malformed TOML: {exc}") from None
    return _Reader(source, None if base is None else Path(base)).scenario(data)


# --------------------------------------------------------------------------- parsing


class _Reader:
    def __init__(self, source: str, base: "Path | None" = None) -> None:
        self.source = source
        self.base = base

    def fail(self, key: str, problem: str):
        raise ScenarioError(self.source, key, problem)

    # -- primitive readers
    def table(self, data: dict, key: str, allowed: set[str], required: set[str] = frozenset()):
        if not isinstance(data, dict):
            self.fail(key, f"expected a table, got {_type(data)}")
        for k in data:
            if k not in allowed:
                self.fail(_join(key, k), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for k in sorted(required):
            if k not in data:
                self.fail(_join(key, k), "missing required key")
        return data

    def number(self, value, key: str, check=None, what: str = "") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number, got {_type(value)}")
        v = float(value)
        if not math.isfinite(v):
            self.fail(key, f"must be finite, got {value}")
        if check is not None and not check(v):
            self.fail(key, f"{what}, got {_fmt(v)}")
        return v

    def vector(self, value, key: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, list):
            self.fail(key, f"expected a list of {n} numbers, got {_type(value)}")
        if len(value) != n:
            self.fail(key, f"expected {n} numbers, got {len(value)}")
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def string(self, value, key: str) -> str:
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_type(value)}")
        return value

    def array_of_tables(self, data: dict, key: str) -> list:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.fail(key, "expected an array of tables ([[" + key + "]])")
        return value

    # -- geodetic positions (an [origin] table plus {lat, lon[, alt]} inline tables)
    origin = None

    def origin_table(self, data) -> Origin:
        self.table(data, "origin", {"lat", "lon", "alt"}, {"lat", "lon"})
        lat = self.number(data["lat"], "origin.lat", lambda v: -90 <= v <= 90, "must be within [-90, 90]")
        lon = self.number(data["lon"], "origin.lon", lambda v: -180 <= v <= 180, "must be within [-180, 180]")
        alt = self.number(data.get("alt", 0.0), "origin.alt", _within_max, _WITHIN_MAX)
        return Origin(lat, lon, alt)

    def position(self, value, key: str, n: int) -> tuple[float, ...]:
        """``n`` ENU numbers, or ``{lat, lon}`` (+ ``alt``, absolute like origin.alt, when n = 3)."""
        if not isinstance(value, dict):
            return self.vector(value, key, n)
        allowed = {"lat", "lon", "alt"} if n == 3 else {"lat", "lon"}
        self.table(value, key, allowed, allowed)
        if self.origin is None:
            self.fail(key, "a geodetic position (lat, lon) needs an [origin] table")
        lat = self.number(value["lat"], f"{key}.lat", lambda v: -90 <= v <= 90, "must be within [-90, 90]")
        lon = self.number(value["lon"], f"{key}.lon", lambda v: -180 <= v <= 180, "must be within [-180, 180]")
        alt = self.number(value["alt"], f"{key}.alt", _within_max, _WITHIN_MAX) if n == 3 else None
        xyz = geodetic_to_local(self.origin, lat, lon, alt)
        return tuple(float(v) for v in xyz[:n])

    # -- sections
    def scenario(self, data: dict) -> Scenario:
        self.table(
            data,
            "",
            {
                "name", "description", "bounds", "drone", "missions", "obstacles",
                "no_fly_zones", "radars", "cost", "moving_obstacles", "dynamics", "origin", "terrain",
                "sources", "fleet",
            },
            {"bounds", "missions"},
        )
        self.origin = self.origin_table(data["origin"]) if "origin" in data else None
        name = self.string(data.get("name", Path(self.source).stem), "name")
        description = self.string(data.get("description", ""), "description")
        bounds = self.bounds(data["bounds"])
        drone = self.drone(data.get("drone", {}))
        missions = tuple(
            self.mission(m, f"missions[{i}]") for i, m in enumerate(self.array_of_tables(data, "missions"))
        )
        if not missions:
            self.fail("missions", "at least one mission is required")
        obstacles = tuple(
            self.volume(o, f"obstacles[{i}]", "obstacle")
            for i, o in enumerate(self.array_of_tables(data, "obstacles"))
        )
        zones = tuple(
            self.volume(o, f"no_fly_zones[{i}]", "no_fly_zone")
            for i, o in enumerate(self.array_of_tables(data, "no_fly_zones"))
        )
        sources, imported = self.sources(self.array_of_tables(data, "sources"), bounds, drone)
        obstacles += tuple(v for v in imported if v.kind == "obstacle")
        zones += tuple(v for v in imported if v.kind == "no_fly_zone")
        radars = tuple(self.radar(r, f"radars[{i}]") for i, r in enumerate(self.array_of_tables(data, "radars")))
        cost = self.cost(data.get("cost", {}))
        moving = tuple(
            self.moving(m, f"moving_obstacles[{i}]")
            for i, m in enumerate(self.array_of_tables(data, "moving_obstacles"))
        )
        dynamics = self.dynamics(data.get("dynamics", {}))
        fleet = self.fleet(data.get("fleet", {}))
        terrain = self.terrain(data["terrain"], bounds) if "terrain" in data else None
        scenario = Scenario(
            name=name, description=description, bounds=bounds, drone=drone, missions=missions,
            obstacles=obstacles, no_fly_zones=zones, radars=radars, cost=cost,
            moving_obstacles=moving, dynamics=dynamics, fleet=fleet, origin=self.origin, terrain=terrain, sources=sources,
            source=self.source,
        )
        _check_semantics(scenario)
        return scenario

    def bounds(self, data) -> Bounds:
        self.table(data, "bounds", {"x", "y", "z"}, {"x", "y", "z"})
        axes = {}
        for ax in "xyz":
            lo, hi = self.vector(data[ax], f"bounds.{ax}", 2)
            if not lo < hi:
                self.fail(f"bounds.{ax}", f"empty range: lower {_fmt(lo)} must be below upper {_fmt(hi)}")
            axes[ax] = (lo, hi)
        return Bounds(**axes)

    def drone(self, data) -> Drone:
        self.table(data, "drone", {"diameter", "safety_distance"})
        d = Drone()
        return Drone(
            diameter=self.number(data.get("diameter", d.diameter), "drone.diameter", _positive, "must be > 0"),
            safety_distance=self.number(
                data.get("safety_distance", d.safety_distance), "drone.safety_distance", _non_negative, "must be >= 0"
            ),
        )

    def mission(self, data, key) -> Mission:
        self.table(data, key, {"start", "goal"}, {"start", "goal"})
        return Mission(start=self.position(data["start"], f"{key}.start", 3),
                       goal=self.position(data["goal"], f"{key}.goal", 3))

    def volume(self, data, key, kind):
        """A circle (``center``, ``radius``) or a polygon (``polygon``) with its vertical extent:
        ``floor``, and ``height`` (obstacles, required) or ``ceiling`` (no-fly zones, optional)."""
        top = "height" if kind == "obstacle" else "ceiling"
        common = {top, "floor", "altitude_reference", "name", "id"}
        if "polygon" in data:
            self.table(data, key, {"polygon"} | common, {"polygon"} | ({top} if kind == "obstacle" else set()))
        else:
            self.table(data, key, {"center", "radius"} | common,
                       {"center", "radius"} | ({top} if kind == "obstacle" else set()))
        ceiling = math.inf
        if top in data:
            ceiling = self.number(data[top], f"{key}.{top}", _positive if kind == "obstacle" else _within_max,
                                  "must be > 0" if kind == "obstacle" else _WITHIN_MAX)
        floor = -math.inf
        if "floor" in data:
            floor = self.number(data["floor"], f"{key}.floor", _within_max, _WITHIN_MAX)
            if not floor < ceiling:
                self.fail(f"{key}.floor", f"must be below the {top} ({_fmt(ceiling)}), got {_fmt(floor)}")
        reference = None
        if "altitude_reference" in data:
            reference = self.string(data["altitude_reference"], f"{key}.altitude_reference")
            if reference not in REFERENCES:
                self.fail(f"{key}.altitude_reference", f"must be one of {', '.join(REFERENCES)}, got {reference!r}")
        name = self.string(data.get("name", ""), f"{key}.name")
        identifier = self.string(data.get("id", ""), f"{key}.id")
        extra = dict(kind=kind, floor=floor, reference=reference, name=name, identifier=identifier)
        if "polygon" in data:
            parts = self.polygon(data["polygon"], f"{key}.polygon")
            return Prism(parts=parts, ceiling=ceiling, **extra)
        center = self.position(data["center"], f"{key}.center", 2)
        radius = self.number(data["radius"], f"{key}.radius", _positive, "must be > 0")
        return Cylinder(center=center, radius=radius, height=ceiling, **extra)

    def polygon(self, value, key: str) -> tuple:
        """``[[x, y], ...]`` (one ring), ``[ring, hole, ...]`` or ``[[ring, hole, ...], ...]``
        (several parts); a vertex is ``[x, y]`` (ENU m) or ``{lat, lon}`` (with ``[origin]``)."""

        def is_point(v):
            return isinstance(v, dict) or (isinstance(v, list) and len(v) > 0
                                           and not isinstance(v[0], (list, dict)))

        def depth(v):
            if is_point(v):
                return 0
            if not isinstance(v, list) or not v:
                self.fail(key, "expected a list of [x, y] vertices (or of rings, or of parts)")
            return 1 + depth(v[0])

        d = depth(value)
        if d == 1:
            parts, keys = [[value]], [[key]]
        elif d == 2:
            parts, keys = [value], [[f"{key}[{r}]" for r in range(len(value))]]
        elif d == 3:
            parts = value
            keys = [[f"{key}[{p}][{r}]" for r in range(len(part))] for p, part in enumerate(value)]
        else:
            self.fail(key, "expected a list of [x, y] vertices, of rings, or of parts (lists of rings)")
        rings = []
        for part, part_keys in zip(parts, keys):
            if not isinstance(part, list) or not part:
                self.fail(part_keys[0] if part_keys else key, "expected a list of rings")
            rings.append([self.ring(ring, k) for ring, k in zip(part, part_keys)])
        for part, part_keys in zip(rings, keys):
            for ring, k in zip(part, part_keys):
                distinct = len(set(ring))
                if distinct < 3:
                    self.fail(k, f"a ring needs at least 3 distinct vertices, got {distinct}")
        problem = polygon_problem(Prism(parts=tuple(tuple(tuple(r) for r in part) for part in rings)))
        if problem:
            self.fail(key, problem)
        try:
            return normalise_parts(rings)
        except ValueError as exc:
            self.fail(key, str(exc))

    def ring(self, value, key: str) -> list:
        if not isinstance(value, list) or not all(isinstance(v, (list, dict)) for v in value):
            self.fail(key, "expected a list of vertices, each [x, y] or {lat, lon}")
        if any(isinstance(v, dict) for v in value):
            if self.origin is None:
                self.fail(key, "a geodetic vertex (lat, lon) needs an [origin] table")
            lat, lon = [], []
            for i, v in enumerate(value):
                if not isinstance(v, dict):
                    self.fail(f"{key}[{i}]", "mix of [x, y] and {lat, lon} vertices in one ring")
                self.table(v, f"{key}[{i}]", {"lat", "lon"}, {"lat", "lon"})
                lat.append(self.number(v["lat"], f"{key}[{i}].lat", lambda x: -90 <= x <= 90, "must be within [-90, 90]"))
                lon.append(self.number(v["lon"], f"{key}[{i}].lon", lambda x: -180 <= x <= 180,
                                       "must be within [-180, 180]"))
            xyz = geodetic_to_local(self.origin, np.array(lat), np.array(lon), None)
            return [(float(x), float(y)) for x, y in xyz[:, :2]]
        pts = []
        for i, v in enumerate(value):
            x, y = self.vector(v, f"{key}[{i}]", 2)
            for ax, c in zip("xy", (x, y)):
                if abs(c) > MAX_COORDINATE:
                    self.fail(f"{key}[{i}]", f"{ax} {_WITHIN_MAX}, got {_fmt(c)}")
            pts.append((x, y))
        return pts

    def sources(self, tables, bounds: Bounds, drone: Drone):
        """The ``[[sources]]`` tables: their specs (for writing back) and their volumes."""
        if not tables:
            return (), ()
        from swarmpath.airspace.sources import SourceError, load_source

        specs, volumes = [], []
        for i, spec in enumerate(tables):
            key = f"sources[{i}]"
            try:
                found, notes = load_source(spec, key, base=self.base, origin=self.origin, bounds=bounds,
                                           margin=drone.diameter + drone.safety_distance)
            except SourceError as exc:
                self.fail(exc.key, exc.problem)
            import warnings

            for note in notes:
                warnings.warn(ScenarioWarning(f"{self.source}: {key}: {note}"), stacklevel=2)
            volumes.extend(found)
            written = dict(spec)  # the file by its absolute path, so a copy of the scenario reads it from anywhere
            written["file"] = (Path(self.base or ".") / spec["file"]).resolve().as_posix()
            specs.append(tuple(sorted((k, _freeze(v)) for k, v in written.items())))
        return tuple(specs), tuple(volumes)

    def radar(self, data, key) -> Radar:
        self.table(data, key, {"center", "r_min", "r_max"}, {"center", "r_min", "r_max"})
        center = self.position(data["center"], f"{key}.center", 3)
        r_min = self.number(data["r_min"], f"{key}.r_min", _positive, "must be > 0")
        r_max = self.number(data["r_max"], f"{key}.r_max", _positive, "must be > 0")
        if not r_min < r_max:
            self.fail(f"{key}.r_min", f"r_min ({_fmt(r_min)}) must be below r_max ({_fmt(r_max)})")
        return Radar(center=center, r_min=r_min, r_max=r_max)

    def terrain(self, data, bounds: Bounds):
        self.table(data, "terrain", {"file", "cell_size", "origin", "altitude_reference", "ground_clearance"},
                   {"file"})
        file = self.string(data["file"], "terrain.file")
        if not file:
            self.fail("terrain.file", "must not be empty")
        cell = origin = None
        if "cell_size" in data:
            cell = self.number(data["cell_size"], "terrain.cell_size", _positive, "must be > 0")
        if "origin" in data:
            origin = self.vector(data["origin"], "terrain.origin", 2)
            for i, v in enumerate(origin):
                if abs(v) > MAX_COORDINATE:
                    self.fail(f"terrain.origin[{i}]", f"{_WITHIN_MAX}, got {_fmt(v)}")
        from swarmpath.terrain import REFERENCES, TerrainError, load_terrain

        reference = self.string(data.get("altitude_reference", "ground"), "terrain.altitude_reference")
        if reference not in REFERENCES:
            self.fail("terrain.altitude_reference", f"must be one of {', '.join(REFERENCES)}, got {reference!r}")
        clearance = None
        if "ground_clearance" in data:
            clearance = self.number(data["ground_clearance"], "terrain.ground_clearance", _non_negative,
                                    "must be >= 0")
            if clearance > map_diagonal(bounds):
                self.fail("terrain.ground_clearance", f"must be at most the map's diagonal "
                          f"({_fmt(map_diagonal(bounds))} m), got {_fmt(clearance)}")
        try:
            return load_terrain(file, self.base, cell_size=cell, origin=origin, scenario_origin=self.origin,
                                bounds=bounds, altitude_reference=reference, ground_clearance=clearance)
        except TerrainError as exc:
            self.fail(exc.key, exc.problem)

    def cost(self, data) -> CostSettings:
        self.table(data, "cost", {"weights", "radar_constant", "infeasible_penalty", "model"})
        model = self.string(data.get("model", "paper"), "cost.model")
        if model not in COST_MODELS:
            self.fail("cost.model", f"must be one of {', '.join(COST_MODELS)}, got {model!r}")
        d = CostSettings()
        weights = SPSO_WEIGHTS if model != "paper" else d.weights  # MetaBox's b1..b4 are SPSO's
        if "weights" in data:
            weights = self.vector(data["weights"], "cost.weights", 4)
            for i, w in enumerate(weights):
                if w < 0:
                    self.fail(f"cost.weights[{i}]", f"must be >= 0, got {_fmt(w)}")
            if sum(weights) <= 0:
                self.fail("cost.weights", "at least one weight must be > 0")
        return CostSettings(
            weights=tuple(weights),
            radar_constant=self.number(
                data.get("radar_constant", d.radar_constant), "cost.radar_constant", _non_negative, "must be >= 0"
            ),
            infeasible_penalty=self.number(
                data.get("infeasible_penalty", d.infeasible_penalty),
                "cost.infeasible_penalty",
                _non_negative,
                "must be >= 0",
            ),
            model=model,
        )

    def moving(self, data, key) -> MovingObstacle:
        self.table(data, key, {"start", "goal", "radius", "speed"}, {"start", "goal"})
        d = MovingObstacle(start=(0, 0, 0), goal=(0, 0, 0))
        return MovingObstacle(
            start=self.position(data["start"], f"{key}.start", 3),
            goal=self.position(data["goal"], f"{key}.goal", 3),
            radius=self.number(data.get("radius", d.radius), f"{key}.radius", _positive, "must be > 0"),
            speed=self.number(data.get("speed", d.speed), f"{key}.speed", _non_negative, "must be >= 0"),
        )

    def fleet(self, data) -> Fleet:
        """The ``[fleet]`` table's own checks (those against other tables: ``_check_fleet``)."""
        self.table(data, "fleet", {"separation", "speed", "depart", "max_delay", "epoch"})
        values = {}
        if "separation" in data:
            values["separation"] = self.number(data["separation"], "fleet.separation", _positive, "must be > 0")
        if "speed" in data:
            values["speed"] = self.number(data["speed"], "fleet.speed", _positive, "must be > 0")
        within = (lambda v: 0 <= v <= MAX_FLEET_TIME)
        span = f"must be within [0, {MAX_FLEET_TIME:g}] s"
        if "depart" in data:
            if not isinstance(data["depart"], list):
                self.fail("fleet.depart", f"expected a list of departure times (s), one per mission, got "
                          f"{_type(data['depart'])}")
            values["depart"] = tuple(self.number(v, f"fleet.depart[{i}]", within, span)
                                     for i, v in enumerate(data["depart"]))
        if "max_delay" in data:
            values["max_delay"] = self.number(data["max_delay"], "fleet.max_delay", within, span)
        if "epoch" in data:
            values["epoch"] = self.string(data["epoch"], "fleet.epoch")
            if parse_epoch(values["epoch"]) is None:
                self.fail("fleet.epoch", f"expected an RFC 3339 time with its offset, such as "
                          f"{DEFAULT_EPOCH!r}, got {values['epoch']!r}")
        return Fleet(**values)

    def dynamics(self, data) -> Dynamics:
        fields = {f.name: f for f in dataclasses.fields(Dynamics)}
        self.table(data, "dynamics", set(fields))
        values = {}
        for k, v in data.items():
            f = fields[k]
            key = f"dynamics.{k}"
            default = getattr(Dynamics(), k)
            if isinstance(default, str):
                values[k] = self.string(v, key)
                choices = f.metadata.get("choices")
                if choices and values[k] not in choices:
                    self.fail(key, f"must be one of {', '.join(choices)}, got {values[k]!r}")
            elif isinstance(default, tuple):
                nums = self.vector(v, key, len(default))
                if any(x != int(x) for x in nums):
                    self.fail(key, "every entry must be an integer")
                values[k] = tuple(int(x) for x in nums)
                if any(x < 1 for x in values[k]):
                    self.fail(key, "every entry must be >= 1")
            elif isinstance(default, bool):
                if not isinstance(v, bool):
                    self.fail(key, f"expected true or false, got {_type(v)}")
                values[k] = v
            else:
                check = f.metadata.get("check")
                what = {_positive: "must be > 0", _non_negative: "must be >= 0"}.get(check, "out of range")
                num = self.number(v, key, check, what)
                values[k] = int(num) if isinstance(default, int) else num
        try:
            return Dynamics(**values)
        except ValueError as exc:  # cross-field checks in Dynamics.__post_init__, if any
            self.fail("dynamics", str(exc))


def parse_epoch(text: str):
    """An RFC 3339 time (``2030-01-01T00:00:00Z``, an offset required) as an aware
    ``datetime``, or ``None`` when it is not one."""
    import datetime

    if not isinstance(text, str) or "T" not in text.upper():
        return None
    try:
        when = datetime.datetime.fromisoformat(text.strip())
    except ValueError:
        return None
    return when if when.tzinfo is not None else None


def polygon_problem(prism: Prism) -> str:
    """Why a footprint is not a valid polygon (shapely's reason, in words), or ``""``."""
    import shapely

    geom = prism.shapely()
    if shapely.is_valid(geom):
        return ""
    reason = shapely.is_valid_reason(geom)
    import re

    m = re.match(r"([A-Za-z -]+?)\s*\[\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\]", reason)
    if m:
        what = m.group(1).strip().lower()
        return f"invalid polygon: {what} at ({float(m.group(2)):g}, {float(m.group(3)):g})"
    return f"invalid polygon: {reason}"


def _freeze(v):
    """A TOML value as a hashable one (lists -> tuples, tables -> sorted pairs)."""
    if isinstance(v, list):
        return tuple(_freeze(x) for x in v)
    if isinstance(v, dict):
        return tuple(sorted((k, _freeze(x)) for k, x in v.items()))
    return v


def map_diagonal(bounds: Bounds) -> float:
    """The length of the search box's diagonal (m): the bound of every length in a scenario."""
    return math.hypot(bounds.x[1] - bounds.x[0], bounds.y[1] - bounds.y[0], bounds.z[1] - bounds.z[0])


def _check_extents(s: Scenario, fail) -> None:
    """Every length and position against the map, so no finite but absurd value overflows later.

    Lengths (radii, diameter, safety distance, radar ranges, the local planner's distances) are
    at most the map's diagonal L; an obstacle is at most L taller than the band's top; a centre
    or an end of a moving sphere's track lies within L of the box; a speed covers at most L in
    one control period; a flight has at most MAX_STEPS periods.
    """
    b = s.bounds
    for ax, (lo, hi) in zip("xyz", (b.x, b.y, b.z)):
        for i, v in enumerate((lo, hi)):
            if abs(v) > MAX_COORDINATE:
                fail(f"bounds.{ax}[{i}]", f"{_WITHIN_MAX}, got {_fmt(v)}")
    diag = map_diagonal(b)
    limit = f"the map's diagonal ({_fmt(diag)} m)"

    def length(key, v):
        if v > diag:
            fail(key, f"must be at most {limit}, got {_fmt(v)}")

    def position(key, p):
        for ax, v, (lo, hi) in zip("xyz", p, (b.x, b.y, b.z)):
            if not lo - diag <= v <= hi + diag:
                fail(key, f"{ax} = {_fmt(v)} is farther than {limit} from bounds.{ax} "
                     f"[{_fmt(lo)}, {_fmt(hi)}]")

    length("drone.diameter", s.drone.diameter)
    length("drone.safety_distance", s.drone.safety_distance)
    for group, volumes in (("obstacles", s.obstacles), ("no_fly_zones", s.no_fly_zones)):
        for k, c in enumerate(volumes):
            if c.source:  # imported shapes are cropped to the bounds (swarmpath.airspace.sources)
                continue
            if isinstance(c, Cylinder):
                position(f"{group}[{k}].center", c.center)
                length(f"{group}[{k}].radius", c.radius)
            else:
                x0, y0, x1, y1 = c.bbox
                for corner in ((x0, y0), (x1, y1)):
                    position(f"{group}[{k}].polygon", corner)
            if c.kind == "obstacle" and math.isfinite(c.height) and c.height > b.z[1] + diag:
                fail(f"{group}[{k}].height", f"must be at most {limit} above bounds.z's top "
                     f"({_fmt(b.z[1] + diag)} m), got {_fmt(c.height)}")
    for k, r in enumerate(s.radars):
        position(f"radars[{k}].center", r.center)
        length(f"radars[{k}].r_min", r.r_min)
        length(f"radars[{k}].r_max", r.r_max)
    dyn = s.dynamics
    for k, mo in enumerate(s.moving_obstacles):
        position(f"moving_obstacles[{k}].start", mo.start)
        position(f"moving_obstacles[{k}].goal", mo.goal)
        length(f"moving_obstacles[{k}].radius", mo.radius)
        if mo.speed * dyn.dt > diag:
            fail(f"moving_obstacles[{k}].speed", f"must cover at most {limit} in one dynamics.dt "
                 f"({_fmt(dyn.dt)} s), got {_fmt(mo.speed)} m/s")
    for name in ("detection_range", "lookahead", "clearance_cap", "goal_tolerance"):
        length(f"dynamics.{name}", getattr(dyn, name))
    if dyn.v_max * dyn.dt > diag:
        fail("dynamics.v_max", f"must cover at most {limit} in one dynamics.dt ({_fmt(dyn.dt)} s), "
             f"got {_fmt(dyn.v_max)} m/s")
    if dyn.time_limit > MAX_STEPS * dyn.dt:
        fail("dynamics.time_limit", f"must be at most {MAX_STEPS:,} control periods of dt = {_fmt(dyn.dt)} s "
             f"({_fmt(MAX_STEPS * dyn.dt)} s), got {_fmt(dyn.time_limit)}")
    for name in ("radar_constant", "infeasible_penalty"):
        v = getattr(s.cost, name)
        if v > MAX_COST_CONSTANT:
            fail(f"cost.{name}", f"must be at most {_fmt(MAX_COST_CONSTANT)}, got {_fmt(v)}")


def _check_semantics(s: Scenario) -> None:
    """Checks that involve several parts of a scenario (extents, start/goal placement, limits)."""

    def fail(key, problem):
        raise ScenarioError(s.source, key, problem)

    _check_extents(s, fail)
    b = s.bounds
    D = s.drone.diameter
    dyn = s.dynamics
    if dyn.v_min > dyn.v_max:
        fail("dynamics.v_min", f"must not exceed v_max ({_fmt(dyn.v_max)})")
    if not dyn.v_min <= dyn.initial_speed <= dyn.v_max:
        fail("dynamics.initial_speed", f"must be within [v_min, v_max] = [{_fmt(dyn.v_min)}, {_fmt(dyn.v_max)}], "
             f"got {_fmt(dyn.initial_speed)}")
    if dyn.horizon < dyn.dt:
        fail("dynamics.horizon", f"must be at least dt ({_fmt(dyn.dt)}), got {_fmt(dyn.horizon)}")
    if dyn.time_limit < dyn.dt:
        fail("dynamics.time_limit", f"must be at least dt ({_fmt(dyn.dt)}), got {_fmt(dyn.time_limit)}")
    for i, m in enumerate(s.missions):
        for which in ("start", "goal"):
            p = getattr(m, which)
            key = f"missions[{i}].{which}"
            for ax, v, (lo, hi) in zip("xyz", p, (b.x, b.y, b.z)):
                if not lo <= v <= hi:
                    band = "altitude band bounds.z" if ax == "z" else f"bounds.{ax}"
                    fail(key, f"{ax} = {_fmt(v)} is outside the {band} [{_fmt(lo)}, {_fmt(hi)}]")
            _check_clear_of_volumes(s, p, key, fail)
    _check_terrain(s, fail)
    _check_fleet(s, fail)
    for i, mo in enumerate(s.moving_obstacles):
        for j, m in enumerate(s.missions):
            d = math.dist(mo.start, m.start)
            if d <= mo.radius + D / 2:
                fail(
                    f"moving_obstacles[{i}].start",
                    f"sphere starts on the drone of missions[{j}] ({_fmt(d)} m apart, radius {_fmt(mo.radius)})",
                )


def _check_fleet(s: Scenario, fail) -> None:
    """``[fleet]`` against the drone, the dynamics and the missions (docs/fleet.md)."""
    f = s.fleet
    D = s.drone.diameter
    if f.separation is not None:
        if f.separation < D:
            fail("fleet.separation", f"must be at least drone.diameter ({_fmt(D)} m): two drones' centres closer "
                 f"than D touch, got {_fmt(f.separation)}")
        if f.separation > map_diagonal(s.bounds):
            fail("fleet.separation", f"must be at most the map's diagonal ({_fmt(map_diagonal(s.bounds))} m), "
                 f"got {_fmt(f.separation)}")
    if f.speed is not None and f.speed > s.dynamics.v_max:
        fail("fleet.speed", f"must be at most dynamics.v_max ({_fmt(s.dynamics.v_max)} m/s), got {_fmt(f.speed)}")
    if f.depart and len(f.depart) != len(s.missions):
        fail("fleet.depart", f"expected one departure time per mission ({len(s.missions)}), got {len(f.depart)}")


def _check_clear_of_volumes(s: Scenario, p, key: str, fail) -> None:
    """A mission's start or goal must not lie inside a volume: within ``D`` of its footprint
    (``D + R`` of a circle's axis) and between ``floor - D`` and ``ceiling + D``."""
    D = s.drone.diameter
    for group in ("obstacles", "no_fly_zones"):
        for k, c in enumerate(getattr(s, group)):
            x0, y0, x1, y1 = c.bbox
            if not (x0 - D <= p[0] <= x1 + D and y0 - D <= p[1] <= y1 + D):
                continue
            floor, ceiling = s.vertical_extent(c, "decision")
            if not floor - D <= p[2] <= ceiling + D:
                continue
            label = c.describe(f"{group}[{k}]")
            if isinstance(c, Cylinder):
                d = math.hypot(p[0] - c.center[0], p[1] - c.center[1])
                if d <= D + c.radius:
                    fail(key, f"inside {label}: {_fmt(d)} m from its axis, within D + R = {_fmt(D + c.radius)} m")
            else:
                d = float(c.footprint_distance(p[0], p[1]))
                if d <= D:
                    where = "inside its footprint" if d == 0.0 else f"{_fmt(d)} m from its footprint"
                    fail(key, f"inside {label}: {where}, within D = {_fmt(D)} m")


def _check_terrain(s: Scenario, fail) -> None:
    """The map covers the bounds; start and goal are clear of the ground; SPSO's (MetaBox's) model fits."""
    t = s.terrain
    model = s.cost.model
    if model != "paper":
        source = _MODEL_SOURCE[model]
        if s.radars:
            fail("radars", f"cost.model '{model}' has no radar term ({source}): "
                 "remove the radars or use model 'paper'")
        if t is not None and t.altitude_reference != "ground":
            fail("terrain.altitude_reference", f"cost.model '{model}' reads every z above the ground: must be 'ground'")
        if s.prisms:
            fail("cost.model", f"cost.model '{model}' has circular threats only ({source}): "
                 f"{s.volume_label(s.prisms[0])} is a polygon; use model 'paper'")
    if t is None:
        return
    b = s.bounds
    x0, x1, y0, y1 = t.extent
    tol = 1e-9 * max(1.0, abs(x0), abs(x1), abs(y0), abs(y1))
    if b.x[0] < x0 - tol or b.x[1] > x1 + tol or b.y[0] < y0 - tol or b.y[1] > y1 + tol:
        fail("terrain.file", f"the map covers x [{_fmt(x0)}, {_fmt(x1)}], y [{_fmt(y0)}, {_fmt(y1)}], "
             f"less than the scenario's bounds x [{_fmt(b.x[0])}, {_fmt(b.x[1])}], "
             f"y [{_fmt(b.y[0])}, {_fmt(b.y[1])}]")
    need = s.drone.diameter + s.ground_clearance
    for i, m in enumerate(s.missions):
        for which in ("start", "goal"):
            p = getattr(m, which)
            ground = float(t.height(p[0], p[1]))
            above = p[2] if t.altitude_reference == "ground" else p[2] - ground
            if above < need:
                where = "below" if above < 0 else "too close to"
                fail(f"missions[{i}].{which}", f"{where} the ground: {_fmt(above)} m above the terrain "
                     f"(ground at z = {_fmt(ground)} m), needs D + ground_clearance = {_fmt(need)} m")


# --------------------------------------------------------------------------- writing


def _toml_value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (tuple, list)):
        if v and all(isinstance(x, tuple) and len(x) == 2 and isinstance(x[0], str) for x in v):
            return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v) + "}"  # a frozen table
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
    return repr(v)


def _volume_lines(c) -> list[str]:
    """The keys of one volume as TOML lines (the defaults left out, as the reader fills them in)."""
    if isinstance(c, Cylinder):
        lines = [f"center = {_toml_value(c.center)}", f"radius = {_toml_value(c.radius)}"]
    else:
        lines = [f"polygon = {_toml_value(c.parts)}"]
    if c.kind == "obstacle":
        lines.append(f"height = {_toml_value(c.height)}")
    elif math.isfinite(c.ceiling):
        lines.append(f"ceiling = {_toml_value(c.ceiling)}")
    if math.isfinite(c.floor):
        lines.append(f"floor = {_toml_value(c.floor)}")
    for key, value in (("altitude_reference", c.reference), ("name", c.name), ("id", c.identifier)):
        if value:
            lines.append(f"{key} = {_toml_value(value)}")
    return lines


def _to_toml(s: Scenario) -> str:
    out = [f"name = {_toml_value(s.name)}", f"description = {_toml_value(s.description)}", ""]
    if s.origin is not None:  # positions below are written in ENU metres around it
        out += ["[origin]", f"lat = {s.origin.lat!r}", f"lon = {s.origin.lon!r}", f"alt = {s.origin.alt!r}", ""]
    out += ["[bounds]", f"x = {_toml_value(s.bounds.x)}", f"y = {_toml_value(s.bounds.y)}",
            f"z = {_toml_value(s.bounds.z)}", ""]
    out += ["[drone]", f"diameter = {_toml_value(s.drone.diameter)}",
            f"safety_distance = {_toml_value(s.drone.safety_distance)}", ""]
    for m in s.missions:
        out += ["[[missions]]", f"start = {_toml_value(m.start)}", f"goal = {_toml_value(m.goal)}", ""]
    for group in ("obstacles", "no_fly_zones"):
        for c in getattr(s, group):
            if not c.source:  # imported volumes come back from their [[sources]]
                out += [f"[[{group}]]", *_volume_lines(c), ""]
    for spec in s.sources:
        out += ["[[sources]]"] + [f"{k} = {_toml_value(v)}" for k, v in spec] + [""]
    for r in s.radars:
        out += ["[[radars]]", f"center = {_toml_value(r.center)}", f"r_min = {_toml_value(r.r_min)}",
                f"r_max = {_toml_value(r.r_max)}", ""]
    for mo in s.moving_obstacles:
        out += ["[[moving_obstacles]]", f"start = {_toml_value(mo.start)}", f"goal = {_toml_value(mo.goal)}",
                f"radius = {_toml_value(mo.radius)}", f"speed = {_toml_value(mo.speed)}", ""]
    defaults = Dynamics()
    changed = {k: v for k, v in s.dynamics.as_dict().items() if v != getattr(defaults, k)}
    if changed:
        out += ["[dynamics]"] + [f"{k} = {_toml_value(v)}" for k, v in changed.items()] + [""]
    fleet = {k: v for k, v in dataclasses.asdict(s.fleet).items() if v != getattr(Fleet(), k)}
    if fleet:
        out += ["[fleet]"] + [f"{k} = {_toml_value(v)}" for k, v in fleet.items()] + [""]
    if s.terrain is not None:  # the map by its absolute path, so the copy reads it from anywhere
        t = s.terrain
        out += ["[terrain]", f"file = {_toml_value(t.path)}"]
        if t.cell_size is not None:
            out += [f"cell_size = {_toml_value(t.cell_size)}", f"origin = {_toml_value(t.origin)}"]
        out += [f"altitude_reference = {_toml_value(t.altitude_reference)}"]
        if t.ground_clearance is not None:
            out += [f"ground_clearance = {_toml_value(t.ground_clearance)}"]
        out += [""]
    out += ["[cost]"] + ([f"model = {_toml_value(s.cost.model)}"] if s.cost.model != "paper" else [])
    out += [f"weights = {_toml_value(s.cost.weights)}",
            f"radar_constant = {_toml_value(s.cost.radar_constant)}",
            f"infeasible_penalty = {_toml_value(s.cost.infeasible_penalty)}", ""]
    return "\n".join(out)


# --------------------------------------------------------------------------- helpers


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _type(v) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


def _fmt(v: float) -> str:
    return f"{v:g}"
