"""``swarmpath report``: an interactive, self-contained HTML page of a plan, a flight or a campaign."""

from __future__ import annotations


def add_parser(sub) -> None:
    p = sub.add_parser(
        "report",
        help="write an interactive HTML page of a plan, a flight or a campaign",
        description="Write one self-contained HTML page (plotly.js embedded, opens offline) for a plan JSON, "
        "a flight JSON or a campaign results folder; the kind is read from the input.",
    )
    p.add_argument("input", help="plan.json, flight.json, or a campaign results folder (with runs.sqlite)")
    p.add_argument("--out", "-o", metavar="FILE",
                   help="HTML file to write (default: INPUT with .html, or FOLDER/report.html)")
    p.add_argument("--kind", choices=["plan", "flight", "campaign"],
                   help="force the kind instead of reading it from the input")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from swarmpath.report import write_report

    source = Path(args.input)
    if args.out:
        out = Path(args.out)
    elif source.is_dir():
        out = source / "report.html"
    else:
        out = source.with_suffix(".html")
    path = write_report(args.kind, source, out)
    print(f"wrote {path}")
    return 0
