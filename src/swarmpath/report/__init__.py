"""``swarmpath report``: one self-contained interactive HTML page per plan, flight or campaign.

:func:`write_report` is the one entry point (the ``report`` command and the ``--html``
options of ``plan``, ``fly`` and ``bench`` call it). The readers are in
:mod:`swarmpath.report.data`, the figures in :mod:`swarmpath.viz.html`.
"""

from __future__ import annotations

from pathlib import Path

from swarmpath.errors import UserError

__all__ = ["KINDS", "PLOTLY_JS", "write_report", "build_report", "plotly_js_path"]

KINDS = ("plan", "flight", "campaign")
PLOTLY_JS = ("inline", "external")  # where a page's plotly.js is: in the page, or a file beside it
PLOTLY_JS_FILE = "plotly.min.js"


def plotly_js_path(page: "str | Path") -> Path:
    """Where ``plotly_js="external"`` writes plotly.js for the page ``page``: beside it."""
    return Path(page).parent / PLOTLY_JS_FILE


def build_report(kind: "str | None", source, plotly_js: str = "inline") -> str:
    """The HTML text of a report.

    ``source`` is a path (plan JSON, flight JSON, campaign folder or its ``runs.sqlite``)
    or an object already in memory: a :class:`~swarmpath.planner.PlanResult`, a flight dict
    in the ``swarmpath.flight/1`` layout (checked like a file), or a
    :class:`~swarmpath.report.data.Campaign`.
    ``kind`` is ``"plan"``, ``"flight"``, ``"campaign"`` or ``None`` (detected from a path).
    ``plotly_js``: ``"inline"`` (plotly.js in the page) or ``"external"`` (a relative
    ``<script src="plotly.min.js">``; :func:`write_report` writes the file beside the page).
    """
    if plotly_js not in PLOTLY_JS:
        raise UserError(f"--plotly-js: choose from {', '.join(PLOTLY_JS)}, got {plotly_js!r}")
    from swarmpath.report import data as rd

    is_path = isinstance(source, (str, Path))
    if kind is None:
        if not is_path:
            raise UserError("report: give the kind (plan, flight, campaign) for an object in memory")
        kind = rd.detect_kind(source)
    if kind not in KINDS:
        raise UserError(f"report: unknown kind {kind!r}; choose from {', '.join(KINDS)}")

    from swarmpath.viz import html as vh

    if kind == "plan":
        if is_path:
            from swarmpath.planner import load_plan

            source = load_plan(source)
        return vh.plan_page(source, plotly_js)
    if kind == "flight":
        from swarmpath.dynamic.io import load_flight, parse_flight

        flight = load_flight(source) if is_path else parse_flight(source, source="<flight>")
        return vh.flight_page(flight, plotly_js)
    campaign = rd.read_campaign(source) if is_path else source
    if not campaign.finished:
        where = ", ".join(str(c.db) for c in campaign.all()) or str(campaign.folder)
        raise rd.ReportInputError(f"{where}: runs: no finished run (status 'ok') to show")
    return vh.campaign_page(campaign, plotly_js)


def write_report(kind: "str | None", source, path: "str | Path", plotly_js: str = "inline") -> Path:
    """Build the report and write it atomically to ``path`` (nothing is written on an error).

    With ``plotly_js="external"`` the page loads plotly.js from ``plotly.min.js`` in its own
    folder, written (or rewritten, with the installed plotly's) together with the page: pages
    in one folder share one copy, and the folder opens offline as it is.
    """
    from swarmpath.io import outputs, write_text

    path = Path(path)
    if path.is_dir():
        raise UserError(f"{path}: is a folder; give the HTML file to write")
    js = plotly_js_path(path)
    if plotly_js == "external":
        if js.is_dir():
            raise UserError(f"{js}: is a folder; --plotly-js external writes plotly.js there")
        if path.resolve() == js.resolve():
            raise UserError(f"{path}: the page cannot be named {PLOTLY_JS_FILE} with --plotly-js external")
    text = build_report(kind, source, plotly_js)
    with outputs():  # the page and its plotly.js together, or neither
        if plotly_js == "external":
            from swarmpath.viz.html_base import plotly_js_source

            write_text(js, plotly_js_source())
        return write_text(path, text)
