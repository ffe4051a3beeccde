"""``swarmpath scenarios``: list the built-ins, or print one as TOML."""

from __future__ import annotations

from swarmpath.commands.common import add_output_file


def add_parser(sub) -> None:
    p = sub.add_parser(
        "scenarios",
        help="list built-in scenarios, or show one as TOML",
        description="`swarmpath scenarios` lists the built-ins; `swarmpath scenarios show NAME` prints one "
        "as TOML to copy and edit (or writes it to FILE with -o).",
    )
    p.add_argument("action", nargs="?", choices=["list", "show"], default="list")
    p.add_argument("name", nargs="?", help="scenario name (for show)")
    add_output_file(p, "show: write the TOML to FILE instead of printing it")
    p.set_defaults(run=run)


def run(args) -> int:
    from swarmpath.errors import UserError
    from swarmpath.scenario import builtin_names, builtin_text, load_scenario

    if args.action == "show":
        if not args.name:
            raise UserError("scenarios show: give a scenario NAME (see `swarmpath scenarios`)")
        if args.output:
            from swarmpath.io import check_output_file, write_text

            text = builtin_text(args.name, absolute_paths=True)  # a terrain map by its path
            check_output_file(args.output, "--output")
            print(f"wrote {write_text(args.output, text)}")
        else:
            print(builtin_text(args.name, absolute_paths=True), end="")
        return 0
    if args.output:
        raise UserError("--output: only `scenarios show NAME` writes a file")
    import tomllib

    for name in builtin_names():  # the descriptions only: no map is read
        print(f"{name:22s} {tomllib.loads(builtin_text(name)).get('description', '')}")
    print(f"{'metabox-uav-0 .. 55':22s} MetaBox's UAV instances, each map generated on first use (docs/metabox.md)")
    return 0
