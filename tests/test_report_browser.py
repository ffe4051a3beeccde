"""The three report pages in a real browser: Debian's chromium driven headless by Playwright.

Each page is generated from a small run, opened from disk (file://) with every network
request refused, and checked: no console errors, the number of traces, a legend click
hides its trace, a screenshot that is not blank; the flight page also has a working time
slider and Play button. Screenshots are kept in pytest's tmp folder.

Without /usr/bin/chromium the tests are skipped, except under CI (``CI=true``) where they
fail: CI installs chromium in .ci/run.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from helpers import TINY_DYNAMIC
from report_fixtures import make_campaign, make_dynamic_campaign, make_flight

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def _missing_browser_reason() -> "str | None":
    if not CHROMIUM.exists():
        return f"{CHROMIUM} is missing (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install -e '.[test]')"
    return None


@pytest.fixture(scope="module")
def browser():
    reason = _missing_browser_reason()
    if reason:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"CI=true but {reason}: the browser test must run in CI")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=ARGS)
        yield b
        b.close()


class Page:
    """A page opened from disk with network refused, console errors and requests recorded."""

    def __init__(self, browser, html: Path):
        self.context = browser.new_context(viewport={"width": 1200, "height": 900})
        self.requests: list[str] = []
        self.errors: list[str] = []

        def route(r):
            if r.request.url.startswith(("file:", "data:", "blob:")):
                r.continue_()
            else:
                self.requests.append(r.request.url)
                r.abort()

        self.context.route("**/*", route)
        self.page = self.context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(html.resolve().as_uri(), timeout=180_000)
        # every plot drawn: each plotly div has its full layout, and 3D scenes their WebGL scene
        self.page.wait_for_function(
            "Array.from(document.querySelectorAll('.js-plotly-plot')).every(gd => gd._fullLayout && "
            "(!gd._fullLayout.scene || gd._fullLayout.scene._scene))", timeout=180_000)

    def js(self, expr: str, arg=None):
        return self.page.evaluate(expr, arg)

    def trace_counts(self) -> dict:
        return self.js("Object.fromEntries(Array.from(document.querySelectorAll('.js-plotly-plot'))"
                       ".map(gd => [gd.id, gd.data.length]))")

    def click_legend(self, div: str, name: str) -> None:
        item = self.page.locator(f"#{div} .legend .traces").filter(has_text=name)
        assert item.count() == 1, f"one legend entry named {name!r} expected"
        item.locator(".legendtoggle").click()

    def screenshot(self, path: Path, div: str) -> np.ndarray:
        from PIL import Image

        self.page.locator(f"#{div}").screenshot(path=str(path))
        return np.asarray(Image.open(path).convert("RGB"), dtype=float)

    def close(self):
        self.context.close()


def _not_blank(img: np.ndarray) -> None:
    """The middle of a drawn 3D scene holds the meshes and paths: contrast and many non-background
    pixels; a blank page or a failed WebGL canvas leaves it flat and near white."""
    h, w = img.shape[:2]
    middle = img[h // 4: 3 * h // 4, w // 4: 3 * w // 4].mean(axis=2)
    assert middle.std() > 15.0, f"screenshot looks blank (grey-level std {middle.std():.1f})"
    assert (middle < 200).mean() > 0.05, "too few drawn pixels in the middle: the 3D scene was not drawn"


def _hides(p: Page, div: str, index: int, name: str) -> None:
    assert p.js(f"document.getElementById('{div}').data[{index}].visible") in (None, True)
    p.click_legend(div, name)
    p.page.wait_for_function(f"document.getElementById('{div}').data[{index}].visible === 'legendonly'",
                             timeout=10_000)


def _clean(p: Page) -> None:
    assert p.errors == [], p.errors
    assert p.requests == [], f"the page asked for the network: {p.requests}"


def test_plan_page_in_browser(browser, tmp_path):
    from swarmpath.cli import main

    out = tmp_path / "out"
    html = tmp_path / "plan.html"
    assert main(["plan", "static-3", "-a", "pso", "-N", "8", "-T", "5", "-n", "4", "--out", str(out),
                 "--no-figure", "--html", str(html)]) == 0
    p = Page(browser, html)
    try:
        # static-3: obstacles, one no-fly zone, one radar (r_min and r_max shells), band, start, goal
        # = 7 scene traces, + 1 path; the convergence plot has one curve.
        assert p.trace_counts() == {"plan-3d": 8, "convergence": 1}
        assert p.js("document.getElementById('plan-3d').data[7].name") == "pso"
        assert p.js("document.getElementById('plan-3d')._fullData[7].x.length") == 6  # start, 4 waypoints, goal
        # hover of waypoint 3: its segment 2-3, whose length is the distance between the points drawn
        path = p.js("(() => { const t = document.getElementById('plan-3d')._fullData[7];"
                    " return {x: Array.from(t.x), y: Array.from(t.y), z: Array.from(t.z), text: t.text[3],"
                    " template: t.hovertemplate}; })()")
        xyz = np.column_stack([path["x"], path["y"], path["z"]])
        assert f"segment 2-3: length {np.linalg.norm(xyz[3] - xyz[2]):.1f} m" in path["text"]
        assert "%{text}" in path["template"] and "%{x:.1f}" in path["template"]
        img = p.screenshot(tmp_path / "plan.png", "plan-3d")
        _not_blank(img)
        _hides(p, "plan-3d", 7, "pso")
        _clean(p)
    finally:
        p.close()


def test_campaign_page_in_browser(browser, tmp_path):
    from swarmpath.cli import main

    folder, results = make_campaign(tmp_path / "results")
    html = tmp_path / "campaign.html"
    assert main(["report", str(folder), "-o", str(html)]) == 0
    best = {a: int(np.argmin([r.cost.total for r in results[("static-1", a)]])) for a in ("pso", "ipsoboa")}
    p = Page(browser, html)
    try:
        # static-1 has 3 obstacles, a no-fly zone and a radar: 7 scene traces + 2 best paths;
        # convergence: a shaded range and a median line per algorithm; one box per algorithm.
        assert p.trace_counts() == {"campaign-3d-0": 9, "convergence-0": 4, "box-0": 2}
        names = p.js("document.getElementById('campaign-3d-0').data.slice(7).map(t => t.name)")
        # pso's last run failed (the fixture), so its runs are 0 and 1; labels sorted: ipsoboa, pso
        assert names == [f"ipsoboa (run {best['ipsoboa']})", f"pso (run {best['pso']})"]
        # the summary table: pso has 3 runs, 1 failed, best cost = the best of its two real runs
        rows = p.js("Array.from(document.querySelectorAll('table')[0].querySelectorAll('tbody tr'))"
                    ".map(tr => Array.from(tr.cells).map(td => td.innerText))")
        pso = [r for r in rows if r[0] == "pso"][0]
        costs = [r.cost.total for r in results[("static-1", "pso")]]
        feasible = sum(r.feasible for r in results[("static-1", "pso")])
        assert pso[1:4] == ["3", "1", f"{min(costs):.3f}"] and pso[7] == f"{feasible}/2"
        img = p.screenshot(tmp_path / "campaign.png", "campaign-3d-0")
        _not_blank(img)
        _hides(p, "campaign-3d-0", 8, names[1])
        _clean(p)
    finally:
        p.close()


def test_dynamic_campaign_page_in_browser(browser, tmp_path):
    """A static campaign folder with a dynamic campaign in dynamic/: one page, both sections drawn."""
    import shutil

    from swarmpath.cli import main

    folder, _ = make_campaign(tmp_path / "results", runs=2, algorithms=("pso",), failed=0)
    dyn, rows = make_dynamic_campaign(tmp_path / "dyn", runs=3, failed=1)
    shutil.copytree(dyn, folder / "dynamic")
    html = tmp_path / "campaign.html"
    assert main(["report", str(folder), "-o", str(html)]) == 0
    ok = [r for r in rows if r["status"] == "ok"]

    def median_run(combo):
        runs = sorted((r for r in ok if r["algorithm"] == combo), key=lambda r: (r["flown_length"], r["run"]))
        return runs[(len(runs) - 1) // 2]["run"]

    p = Page(browser, html)
    try:
        counts = p.trace_counts()
        # the static section as on its own page (7 scene traces + 1 best path)
        assert counts["campaign-3d-0"] == 8 and counts["box-0"] == 1
        # tiny-dynamic: obstacle, band, start, goal; the sphere at t = 0 and its track; per combination
        # its median run's flown paths and its global paths: 4 + 2 + 2 x 2
        assert counts["dynamic-3d-0"] == 10
        with_goal = {r["algorithm"] for r in ok if r["time_to_goal"] is not None}
        assert counts["dynamic-box-0-flown_length"] == 2 and counts["dynamic-box-0-time_to_goal"] == len(with_goal)
        assert counts["dynamic-box-0-idwa_differs_fraction"] == 1 and counts["dynamic-success-0"] == 2
        gd = "document.getElementById('dynamic-3d-0')"
        names = p.js(f"{gd}.data.slice(6).map(t => t.name)")
        idwa, dwa = median_run("ipsoboa-idwa"), median_run("ipsoboa-dwa")
        assert names == [f"ipsoboa-idwa (run {idwa})", f"ipsoboa-idwa global paths (run {idwa})",
                         f"ipsoboa-dwa (run {dwa})", f"ipsoboa-dwa global paths (run {dwa})"]
        # the summary table of the dynamic section: ipsoboa-idwa ran 3 times, 1 failed
        rows_ = p.js("Array.from(document.querySelectorAll('h2')).filter(h => h.innerText.includes('(dynamic)'))"
                     ".map(h => { let e = h.nextElementSibling; while (e && e.tagName !== 'TABLE') "
                     "e = e.nextElementSibling; return Array.from(e.querySelectorAll('tbody tr'))"
                     ".map(tr => Array.from(tr.cells).map(td => td.innerText)); })[0]")
        assert [r[:3] for r in rows_] == [["ipsoboa-idwa", "3", "1"], ["ipsoboa-dwa", "3", "0"]]
        _not_blank(p.screenshot(tmp_path / "dynamic-campaign.png", "dynamic-3d-0"))
        # the global paths start hidden and a legend click shows them; a click hides the flown paths
        assert p.js(f"{gd}.data[7].visible") == "legendonly"
        p.click_legend("dynamic-3d-0", names[1])
        p.page.wait_for_function(f"{gd}.data[7].visible === true", timeout=10_000)
        _hides(p, "dynamic-3d-0", 8, names[2])
        _clean(p)
    finally:
        p.close()


def test_flight_page_in_browser(browser, tmp_path):
    from swarmpath.cli import main

    data = make_flight(tmp_path / "flight.json")
    html = tmp_path / "flight.html"
    assert main(["report", str(tmp_path / "flight.json"), "-o", str(html)]) == 0
    p = Page(browser, html)
    try:
        # scene: one obstacle, band, start, goal = 4; per drone a global and a flown path = 4;
        # drone 1's collision = 1; then the drone markers and the moving spheres = 2.
        assert p.trace_counts() == {"flight-3d": 11, "speed": 2}
        hit = np.array(p.js("[0, 1, 2].map(a => document.getElementById('flight-3d')._fullData[8]"
                            "[['x', 'y', 'z'][a]][0])"))
        np.testing.assert_allclose(hit, data["drones"][1]["trajectory"]["xyz"][-1])
        gd = "document.getElementById('flight-3d')"
        n_frames = p.js(f"{gd}._transitionData._frames.length")
        assert n_frames > 10
        assert p.js(f"{gd}.layout.sliders[0].steps.length") == n_frames
        assert p.page.locator("#flight-3d .slider-container").count() == 1
        assert p.page.locator("#flight-3d .updatemenu-button").filter(has_text="Play").count() == 1

        # drone 0 flies a straight line at 10 m/s: at the frame of time t it is at start + 10 t u
        step = p.js(f"{gd}.layout.sliders[0].steps[5].args[0][0]")
        t = float(step)
        p.js(f"Plotly.animate({gd}, ['{step}'], {{frame: {{duration: 0, redraw: true}}, mode: 'immediate'}})")
        start = np.array(data["drones"][0]["trajectory"]["xyz"][0])
        goal = np.array(data["drones"][0]["global_path"][-1])
        u = (goal - start) / np.linalg.norm(goal - start)
        xyz = np.array(p.js(f"[{gd}._fullData[9].x[0], {gd}._fullData[9].y[0], {gd}._fullData[9].z[0]]"))
        np.testing.assert_allclose(xyz, start + 10.0 * t * u, atol=1e-6)

        # Play moves the slider on; Pause stops it
        before = p.js(f"{gd}._fullLayout.sliders[0].active")
        assert before == 5  # the slider follows Plotly.animate
        p.page.locator("#flight-3d .updatemenu-button").filter(has_text="Play").click()
        p.page.wait_for_function(f"{gd}._fullLayout.sliders[0].active >= {before + 2}", timeout=30_000)
        p.page.locator("#flight-3d .updatemenu-button").filter(has_text="Pause").click()

        img = p.screenshot(tmp_path / "flight.png", "flight-3d")
        _not_blank(img)
        _hides(p, "flight-3d", 4, "drone 0 global path")
        _clean(p)
    finally:
        p.close()




def test_real_flight_page_in_browser(browser, tmp_path):
    """A page from a real `swarmpath fly --html`: the drone marker at a slider step sits where the
    flight JSON's trajectory is at that time."""
    import json

    from swarmpath.cli import main

    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY_DYNAMIC)
    html = tmp_path / "flight.html"
    assert main(["fly", str(scen), "--planner", "pso", "-N", "8", "-T", "5", "-n", "4", "--out",
                 str(tmp_path / "out"), "--no-figure", "--html", str(html)]) == 0
    data = json.loads((tmp_path / "out" / "flight.json").read_text())
    p = Page(browser, html)
    try:
        # scene: one obstacle, band, start, goal = 4; the drone's global and flown paths = 2;
        # the drone marker and the moving sphere = 2 (no collision in this flight).
        assert data["drones"][0]["status"] == "success"
        assert p.trace_counts() == {"flight-3d": 8, "speed": 1}
        gd = "document.getElementById('flight-3d')"
        steps = p.js(f"{gd}.layout.sliders[0].steps.length")
        assert steps == p.js(f"{gd}._transitionData._frames.length") and steps > 10
        k = steps // 2
        step = p.js(f"{gd}.layout.sliders[0].steps[{k}].args[0][0]")
        p.js(f"Plotly.animate({gd}, ['{step}'], {{frame: {{duration: 0, redraw: true}}, mode: 'immediate'}})")
        traj = data["drones"][0]["trajectory"]
        t, xyz = np.asarray(traj["t"]), np.asarray(traj["xyz"])
        expected = [np.interp(float(step), t, xyz[:, a]) for a in range(3)]
        marker = np.array(p.js(f"[{gd}._fullData[6].x[0], {gd}._fullData[6].y[0], {gd}._fullData[6].z[0]]"))
        np.testing.assert_allclose(marker, expected, atol=1e-6)
        assert p.page.locator("#flight-3d .slider-container").count() == 1
        _not_blank(p.screenshot(tmp_path / "real-flight.png", "flight-3d"))
        _clean(p)
    finally:
        p.close()


def test_external_plotly_js_page_and_titles_clear_of_the_toolbar(browser, tmp_path):
    """A page written with --plotly-js external opens offline beside its plotly.min.js; in a
    narrow window, the toolbar shown on hover covers no figure's title."""
    from swarmpath.cli import main

    out = tmp_path / "out"
    assert main(["plan", "static-3", "-a", "pso", "-N", "8", "-T", "5", "-n", "4", "--out", str(out),
                 "--no-figure"]) == 0
    html = tmp_path / "pages" / "plan.html"
    assert main(["report", str(out / "plan.json"), "-o", str(html), "--plotly-js", "external"]) == 0
    assert (html.parent / "plotly.min.js").exists() and html.stat().st_size < 1_000_000
    p = Page(browser, html)
    try:
        p.page.set_viewport_size({"width": 700, "height": 900})
        p.page.wait_for_timeout(500)
        assert p.trace_counts() == {"plan-3d": 8, "convergence": 1}
        for div in ("plan-3d", "convergence"):
            p.page.locator(f"#{div}").hover()  # the toolbar shows on hover; its box is laid out either way
            boxes = p.js(f"""(() => {{
                const r = e => {{ const b = e.getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; }};
                return {{bar: r(document.querySelector('#{div} .modebar')),
                         title: r(document.querySelector('#{div} .gtitle'))}}; }})()""")
            bar, title = boxes["bar"], boxes["title"]
            overlap = bar[0] < title[2] and title[0] < bar[2] and bar[1] < title[3] and title[1] < bar[3]
            assert not overlap, (div, boxes)
            assert title[1] >= bar[3] - 1, (div, boxes)  # the title starts below the toolbar's band
        _not_blank(p.screenshot(tmp_path / "external.png", "plan-3d"))
        _clean(p)
    finally:
        p.close()
