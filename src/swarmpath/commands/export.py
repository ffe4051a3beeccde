"""``swarmpath export``: convert a plan JSON to QGroundControl, WPL, GeoJSON, KML or CSV."""

from __future__ import annotations

from swarmpath.commands.common import add_output_file

FORMAT_NAMES = ("qgc", "wpl", "geojson", "kml", "csv")  # mirrors swarmpath.export.FORMATS (kept light for --help)


DEFAULT_MIN_SPACING = 5.0  # mirrors swarmpath.export.formats.DEFAULT_MIN_SPACING (kept light for --help)


def _metres(text: str) -> float:
    import argparse
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of metres, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number of metres, got {text!r}")
    return value


def _takeoff(text: str):
    """``--takeoff``'s value: ``start`` (what it means without a value) or metres above home."""
    return "start" if text == "start" else _metres(text)


def add_export_options(p) -> None:
    """Options shared by ``export`` and ``plan --export``."""
    p.add_argument("--origin", metavar="LAT,LON,ALT",
                   help="geodetic origin of the plan's ENU frame (degrees, degrees, metres; write --origin=-35.4,149.2,584 "
                        "when the latitude is negative); "
                        "default: the scenario's [origin]")
    p.add_argument("--firmware", choices=["px4", "ardupilot"], default="px4",
                   help="qgc: firmwareType (default: %(default)s)")
    p.add_argument("--vehicle", choices=["multirotor", "fixedwing"], default="multirotor",
                   help="qgc: vehicleType (default: %(default)s)")
    p.add_argument("--cruise-speed", type=float, default=15.0, metavar="M/S",
                   help="qgc: cruiseSpeed (default: %(default)s)")
    p.add_argument("--hover-speed", type=float, default=5.0, metavar="M/S",
                   help="qgc: hoverSpeed (default: %(default)s)")
    p.add_argument("--min-spacing", type=_metres, default=DEFAULT_MIN_SPACING, metavar="M",
                   help="qgc, wpl: merge consecutive mission items closer than M metres, only where the path stays "
                        "feasible (0: every waypoint; default: %(default)s)")
    p.add_argument("--takeoff", type=_takeoff, nargs="?", const="start", default=None, metavar="ALT",
                   help="qgc, wpl: begin with a NAV_TAKEOFF at home, to ALT metres above home (then straight up to "
                        "the start) or, without ALT (or with 'start'), to the start itself")
    p.add_argument("--end", choices=["none", "return", "land"], default="none",
                   help="qgc, wpl: after the goal, NAV_RETURN_TO_LAUNCH (return) or NAV_LAND at the goal (land) "
                        "(default: %(default)s)")
    p.add_argument("--allow-infeasible", action="store_true",
                   help="export a plan that cannot be flown as planned (infeasible, off the map, no route, a takeoff "
                        "or landing through a volume) all the same, with a note; the exit status is still 3")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "export",
        help="export a plan to QGroundControl, WPL, GeoJSON, KML or CSV",
        description="Convert the ENU path of a plan JSON to WGS-84 around an origin and write it as a "
        "QGroundControl .plan (qgc), QGC WPL 110 (wpl), GeoJSON, KML or CSV. Altitudes: relative frames "
        "carry z, absolute fields origin alt + z (see docs/export.md). Exit status 0: written; 3: the plan "
        "cannot be flown as planned (infeasible, off the map): one line, nothing written, unless "
        "--allow-infeasible (then written, with a note); 2: bad input, nothing written (docs/cli.md).",
    )
    p.add_argument("plan", help="plan JSON written by `swarmpath plan` (DIR/plan.json)")
    p.add_argument("--format", "-f", required=True, choices=FORMAT_NAMES, help="output format")
    add_output_file(p, "output file (default: the plan's path with the format's extension)")
    add_export_options(p)
    p.set_defaults(run=run)


def options_from_args(args):
    """(Origin or None, ExportOptions) from parsed arguments; raises one-line user errors."""
    from swarmpath.export import ExportOptions, parse_origin

    origin = parse_origin(args.origin) if args.origin is not None else None
    options = ExportOptions(firmware=args.firmware, vehicle=args.vehicle,
                            cruise_speed=args.cruise_speed, hover_speed=args.hover_speed,
                            min_spacing=args.min_spacing, takeoff=args.takeoff, end=args.end)
    return origin, options


def refusal(command: str, problems) -> str:
    """The one line a command prints when it does not export an unflyable plan."""
    return (f"swarmpath {command}: not exported: {'; '.join(problems)}; nothing written "
            "(--allow-infeasible exports it anyway)")


def run(args) -> int:
    import sys
    from pathlib import Path

    from swarmpath.errors import EXIT_INFEASIBLE, UserError
    from swarmpath.export import InfeasiblePlanError, export_plan, get_format
    from swarmpath.io import check_output_file
    from swarmpath.planner import load_plan

    fmt = get_format(args.format)
    origin, options = options_from_args(args)
    result = load_plan(args.plan)
    out = check_output_file(args.output or Path(args.plan).with_suffix(fmt.extension), "--output")
    if out.resolve() == Path(args.plan).resolve():
        raise UserError(f"--output {out}: would overwrite the plan itself")
    try:
        report = export_plan(result, fmt.name, out, origin=origin, options=options,
                             allow_infeasible=args.allow_infeasible)
    except InfeasiblePlanError as exc:
        print(refusal("export", exc.problems).replace("not exported:", f"{args.plan}:", 1), file=sys.stderr)
        return EXIT_INFEASIBLE
    for note in report.notes:
        print(f"note: {note}")
    print(f"wrote {report.path}")
    if report.problems:
        print(f"swarmpath export: warning: {args.plan} cannot be flown as planned; exported anyway "
              f"(--allow-infeasible): wrote {report.path}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0
