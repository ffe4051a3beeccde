"""``swarmpath plan``: plan one path, print a summary, write plan.json and plan.png."""

from __future__ import annotations

from pathlib import Path

from swarmpath.commands.common import add_optimizer_arguments


def add_parser(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a path on a scenario",
        description="Plan a path on a built-in scenario or a TOML file; write OUT/plan.json and OUT/plan.png.",
    )
    p.add_argument("scenario", help="built-in name (see `swarmpath scenarios`) or a scenario TOML file")
    add_optimizer_arguments(p)
    p.add_argument("--mission", type=int, default=0, help="mission (drone) index in the scenario (default: 0)")
    p.add_argument("--out", "-o", default="out", help="output folder (default: %(default)s)")
    p.add_argument("--no-figure", action="store_true", help="write only plan.json")
    from swarmpath.commands.export import FORMAT_NAMES, add_export_options

    p.add_argument("--export", choices=FORMAT_NAMES, metavar="FORMAT",
                   help=f"also write OUT/plan.<ext> in this format ({', '.join(FORMAT_NAMES)}); see `swarmpath export`")
    add_export_options(p)
    p.add_argument("--html", metavar="FILE", help="also write an interactive HTML page (see `swarmpath report`)")
    p.set_defaults(run=run)


def run(args) -> int:
    from swarmpath.commands.common import make_solver
    from swarmpath.errors import UserError
    from swarmpath.planner import plan
    from swarmpath.scenario import load_scenario

    # Validate everything before any work or any write.
    scenario = load_scenario(args.scenario)
    make_solver(args, args.algorithm)
    if args.waypoints < 1:
        raise UserError(f"--waypoints must be a positive integer, got {args.waypoints}")
    if not 0 <= args.mission < len(scenario.missions):
        raise UserError(f"--mission {args.mission} out of range: {scenario.source} has {len(scenario.missions)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a folder")
    if args.export:  # check the origin and options before planning
        from swarmpath.commands.export import options_from_args
        from swarmpath.export import ExportError

        origin, export_options = options_from_args(args)
        if origin is None and scenario.origin is None:
            raise ExportError(f"--export {args.export}: {scenario.source} has no [origin]; give --origin LAT,LON,ALT")
    if args.html and Path(args.html).is_dir():
        raise UserError(f"--html {args.html}: is a folder; give the HTML file to write")

    result = plan(scenario, algorithm=args.algorithm, seed=args.seed, population=args.population,
                  iterations=args.iterations, waypoints=args.waypoints, mission=args.mission,
                  evaluations=args.evaluations, encoding=args.encoding, warm_start=args.warm_start)
    print(result.summary())
    json_path = result.save(out / "plan.json")
    print(f"wrote {json_path}")
    if not args.no_figure:
        from swarmpath.viz.plan import save_plan_figure

        png = out / "plan.png"
        save_plan_figure(result, png)
        print(f"wrote {png}")
    if args.export:
        from swarmpath.export import export_plan, get_format

        report = export_plan(result, args.export, out / ("plan" + get_format(args.export).extension),
                             origin=origin, options=export_options)
        for note in report.notes:
            print(f"note: {note}")
        print(f"wrote {report.path}")
    if args.html:
        from swarmpath.report import write_report

        print(f"wrote {write_report('plan', result, args.html)}")
    if result.route_exists is False:
        import sys

        from swarmpath.errors import EXIT_NO_ROUTE

        print(f"swarmpath plan: no route: start {_xyz(result.waypoints[0])} and goal {_xyz(result.waypoints[-1])} "
              f"are separated by cylinders that cannot be overflown; the plan was written, infeasible",
              file=sys.stderr)
        return EXIT_NO_ROUTE
    return 0


def _xyz(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"
