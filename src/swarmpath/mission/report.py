"""A mission's check as text lines and as JSON (``swarmpath check``, docs/check.md)."""

from __future__ import annotations

import numpy as np

from swarmpath.mission.check import Problem, check_path

__all__ = ["CheckReport", "check_mission", "REPORT_FORMAT"]

REPORT_FORMAT = "swarmpath.check/1"

_PLURAL = {"obstacle": "obstacles", "zone": "zones", "ground": "ground", "band": "band", "radar": "radars",
           "bounds": "bounds"}


def check_mission(scenario, mission) -> "CheckReport":
    """Check every leg of a :class:`~swarmpath.mission.read.Mission` in ``scenario``."""
    return CheckReport(scenario, mission, check_path(scenario, mission.xyz, mission.terminal))


class CheckReport:
    """The problems of a mission, with the words and numbers ``check`` prints and writes."""

    def __init__(self, scenario, mission, problems: "list[Problem]") -> None:
        self.scenario, self.mission, self.problems = scenario, mission, list(problems)
        self.xyz = mission.xyz
        self.terminal = mission.terminal
        self._geo = None

    @property
    def errors(self) -> list:
        return [p for p in self.problems if p.severity == "error"]

    @property
    def warnings(self) -> list:
        return [p for p in self.problems if p.severity == "warning"]

    @property
    def flyable(self) -> bool:
        return not self.errors

    # ------------------------------------------------------------------ words

    def _geodetic(self) -> "list | None":
        """Per problem, the (lat, lon, alt) of where it is (one conversion for all), or None
        without an origin."""
        if self.mission.origin is None:
            return None
        if getattr(self, "_geo", None) is None or len(self._geo) != len(self.problems):
            from swarmpath.geodesy import local_to_geodetic

            if not self.problems:
                self._geo = []
            else:
                where = np.array([p.where for p in self.problems], dtype=float)
                lat, lon, alt = local_to_geodetic(self.mission.origin, where)
                self._geo = list(zip(np.atleast_1d(lat).tolist(), np.atleast_1d(lon).tolist(),
                                     np.atleast_1d(alt).tolist()))
        return self._geo

    def _latlon(self, where, index=None) -> "tuple[float, float, float] | None":
        geo = self._geodetic()
        if geo is None:
            return None
        if index is not None:
            return geo[index]
        from swarmpath.geodesy import local_to_geodetic

        lat, lon, alt = local_to_geodetic(self.mission.origin, np.asarray(where, dtype=float))
        return float(lat), float(lon), float(alt)

    def _labels(self):
        """Per point its label, per leg its label."""
        numbers = self.mission.leg_numbers()
        return ([p.label for p in self.mission.points],
                [self.mission.leg_label(j, numbers) for j in range(len(self.mission.points) - 1)])

    def line(self, p: Problem, points=None, legs=None, index=None) -> str:
        """``leg 3 (wp 3 -> 4): zone no_fly_zones[0] "Name": enters it 120.0 m from wp 3, ...``"""
        if points is None:
            points, legs = self._labels()
        ll = self._latlon(p.where, index)
        latlon = (f"lat {ll[0]:.6f}, lon {ll[1]:.6f}" if ll is not None
                  else f"x {p.where[0]:.1f}, y {p.where[1]:.1f}")
        point = points[p.point] if p.point is not None else ""
        detail = p.detail.format(start=points[p.leg], point=point, latlon=latlon)
        head = f"{p.kind} {p.what}" if p.what else p.kind
        warn = "warning: " if p.severity == "warning" else ""
        return f"{legs[p.leg]}: {warn}{head}: {detail}"

    def lines(self) -> list:
        points, legs = self._labels()
        return [self.line(p, points, legs, i) for i, p in enumerate(self.problems)]

    def _counts(self, problems) -> str:
        kinds = {}
        for p in problems:
            kinds[p.kind] = kinds.get(p.kind, 0) + 1
        return ", ".join(f"{n} {_PLURAL[k] if n > 1 else k}" for k, n in kinds.items())

    def summary(self) -> str:
        s = self.scenario
        n_legs = int((~self.terminal).sum())
        extra = int(self.terminal.sum())
        against = [f"{len(s.volumes)} volume{'s' * (len(s.volumes) != 1)}"]
        if s.terrain is not None:
            against.append("the terrain")
        against.append(f"the band {s.bounds.z[0]:g}-{s.bounds.z[1]:g} m")
        if s.radars:
            against.append(f"{len(s.radars)} radar{'s' * (len(s.radars) != 1)}")
        legs = f"{n_legs} leg{'s' * (n_legs != 1)}" + (f" (and {extra} climb/descent)" if extra else "")
        e, w = self.errors, self.warnings
        verdict = "flyable" if not e else "not flyable"
        found = (f"{len(e)} problem{'s' * (len(e) != 1)} ({self._counts(e)})" if e else "no problems")
        if w:
            found += f", {len(w)} warning{'s' * (len(w) != 1)} ({self._counts(w)})"
        return f"{self.mission.path}: {legs} checked against {', '.join(against)}: {found}: {verdict}"

    # ------------------------------------------------------------------ JSON

    def to_dict(self) -> dict:
        points, legs = self._labels()
        numbers = self.mission.leg_numbers()
        out = []
        lines = self.lines()
        for i, (p, text) in enumerate(zip(self.problems, lines)):
            where = {"x": p.where[0], "y": p.where[1], "z": p.where[2]}
            ll = self._latlon(p.where, i)
            if ll is not None:
                where.update(lat=ll[0], lon=ll[1], alt=ll[2])
            stage = "leg"
            if self.terminal[p.leg]:
                stage = "climb" if points[p.leg].startswith("ground") else "descent"
            out.append({
                "leg": numbers[p.leg], "stage": stage, "from": points[p.leg], "to": points[p.leg + 1],
                "point": points[p.point] if p.point is not None else None,
                "kind": p.kind, "severity": p.severity, "volume": p.what or None,
                "amount": p.amount, "unit": p.unit, "where": where, "along_m": p.along,
                "values": p.values, "message": text,
            })
        return {
            "format": REPORT_FORMAT,
            "mission": str(self.mission.path),
            "mission_format": self.mission.format,
            "scenario": self.scenario.name,
            "flyable": self.flyable,
            "legs": int((~self.terminal).sum()),
            "climbs_and_descents": int(self.terminal.sum()),
            "points": len(self.xyz),
            "errors": len(self.errors),
            "warnings": len(self.warnings),
            "problems": out,
            "notes": list(self.mission.notes),
            "summary": self.summary(),
        }
