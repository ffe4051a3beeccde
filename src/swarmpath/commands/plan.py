"""``swarmpath plan``: plan one path, print a summary, write plan.json and plan.png."""

from __future__ import annotations

from pathlib import Path

from swarmpath.commands.common import add_optimizer_arguments, add_output_folder


def add_parser(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a path on a scenario",
        description="Plan a path on a built-in scenario or a TOML file; write DIR/plan.json and DIR/plan.png. "
        "Exit status 0: a feasible path; 3: planned, but the best path found is infeasible (the files are "
        "written, a warning goes to stderr; with --export nothing is written unless --allow-infeasible); "
        "4: no route at all; 2: bad input, nothing written (docs/cli.md).",
    )
    p.add_argument("scenario", help="built-in name (see `swarmpath scenarios`) or a scenario TOML file")
    add_optimizer_arguments(p)
    p.add_argument("--mission", type=int, default=0, help="mission (drone) index in the scenario (default: 0)")
    add_output_folder(p, "out")
    p.add_argument("--no-figure", action="store_true", help="write only plan.json")
    from swarmpath.commands.export import FORMAT_NAMES, add_export_options

    p.add_argument("--export", choices=FORMAT_NAMES, metavar="FORMAT",
                   help=f"also write DIR/plan.<ext> in this format ({', '.join(FORMAT_NAMES)}); see `swarmpath export`")
    add_export_options(p)
    p.add_argument("--html", metavar="FILE", help="also write an interactive HTML page (see `swarmpath report`)")
    from swarmpath.commands.report import add_plotly_js_option

    add_plotly_js_option(p)
    p.add_argument("--fleet", action="store_true",
                   help="plan every [[missions]] entry together, timed so that no two drones come closer than "
                   "the [fleet] separation (docs/fleet.md): DIR/fleet.json, DIR/fleet.html and, with an origin, "
                   "DIR/drone-K.plan, DIR/drone-K.waypoints, DIR/volumes4d.json, DIR/volumes4d.geojson; exit 3 "
                   "when it cannot be deconflicted within max_delay")
    p.set_defaults(run=run)


def run(args) -> int:
    import sys

    from swarmpath.commands.common import make_solver, wrote
    from swarmpath.errors import EXIT_INFEASIBLE, EXIT_NO_ROUTE, UserError
    from swarmpath.io import check_distinct, check_output_file, check_output_folder, outputs
    from swarmpath.planner import plan
    from swarmpath.scenario import load_scenario

    # Validate everything, output locations included, before any work or any write.
    scenario = load_scenario(args.scenario)
    make_solver(args, args.algorithm)
    if args.waypoints is not None and args.waypoints < 1:
        raise UserError(f"--waypoints must be a positive integer, got {args.waypoints}")
    if getattr(args, "fleet", False):
        from swarmpath.fleet.cli import run_plan

        return run_plan(args, scenario)
    if not 0 <= args.mission < len(scenario.missions):
        raise UserError(f"--mission {args.mission} out of range: {scenario.source} has {len(scenario.missions)}")
    out = check_output_folder(args.out, "--out")
    files = {"the plan JSON": out / "plan.json"}
    if not args.no_figure:
        files["the plan figure"] = out / "plan.png"
    if args.export:  # check the origin and options before planning
        from swarmpath.commands.export import options_from_args
        from swarmpath.export import ExportError, get_format

        origin, export_options = options_from_args(args)
        if origin is None and scenario.origin is None:
            raise ExportError(f"--export {args.export}: {scenario.source} has no [origin]; give --origin LAT,LON,ALT")
        if args.export in ("qgc", "wpl"):
            from swarmpath.export.formats import check_takeoff

            check_takeoff(export_options, scenario, scenario.enu(scenario.missions[args.mission].start))
        files["the export"] = out / ("plan" + get_format(args.export).extension)
    for path in files.values():  # e.g. a folder named plan.json in DIR
        check_output_file(path, "--out")
    if args.html:
        from swarmpath.commands.report import check_plotly_js

        files["--html"] = check_output_file(args.html, "--html")
        js = check_plotly_js(args.html, args.plotly_js, "--html")
        if js is not None:
            files["plotly.js"] = js
    check_distinct(files)

    result = plan(scenario, algorithm=args.algorithm, seed=args.seed, population=args.population,
                  iterations=args.iterations, waypoints=args.waypoints, mission=args.mission,
                  evaluations=args.evaluations, encoding=args.encoding, warm_start=args.warm_start)
    print(result.summary())
    problems = ()
    if args.export:  # an export only of a plan that can be flown, unless --allow-infeasible
        from swarmpath.commands.export import refusal
        from swarmpath.export.flyable import flight_problems

        problems = flight_problems(result, export_options, args.export)
        if problems and not args.allow_infeasible:
            print(refusal("plan", problems), file=sys.stderr)
            return EXIT_NO_ROUTE if result.route_exists is False else EXIT_INFEASIBLE
    notes = ()
    with outputs() as written:  # every file, or none
        result.save(files["the plan JSON"])
        if not args.no_figure:
            from swarmpath.viz.plan import save_plan_figure

            save_plan_figure(result, files["the plan figure"])
        if args.export:
            from swarmpath.export import export_plan

            notes = export_plan(result, args.export, files["the export"], origin=origin, options=export_options,
                                allow_infeasible=args.allow_infeasible).notes
        if args.html:
            from swarmpath.report import write_report

            write_report("plan", result, args.html, plotly_js=args.plotly_js)
    for note in notes:
        print(f"note: {note}")
    wrote(written.written)
    if result.route_exists is False:
        print(f"swarmpath plan: no route: start {_xyz(result.waypoints[0])} and goal {_xyz(result.waypoints[-1])} "
              f"are separated by obstacles and zones that cannot be flown over or under; wrote the infeasible plan "
              f"{', '.join(map(str, written.written))}", file=sys.stderr)
        return EXIT_NO_ROUTE
    if not result.feasible:
        print(f"swarmpath plan: warning: no feasible path found (violation {result.cost.violation:.2f} m); "
              f"wrote {', '.join(map(str, written.written))}", file=sys.stderr)
        return EXIT_INFEASIBLE
    if problems:  # a feasible path, but the mission around it is not (a takeoff or landing through a volume)
        print(f"swarmpath plan: warning: the exported mission cannot be flown as planned; exported anyway "
              f"(--allow-infeasible): wrote {', '.join(map(str, written.written))}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


def _xyz(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"
