"""``swarmpath plan SCENARIO --fleet`` and ``swarmpath fly SCENARIO --fleet`` (docs/fleet.md)."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["run_plan", "fly_from_args", "fly_document", "fleet_files"]


def fleet_files(out: Path, n: int, geo: bool, page: "Path | None") -> dict:
    """What ``plan --fleet`` writes into ``out``: name -> path."""
    files = {"the fleet plan": out / "fleet.json"}
    if page is not None:
        files["the fleet page"] = page
    if geo:
        for i in range(n):
            files[f"drone {i}'s QGroundControl plan"] = out / f"drone-{i}.plan"
            files[f"drone {i}'s WPL mission"] = out / f"drone-{i}.waypoints"
        files["the 4D volumes"] = out / "volumes4d.json"
        files["the 4D volumes' GeoJSON"] = out / "volumes4d.geojson"
    return files


def _origin(args, scenario):
    if getattr(args, "origin", None) is None:
        return scenario.origin
    from swarmpath.geodesy import parse_origin

    return parse_origin(args.origin)


def _plan(args, scenario):
    from swarmpath.fleet.deconflict import plan_fleet

    return plan_fleet(scenario, algorithm=args.algorithm, seed=args.seed, evaluations=args.evaluations,
                      waypoints=args.waypoints, population=args.population, iterations=args.iterations)


def run_plan(args, scenario) -> int:
    """``plan --fleet``: every mission planned together; exit 0 deconflicted, 3 not (the files
    written all the same), 2 bad input (nothing written)."""
    from swarmpath.commands.common import wrote
    from swarmpath.errors import EXIT_INFEASIBLE, UserError
    from swarmpath.fleet.deconflict import fleet_settings
    from swarmpath.io import check_distinct, check_output_file, check_output_folder, outputs

    if args.mission:
        raise UserError("--fleet plans every mission together; leave out --mission")
    if args.export:
        raise UserError("--fleet writes every drone's QGroundControl and WPL mission itself; leave out --export")
    if args.warm_start or args.encoding:
        raise UserError("--fleet plans each path with --algorithm's defaults; leave out --warm-start and --encoding")
    fleet_settings(scenario)  # the [fleet] table's values, before any work
    origin = _origin(args, scenario)
    out = check_output_folder(args.out, "--out")
    page = None if args.no_figure and not args.html else Path(args.html) if args.html else out / "fleet.html"
    files = fleet_files(out, len(scenario.missions), origin is not None, page)
    for key, path in files.items():
        check_output_file(path, "--html" if key == "the fleet page" and args.html else "--out")
    check_distinct(files)

    plan = _plan(args, scenario)
    print(plan.summary())
    notes = []
    with outputs() as written:  # every file, or none
        write_all(plan, files, origin, notes)
    for note in dict.fromkeys(notes):
        print(f"note: {note}")
    if origin is None:
        print("note: the scenario has no [origin]: no QGroundControl, WPL or 4D-volume files (give --origin "
              "LAT,LON,ALT)")
    wrote(written.written)
    if not plan.feasible:
        print(f"swarmpath plan: fleet not deconflicted: {plan.problem()}; wrote "
              f"{', '.join(map(str, written.written))}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


def write_all(plan, files: dict, origin, notes: list) -> None:
    """Write the fleet's files (``fleet_files``) for ``plan``."""
    from swarmpath.fleet.io import render_qgc, render_wpl, save_fleet, volumes4d, volumes_geojson
    from swarmpath.io import write_json, write_text

    save_fleet(plan, files["the fleet plan"])
    if "the fleet page" in files:
        from swarmpath.viz.html_fleet import write_fleet_page

        write_fleet_page(plan, files["the fleet page"])
    if "the 4D volumes" in files:
        speed = plan.settings.speed
        for i, d in enumerate(plan.drones):
            text, more = render_qgc(d, plan.scenario, speed, origin)
            write_text(files[f"drone {i}'s QGroundControl plan"], text)
            notes += [f"drone {i}: {n}" for n in more]
            text, _ = render_wpl(d, plan.scenario, speed, origin)
            write_text(files[f"drone {i}'s WPL mission"], text)
        vols = volumes4d(plan, origin)
        write_json(files["the 4D volumes"], vols)
        write_json(files["the 4D volumes' GeoJSON"], volumes_geojson(vols, plan, origin))


def fly_from_args(args, scenario) -> dict:
    """``fly --fleet`` / ``fly --fleet-plan FILE``: plan the fleet (or read it), print its
    summary, fly every drone on its timed trajectory and print what the local planner did;
    the ``swarmpath.flight/1`` document (``fly`` writes it as it writes any flight)."""
    from swarmpath.errors import UserError

    if args.fleet_plan:
        from swarmpath.fleet.io import load_fleet

        plan = load_fleet(args.fleet_plan)
        if plan.scenario.to_toml() != scenario.to_toml():
            raise UserError(f"--fleet-plan {args.fleet_plan}: planned for another scenario ({plan.scenario.name})")
    else:
        from swarmpath.fleet.deconflict import plan_fleet

        params = {} if args.planner == "auto" else {"population": args.population, "iterations": args.iterations}
        plan = plan_fleet(scenario, algorithm=args.planner, seed=args.seed, evaluations=args.evaluations,
                          waypoints=args.waypoints, **params)
    print(plan.summary())
    flight = fly_document(scenario, plan, args.local, args.heading_adapt, args.seed)
    from swarmpath.fleet.flight import fleet_flight_summary

    print(fleet_flight_summary(flight))
    return flight


def fly_document(scenario, plan, local: str = "idwa", heading_adapt=None, seed=0) -> dict:
    """A fleet plan flown, as a ``swarmpath.flight/1`` document (with ``fleet`` and per drone
    ``schedule``)."""
    from swarmpath import __version__
    from swarmpath.dynamic.io import FLIGHT_FORMAT
    from swarmpath.fleet.flight import fly_fleet

    flight = fly_fleet(scenario, plan, local=local, heading_adapt=heading_adapt)
    return {
        "format": FLIGHT_FORMAT,
        "scenario": scenario.name,
        "scenario_definition": flight["scenario_definition"],  # with the time limit the plan needs
        "planner": f"fleet ({plan.algorithm})",
        "local": local,
        "heading_adapt": (heading_adapt or scenario.dynamics.heading_adapt) if local == "idwa" else None,
        "seed": int(seed),
        "params": {"fleet": plan.settings.as_dict(),
                   "global_plans": [{"mission": d.mission, "cost": d.cost, "length": d.length,
                                     "feasible": d.feasible, "departure": d.departure, "arrival": d.arrival}
                                    for d in plan.drones],
                   "dynamics": scenario.dynamics.as_dict()},
        "dt": scenario.dynamics.dt,
        "time_limit": flight["time_limit"],
        "version": __version__,
        "drones": flight["drones"],
        "moving_obstacles": flight["moving_obstacles"],
        "fleet": flight["fleet"],
    }
