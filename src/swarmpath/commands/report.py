"""``swarmpath report``: an interactive, self-contained HTML page of a plan, a flight or a campaign."""

from __future__ import annotations

from swarmpath.commands.common import add_output_file


def add_parser(sub) -> None:
    p = sub.add_parser(
        "report",
        help="write an interactive HTML page of a plan, a flight or a campaign",
        description="Write one self-contained HTML page (plotly.js embedded, opens offline) for a plan JSON, "
        "a flight JSON or a campaign results folder; the kind is read from the input.",
    )
    p.add_argument("input", help="plan.json, flight.json, or a campaign results folder (with runs.sqlite)")
    add_output_file(p, "HTML file to write (default: INPUT with .html, or FOLDER/report.html)")
    p.add_argument("--kind", choices=["plan", "flight", "campaign"],
                   help="force the kind instead of reading it from the input")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from swarmpath.errors import UserError
    from swarmpath.io import check_output_file
    from swarmpath.report import write_report

    source = Path(args.input)
    if args.output:
        out = Path(args.output)
    elif source.is_dir():
        out = source / "report.html"
    else:
        out = source.with_suffix(".html")
    check_output_file(args.output or out, "--output")
    if out.resolve() == source.resolve():
        raise UserError(f"--output {out}: would overwrite the input itself")
    path = write_report(args.kind, source, out)
    print(f"wrote {path}")
    return 0
