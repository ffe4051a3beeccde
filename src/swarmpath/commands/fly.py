"""``swarmpath fly``: global plans + DWA/IDWA flight of every drone; flight.json, flight.png."""

from __future__ import annotations

from pathlib import Path

from swarmpath.commands.common import non_negative_int, positive_int


def add_parser(sub) -> None:
    p = sub.add_parser(
        "fly",
        help="fly every drone of a dynamic scenario among moving obstacles",
        description="Plan a global path per drone (static obstacles only), then track it at 10 Hz with "
        "DWA or IDWA among the moving spheres; write OUT/flight.json and OUT/flight.png.",
    )
    p.add_argument("scenario", help="built-in name (e.g. dynamic-multi-target) or a scenario TOML file")
    from swarmpath._defaults import AUTO_EVALUATIONS
    from swarmpath.commands.common import ALGORITHM_HELP

    p.add_argument("--planner", "-a", default="auto", help=f"global planner: {ALGORITHM_HELP} (default: %(default)s)")
    p.add_argument("--evaluations", "-E", type=positive_int, default=None,
                   help=f"cost evaluations of auto per drone (default: {AUTO_EVALUATIONS})")
    p.add_argument("--local", choices=["idwa", "dwa"], default="idwa", help="local planner (default: %(default)s)")
    p.add_argument("--heading-adapt", choices=["sentence", "formula"], default=None,
                   help="IDWA heading-weight reading (default: the scenario's [dynamics] heading_adapt, "
                   "'sentence' unless set)")
    p.add_argument("--population", "-N", type=positive_int, default=30, help="population size (default: %(default)s)")
    p.add_argument("--iterations", "-T", type=positive_int, default=200, help="iterations (default: %(default)s)")
    p.add_argument("--waypoints", "-n", type=positive_int, default=10, help="free waypoints (default: %(default)s)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: %(default)s)")
    p.add_argument("--out", "-o", default="out", help="output folder (default: %(default)s)")
    p.add_argument("--animate", metavar="FILE", default=None, help="also write an animated GIF to FILE")
    p.add_argument("--no-figure", action="store_true", help="write only flight.json")
    p.add_argument("--html", metavar="FILE", help="also write an interactive, animated flight page (see `swarmpath report`)")
    p.set_defaults(run=run)


def run(args) -> int:
    from swarmpath.commands.common import make_solver
    from swarmpath.dynamic.io import write_flight
    from swarmpath.dynamic.simulate import flight_summary, simulate
    from swarmpath.errors import UserError
    from swarmpath.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    make_solver(args, args.planner)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a folder")
    if args.animate and not str(args.animate).lower().endswith(".gif"):
        raise UserError(f"--animate {args.animate}: the animation is a GIF; give a FILE ending in .gif")
    if args.local == "dwa" and args.heading_adapt:
        raise UserError("--heading-adapt applies to --local idwa only")
    if args.html and Path(args.html).is_dir():
        raise UserError(f"--html {args.html}: is a folder; give the HTML file to write")

    flight = simulate(scenario, planner=args.planner, local=args.local, heading_adapt=args.heading_adapt,
                      seed=args.seed, population=args.population, iterations=args.iterations,
                      waypoints=args.waypoints, evaluations=args.evaluations)
    print(flight_summary(flight))
    path = write_flight(out / "flight.json", flight)
    print(f"wrote {path}")
    if not args.no_figure:
        from swarmpath.viz.flight import save_flight_figure

        png = out / "flight.png"
        save_flight_figure(flight, png)
        print(f"wrote {png}")
    if args.animate:
        from swarmpath.viz.flight import save_flight_animation

        save_flight_animation(flight, args.animate)
        print(f"wrote {args.animate}")
    if args.html:
        from swarmpath.report import write_report

        print(f"wrote {write_report('flight', path, args.html)}")
    return 0
