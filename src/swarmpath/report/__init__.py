"""``swarmpath report``: one self-contained interactive HTML page per plan, flight or campaign.

:func:`write_report` is the one entry point (the ``report`` command and the ``--html``
options of ``plan``, ``fly`` and ``bench`` call it). The readers are in
:mod:`swarmpath.report.data`, the figures in :mod:`swarmpath.viz.html`.
"""

from __future__ import annotations

from pathlib import Path

from swarmpath.errors import UserError

__all__ = ["KINDS", "write_report", "build_report"]

KINDS = ("plan", "flight", "campaign")


def build_report(kind: "str | None", source) -> str:
    """The HTML text of a report.

    ``source`` is a path (plan JSON, flight JSON, campaign folder or its ``runs.sqlite``)
    or an object already in memory: a :class:`~swarmpath.planner.PlanResult`, a flight dict
    in the ``swarmpath.flight/1`` layout (checked like a file), or a
    :class:`~swarmpath.report.data.Campaign`.
    ``kind`` is ``"plan"``, ``"flight"``, ``"campaign"`` or ``None`` (detected from a path).
    """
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
        return vh.plan_page(source)
    if kind == "flight":
        from swarmpath.dynamic.io import load_flight, parse_flight

        flight = load_flight(source) if is_path else parse_flight(source, source="<flight>")
        return vh.flight_page(flight)
    campaign = rd.read_campaign(source) if is_path else source
    if not campaign.finished:
        where = ", ".join(str(c.db) for c in campaign.all()) or str(campaign.folder)
        raise rd.ReportInputError(f"{where}: runs: no finished run (status 'ok') to show")
    return vh.campaign_page(campaign)


def write_report(kind: "str | None", source, path: "str | Path") -> Path:
    """Build the report and write it atomically to ``path`` (nothing is written on an error)."""
    from swarmpath.io import write_text

    path = Path(path)
    if path.is_dir():
        raise UserError(f"{path}: is a folder; give the HTML file to write")
    text = build_report(kind, source)
    return write_text(path, text)
