"""``swarmpath scenarios``: list the built-ins, or print one as TOML."""

from __future__ import annotations


def add_parser(sub) -> None:
    p = sub.add_parser(
        "scenarios",
        help="list built-in scenarios, or show one as TOML",
        description="`swarmpath scenarios` lists the built-ins; `swarmpath scenarios show NAME` prints one "
        "as TOML to copy and edit.",
    )
    p.add_argument("action", nargs="?", choices=["list", "show"], default="list")
    p.add_argument("name", nargs="?", help="scenario name (for show)")
    p.set_defaults(run=run)


def run(args) -> int:
    from swarmpath.errors import UserError
    from swarmpath.scenario import builtin_names, builtin_text, load_scenario

    if args.action == "show":
        if not args.name:
            raise UserError("scenarios show: give a scenario NAME (see `swarmpath scenarios`)")
        print(builtin_text(args.name), end="")
        return 0
    for name in builtin_names():
        s = load_scenario(name)
        print(f"{name:22s} {s.description}")
    return 0
