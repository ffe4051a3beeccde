"""Make the README's screenshot of a campaign report: docs/img/report-campaign.png.

    .venv/bin/python docs/make_screenshots.py            # needs /usr/bin/chromium and playwright (test extra)
    .venv/bin/python docs/make_screenshots.py --dynamic  # docs/img/report-dynamic.png instead

It runs a small campaign with `swarmpath bench` (static-3; PSO, BOA, IPSOBOA; 5 runs each,
population 20, 60 iterations), writes its page with `swarmpath report`, opens it in headless
chromium and screenshots the top of the page. With ``--dynamic``: a small dynamic campaign
(`swarmpath bench --dynamic` on dynamic-crossing; ipsoboa-idwa, ipsoboa-dwa and
ipsoboa-idwa-formula, 3 runs each, population 20, 60 iterations, 8 waypoints) and the top of its
page (the scene of the median runs' flown paths and the first box plots).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", "-o", help="the PNG to write (default: docs/img/report-campaign.png, "
                    "or report-dynamic.png)")
    ap.add_argument("--html", help="also keep the campaign page here")
    ap.add_argument("--dynamic", action="store_true", help="a dynamic campaign's page instead")
    args = ap.parse_args()
    if args.output is None:
        args.output = str(ROOT / "docs" / "img" / ("report-dynamic.png" if args.dynamic else "report-campaign.png"))
    if args.dynamic:
        campaign = ["--dynamic", "--scenarios", "dynamic-crossing", "--algorithms",
                    "ipsoboa-idwa,ipsoboa-dwa,ipsoboa-idwa-formula", "--runs", "3"]
    else:
        campaign = ["--scenarios", "static-3", "--algorithms", "pso,boa,ipsoboa", "--runs", "5"]

    from playwright.sync_api import sync_playwright
    from swarmpath.cli import main as cli

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "results"
        assert cli(["bench", *campaign, "--population", "20", "--iterations", "60", "--waypoints", "8",
                    "--workers", "1", "--no-figures", "--out", str(folder)]) == 0
        html = Path(args.html) if args.html else Path(tmp) / "campaign.html"
        assert cli(["report", str(folder), "-o", str(html)]) == 0
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=ARGS)
            page = browser.new_page(viewport={"width": 1300, "height": 1250})
            page.goto(html.resolve().as_uri(), timeout=180_000)
            page.wait_for_function(
                "Array.from(document.querySelectorAll('.js-plotly-plot')).every(gd => gd._fullLayout && "
                "(!gd._fullLayout.scene || gd._fullLayout.scene._scene))", timeout=180_000)
            page.wait_for_timeout(1000)
            Path(args.output).parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=args.output)
            browser.close()
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
