"""``swarmpath report``: an interactive, self-contained HTML page of a plan, a flight or a campaign."""

from __future__ import annotations

from swarmpath.commands.common import add_output_file


def add_parser(sub) -> None:
    p = sub.add_parser(
        "report",
        help="write an interactive HTML page of a plan, a flight or a campaign",
        description="Write one self-contained HTML page (plotly.js embedded, opens offline) for a plan JSON, "
        "a flight JSON or a campaign results folder; the kind is read from the input. With --plotly-js "
        "external, plotly.js goes once into plotly.min.js beside the page instead.",
    )
    p.add_argument("input", help="plan.json, flight.json, or a campaign results folder (with runs.sqlite)")
    add_output_file(p, "HTML file to write (default: INPUT with .html, or FOLDER/report.html)")
    p.add_argument("--kind", choices=["plan", "flight", "campaign"],
                   help="force the kind instead of reading it from the input")
    add_plotly_js_option(p)
    p.set_defaults(run=run)


def add_plotly_js_option(p) -> None:
    """``--plotly-js inline|external``, for every command that writes a page."""
    p.add_argument("--plotly-js", choices=["inline", "external"], default="inline",
                   help="inline: plotly.js inside the page, one self-contained file (default); external: "
                   "plotly.js written once as plotly.min.js beside the page, which loads it by a relative "
                   "path (still offline; pages in one folder share it)")


def check_plotly_js(page, plotly_js: str, option: str = "--output"):
    """With ``external``: the plotly.js file beside ``page`` must be writable, and not the page
    itself (checked before any work, like the page). Returns its path, or None."""
    if plotly_js != "external":
        return None
    from pathlib import Path

    from swarmpath.errors import UserError
    from swarmpath.io import check_output_file
    from swarmpath.report import plotly_js_path

    js = plotly_js_path(page)
    check_output_file(js, "--plotly-js external")
    if js.resolve() == Path(page).resolve():
        raise UserError(f"{option} {page}: --plotly-js external writes plotly.js to that very file; "
                        "name the page otherwise")
    return js


def run(args) -> int:
    from pathlib import Path

    from swarmpath.errors import UserError
    from swarmpath.io import check_output_file, outputs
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
    js = check_plotly_js(out, args.plotly_js)
    if js is not None and js.resolve() == source.resolve():
        raise UserError(f"--plotly-js external: would overwrite the input itself ({js})")
    with outputs() as written:
        write_report(args.kind, source, out, plotly_js=args.plotly_js)
    for path in written.written:
        print(f"wrote {path}")
    return 0
