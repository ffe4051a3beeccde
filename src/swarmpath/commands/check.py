"""``swarmpath check``: is a mission flyable in a scenario? One line per problem (docs/check.md)."""

from __future__ import annotations

from swarmpath.commands.common import add_output_file

MISSION_FORMATS = ("qgc", "wpl", "plan", "geojson", "kml", "csv")  # mirrors swarmpath.mission.read.FORMATS


def add_mission_arguments(p) -> None:
    """The mission, its scenario, format and origin: shared by ``check`` and ``reroute``."""
    p.add_argument("mission", help="the mission: a QGroundControl .plan, a QGC WPL 110 file, a swarmpath plan "
                                   "JSON, a GeoJSON or KML LineString, or a CSV (the format is read from the content)")
    p.add_argument("--scenario", "-s", metavar="SCENARIO",
                   help="built-in name or scenario TOML whose airspace the mission is checked in (a plan JSON: "
                        "default its own scenario)")
    p.add_argument("--format", "-f", choices=MISSION_FORMATS, default=None,
                   help="the mission's format (default: told from the content)")
    p.add_argument("--origin", metavar="LAT,LON,ALT",
                   help="geodetic origin of the scenario's ENU frame (default: the scenario's [origin]); write "
                        "--origin=-35.4,149.2,584 when the latitude is negative")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "check",
        help="check every leg of a mission against a scenario's airspace",
        description="Read a mission (QGroundControl .plan, QGC WPL 110, swarmpath plan JSON, GeoJSON, KML, CSV), "
        "convert it to the scenario's ENU frame and check every leg against every obstacle and zone, the ground, "
        "the flight band and the radars; one line per problem, then a summary. Exit status 0: flyable (warnings "
        "allowed); 3: problems; 2: bad input (docs/check.md).",
    )
    add_mission_arguments(p)
    add_output_file(p, "also write the report as JSON")
    p.set_defaults(run=run)


def load_mission(args):
    """(scenario, mission) from the arguments; one-line errors naming the file and field."""
    from pathlib import Path

    from swarmpath.errors import UserError
    from swarmpath.geodesy import parse_origin
    from swarmpath.mission.read import MissionError, detect_format, mission_file_text, read_mission_text
    from swarmpath.scenario import load_scenario, parse_scenario

    origin = parse_origin(args.origin) if args.origin is not None else None
    path = Path(args.mission)
    text = mission_file_text(path)
    fmt = args.format or detect_format(path, text)
    if args.scenario is not None:
        scenario = load_scenario(args.scenario)
    elif fmt == "plan":
        import json

        try:
            definition = json.loads(text).get("scenario_definition")
        except (json.JSONDecodeError, AttributeError):
            definition = None
        if not isinstance(definition, str):
            raise MissionError(f"{path}: scenario_definition: missing; give --scenario")
        scenario = parse_scenario(definition, source=f"{path}: scenario_definition")
    else:
        raise UserError(f"--scenario: a {fmt} mission needs the scenario to check it in (a built-in name or a TOML)")
    return scenario, read_mission_text(text, path, scenario, fmt, origin)


def run(args) -> int:
    from pathlib import Path

    from swarmpath.errors import EXIT_INFEASIBLE, UserError
    from swarmpath.io import check_output_file, write_json
    from swarmpath.mission.report import check_mission

    out = None
    if args.output:
        out = check_output_file(args.output, "--output")
        if Path(args.mission).exists() and out.resolve() == Path(args.mission).resolve():
            raise UserError(f"--output {out}: would overwrite the mission itself")
    scenario, mission = load_mission(args)
    report = check_mission(scenario, mission)
    for line in report.lines():
        print(line)
    for note in mission.notes:
        print(f"note: {note}")
    print(report.summary())
    if out is not None:
        write_json(out, report.to_dict())
        print(f"wrote {out}")
    return 0 if report.flyable else EXIT_INFEASIBLE
