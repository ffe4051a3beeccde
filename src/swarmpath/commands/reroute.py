"""``swarmpath reroute``: keep a mission's clear legs, replan the others, write the same format back."""

from __future__ import annotations

from swarmpath.commands.common import non_negative_int, positive_int


def add_parser(sub) -> None:
    from swarmpath.commands.check import add_mission_arguments

    p = sub.add_parser(
        "reroute",
        help="repair a mission: replan only the legs that are not clear",
        description="Check a mission like `swarmpath check`, replan each run of legs that are not clear with auto "
        "between the nearest clear waypoints (keeping the mission's altitudes where it can), splice the new "
        "waypoints in and write the mission back in its own format (a QGroundControl plan keeps its other items); "
        "the result is checked again. Exit status 0: repaired (or already clear); 3: still not flyable; 4: no "
        "route for a run; 2: bad input, nothing written (docs/check.md).",
    )
    add_mission_arguments(p)
    p.add_argument("--output", "-o", metavar="FIXED",
                   help="the repaired mission (default: the mission's name with -rerouted, same extension)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="auto's random seed (default: %(default)s)")
    p.add_argument("--evaluations", "-E", type=positive_int, default=None,
                   help="cost evaluations of auto for each replanned run (default: auto's)")
    p.add_argument("--figure", metavar="FILE", help="also draw the mission before and after (PNG, SVG, PDF)")
    p.add_argument("--html", metavar="FILE", help="also write an interactive page of the mission before and after")
    p.set_defaults(run=run)


def default_output(path):
    from pathlib import Path

    path = Path(path)
    return path.with_name(f"{path.stem}-rerouted{path.suffix}")


def plan_fields(scenario, mission, points, result) -> dict:
    """The fields of a plan JSON for the rerouted path (its cost from the scenario)."""
    from swarmpath.cost import PathCost
    from swarmpath.io import finite_or_none

    data = mission.doc
    cost = PathCost(scenario, waypoints=max(1, len(points) - 2), mission=int(data.get("mission", 0) or 0))
    c = cost.breakdown_of_path(cost.from_enu(points))
    fields = {
        "algorithm": "reroute",
        "params": {"rerouted": str(mission.path), "from_algorithm": data.get("algorithm"),
                   "seed": data.get("seed"), "waypoints": len(points) - 2},
        "waypoints": points.tolist(),
        "cost": c.as_dict(),
        "path_length": c.length,
        "feasible": c.feasible,
        "violation": c.violation,
        "min_clearance": finite_or_none(c.min_clearance),
        "curve": [c.total],
        "evaluations": result.evaluations,
        "seconds": result.seconds,
    }
    if scenario.terrain is not None:
        fields["ground"] = scenario.ground(points[:, 0], points[:, 1]).tolist()
        fields["min_ground_clearance"] = c.min_ground_clearance
    return fields


def run(args) -> int:
    import sys
    from pathlib import Path

    from swarmpath.commands.check import load_mission
    from swarmpath.errors import EXIT_INFEASIBLE, EXIT_NO_ROUTE, UserError
    from swarmpath.io import check_distinct, check_output_file, outputs, write_text
    from swarmpath.mission.read import read_mission_text
    from swarmpath.mission.report import CheckReport, check_mission
    from swarmpath.mission.check import check_path
    from swarmpath.mission.reroute import reroute
    from swarmpath.mission.write import render_mission

    # every output location first, then the work
    out = check_output_file(args.output or default_output(args.mission), "--output")
    files = {"--output": out}
    if Path(args.mission).exists() and out.resolve() == Path(args.mission).resolve():
        raise UserError(f"--output {out}: would overwrite the mission itself")
    for option in ("figure", "html"):
        value = getattr(args, option)
        if value:
            files[f"--{option}"] = check_output_file(value, f"--{option}")
            if Path(args.mission).exists() and Path(value).resolve() == Path(args.mission).resolve():
                raise UserError(f"--{option} {value}: would overwrite the mission itself")
    check_distinct(files)
    scenario, mission = load_mission(args)
    before = check_mission(scenario, mission)
    print(f"before: {before.summary()}")
    for line in before.lines():
        print(f"  {line}")
    result = reroute(scenario, mission, seed=args.seed, evaluations=args.evaluations)
    numbers = mission.leg_numbers()
    for r in result.runs:
        first = next((numbers[j] for j in r.legs if numbers[j] is not None), None)
        last = next((numbers[j] for j in reversed(r.legs) if numbers[j] is not None), None)
        legs = f"leg {first}" if first == last else f"legs {first}-{last}"
        span = f"{legs} ({mission.span(r.s, r.e)})"
        if r.status == "repaired":
            print(f"rerouted {span}: {r.e - r.s - 1} waypoint(s) replaced by {len(r.xyz)}")
        else:
            print(f"not rerouted {span}: {r.status}: {r.reason}")
    fields = plan_fields(scenario, mission, result.points, result) if mission.format == "plan" else None
    text = render_mission(mission, scenario, result.edits, result.points, fields)
    # the written file, read back and checked by the same checker
    fixed = read_mission_text(text, out, scenario, mission.format, mission.origin)
    after = CheckReport(scenario, fixed, check_path(scenario, fixed.xyz, fixed.terminal))
    print(f"after: {after.summary()}")
    for line in after.lines():
        print(f"  {line}")
    with outputs() as written:
        write_text(out, text)
        if args.figure:
            from swarmpath.viz.reroute import save_reroute_figure

            save_reroute_figure(scenario, mission, before, fixed, after, args.figure)
        if args.html:
            from swarmpath.viz.html_reroute import write_reroute_page

            write_reroute_page(scenario, mission, before, fixed, after, args.html)
    for p in written.written:
        print(f"wrote {p}")
    status = result.status
    if after.flyable:
        return 0
    if status == "no route":
        print(f"swarmpath reroute: no route: {'; '.join(r.reason for r in result.runs if r.status == 'no route')}; "
              f"wrote {out}", file=sys.stderr)
        return EXIT_NO_ROUTE
    print(f"swarmpath reroute: warning: still not flyable ({len(after.errors)} problems); wrote {out}", file=sys.stderr)
    return EXIT_INFEASIBLE
