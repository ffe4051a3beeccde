"""``swarmpath fly``: global plans + DWA/IDWA flight of every drone; flight.json, flight.png."""

from __future__ import annotations

from swarmpath.commands.common import add_output_folder, non_negative_int, positive_int


def add_parser(sub) -> None:
    p = sub.add_parser(
        "fly",
        help="fly every drone of a dynamic scenario among moving obstacles",
        description="Plan a global path per drone (static obstacles only), then track it at 10 Hz with "
        "DWA or IDWA among the moving spheres; write DIR/flight.json and DIR/flight.png. Exit status 0: every "
        "drone reached its goal; 3: flown, but a drone collided or ran out of time (the files are written, a "
        "warning goes to stderr); 2: bad input, nothing written (docs/cli.md).",
    )
    p.add_argument("scenario", help="built-in name (e.g. dynamic-multi-target) or a scenario TOML file")
    from swarmpath._defaults import AUTO_EVALUATIONS
    from swarmpath.commands.common import ALGORITHM_HELP

    p.add_argument("--planner", "-a", default="auto", help=f"global planner: {ALGORITHM_HELP} (default: %(default)s)")
    p.add_argument("--evaluations", "-E", type=positive_int, default=None,
                   help=f"each drone's global plan's budget of cost evaluations: auto's (default: {AUTO_EVALUATIONS}); "
                   "an optimizer stops when it is spent (default for them: population x iterations)")
    p.add_argument("--local", choices=["idwa", "dwa"], default="idwa", help="local planner (default: %(default)s)")
    p.add_argument("--heading-adapt", choices=["sentence", "formula"], default=None,
                   help="IDWA heading-weight reading (default: the scenario's [dynamics] heading_adapt, "
                   "'sentence' unless set)")
    p.add_argument("--population", "-N", type=positive_int, default=30, help="population size (default: %(default)s)")
    p.add_argument("--iterations", "-T", type=positive_int, default=None,
                   help="iterations (default: 200, or what --evaluations pays for)")
    p.add_argument("--waypoints", "-n", type=positive_int, default=None,
                   help="free waypoints of the global paths (default: 10; auto takes more when its route turns more often)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: %(default)s)")
    add_output_folder(p, "out")
    p.add_argument("--animate", metavar="FILE", default=None, help="also write an animated GIF to FILE")
    p.add_argument("--no-figure", action="store_true", help="write only flight.json")
    p.add_argument("--html", metavar="FILE", help="also write an interactive, animated flight page (see `swarmpath report`)")
    from swarmpath.commands.report import add_plotly_js_option

    add_plotly_js_option(p)
    p.add_argument("--fleet", action="store_true",
                   help="plan every drone together first (`plan --fleet`, docs/fleet.md) and fly the timed "
                   "trajectories: each drone waits at its start until its departure and keeps to its times")
    p.add_argument("--fleet-plan", metavar="FILE", help="fly the timed trajectories of FILE (a fleet.json of "
                   "`plan --fleet` for this scenario) instead of planning")
    p.set_defaults(run=run)


def run(args) -> int:
    import sys

    from swarmpath.commands.common import make_solver, wrote
    from swarmpath.dynamic.io import write_flight
    from swarmpath.dynamic.simulate import flight_summary, simulate
    from swarmpath.errors import EXIT_INFEASIBLE, UserError
    from swarmpath.io import check_distinct, check_output_file, check_output_folder, outputs
    from swarmpath.scenario import load_scenario
    from swarmpath.words import plural

    # Validate everything, output locations included, before any work or any write.
    scenario = load_scenario(args.scenario)
    make_solver(args, args.planner)
    if args.local == "dwa" and args.heading_adapt:
        raise UserError("--heading-adapt applies to --local idwa only")
    out = check_output_folder(args.out, "--out")
    files = {"the flight JSON": out / "flight.json"}
    if not args.no_figure:
        files["the flight figure"] = out / "flight.png"
    for path in files.values():  # e.g. a folder named flight.json in DIR
        check_output_file(path, "--out")
    if args.animate:
        if not str(args.animate).lower().endswith(".gif"):
            raise UserError(f"--animate {args.animate}: the animation is a GIF; give a FILE ending in .gif")
        files["--animate"] = check_output_file(args.animate, "--animate")
    if args.html:
        from swarmpath.commands.report import check_plotly_js

        files["--html"] = check_output_file(args.html, "--html")
        js = check_plotly_js(args.html, args.plotly_js, "--html")
        if js is not None:
            files["plotly.js"] = js
    check_distinct(files)

    if args.fleet or args.fleet_plan:
        from swarmpath.fleet.cli import fly_from_args

        flight = fly_from_args(args, scenario)
    else:
        flight = simulate(scenario, planner=args.planner, local=args.local, heading_adapt=args.heading_adapt,
                          seed=args.seed, population=args.population, iterations=args.iterations,
                          waypoints=args.waypoints, evaluations=args.evaluations)
    print(flight_summary(flight))
    with outputs() as written:  # every file, or none
        write_flight(files["the flight JSON"], flight)
        if not args.no_figure:
            from swarmpath.viz.flight import save_flight_figure

            save_flight_figure(flight, files["the flight figure"])
        if args.animate:
            from swarmpath.viz.flight import save_flight_animation

            save_flight_animation(flight, args.animate)
        if args.html:
            from swarmpath.report import write_report

            write_report("flight", flight, args.html, plotly_js=args.plotly_js)
    wrote(written.written)
    failed = [d for d in flight["drones"] if d["status"] != "success"]
    if failed:
        how = ", ".join(plural(sum(d["status"] == s for d in failed), s) for s in ("collision", "timeout")
                        if any(d["status"] == s for d in failed))
        n = len(flight["drones"])
        print(f"swarmpath fly: warning: {len(failed)} of {plural(n, 'drone')} did not reach the goal "
              f"({how}); wrote {', '.join(map(str, written.written))}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0
