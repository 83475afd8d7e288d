"""What a person sees in a real browser: every 3-D replay opens with the
machine in view, and the study report shows every figure.

Debian's ``chromium`` (``/usr/bin/chromium``, WebGL on SwiftShader), driven
headless through Playwright; ``.ci/run`` installs it. Without it, or without
the ``playwright`` package, the module is skipped and says why.

A replay "shows the machine" when, on its first frame (the recording
paused and wound back to t = 0): the machine's bounding box, projected
through the page's own three.js camera, lies inside the view, in front of
the camera and spanning at least a quarter of the view's width; and in
the screenshot, the pixels that change when the machine is hidden (bare
ground) cover at least 0.5 % of it, centre in its middle half, and include
the machine's green (sdf/sprayer.sdf: 0.15 0.45 0.15). A
page saved from a plain ``Meshcat()`` with ``StaticHtml()``, as notebook 01
did, fails this: its camera sits inside the machine."""

import io
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.is_file():
    pytest.skip(
        f"real-browser tests: {CHROMIUM} not found (apt install chromium)",
        allow_module_level=True,
    )
sync_api = pytest.importorskip(
    "playwright.sync_api",
    reason="real-browser tests: the playwright package is missing "
    "(pip install -e '.[dev]')",
)

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # WebGL on the CPU: Chromium no longer falls back to SwiftShader unasked
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
"""Headless, offline: without the background-networking flags Chromium
stalls on a closed network."""
VIEW = {"width": 800, "height": 600}
MACHINE = ["drake", "visualizer", "sprayer"]
"""The machine's node in Meshcat's scene tree (MeshcatVisualizer's
prefix, then the model's name)."""
LOAD_MS = 20_000

COUNT_COMMANDS = """(() => {
    window.embeddedPending = 0;
    window.embeddedFetched = 0;
    const fetch = window.fetch;
    window.fetch = (url, ...rest) => {
        const response = fetch(url, ...rest);
        if (!String(url).startsWith('data:')) return response;
        window.embeddedPending++;
        return response.then(res => {
            const read = res.arrayBuffer.bind(res);
            res.arrayBuffer = () => read().finally(() => setTimeout(() => {
                window.embeddedPending--;
                window.embeddedFetched++;
            }));
            return res;
        });
    };
})();"""
"""Counts the commands a replay page embeds (each a ``fetch`` of a data:
URL, then handled): a page's ``embeddedPending`` is 0 once every one it
fetched has been handled (the counter drops a task after the fetch, its
handler having run in between)."""
SCENE_LOADED = f"""() => typeof viewer !== 'undefined'
    && window.embeddedFetched > 0 && window.embeddedPending === 0
    && viewer.animator.actions.length > 0
    && viewer.scene_tree.find({MACHINE}).object.children.length > 0"""
"""True once the page has handled every command it embeds: the objects,
the camera, the recording."""
FIRST_FRAME = """async () => {
    viewer.animator.pause();
    viewer.animator.seek(0);
    await new Promise(r => requestAnimationFrame(() =>
        requestAnimationFrame(r)));
}"""
PROJECTED_MACHINE = f"""() => {{
    const THREE = MeshCat.THREE;
    const box = new THREE.Box3().setFromObject(
        viewer.scene_tree.find({MACHINE}).object);
    const camera = viewer.camera;
    camera.updateMatrixWorld();
    const corners = [];
    for (const x of [box.min.x, box.max.x])
        for (const y of [box.min.y, box.max.y])
            for (const z of [box.min.z, box.max.z]) {{
                const p = new THREE.Vector3(x, y, z);
                const inCamera = p.clone().applyMatrix4(
                    camera.matrixWorldInverse);
                p.project(camera);
                corners.push([p.x, p.y, p.z, -inCamera.z]);
            }}
    return corners;
}}"""
"""The machine's bounding-box corners in normalised device coordinates
(x, y, z in [-1, 1] inside the view) and their depth in front of the
camera [m]."""
SHOW_MACHINE = f"""visible => {{
    viewer.scene_tree.find({MACHINE}).object.visible = visible;
    viewer.set_dirty();
    return new Promise(r => requestAnimationFrame(() =>
        requestAnimationFrame(r)));
}}"""


def rgb(png: bytes) -> np.ndarray:
    """A screenshot's pixels, rows x columns x RGB in [0, 1]."""
    from matplotlib.image import imread

    return imread(io.BytesIO(png), format="png")[..., :3]


def machine_pixels(page) -> tuple[np.ndarray, np.ndarray]:
    """The pixels (bool, rows x columns) that change when the machine is
    hidden (what the machine puts on screen over the bare ground), and
    those of them in the machine's green (shaded: lit or in shadow)."""
    shown = rgb(page.screenshot())
    page.evaluate(SHOW_MACHINE, False)
    bare = rgb(page.screenshot())
    page.evaluate(SHOW_MACHINE, True)
    machine = np.abs(shown - bare).max(axis=2) > 0.05
    r, g, b = shown[..., 0], shown[..., 1], shown[..., 2]
    return machine, machine & (g > 0.12) & (g > 1.5 * r) & (g > 1.5 * b)


def view_problems(page, url: str | None = None) -> list[str]:
    """What is wrong with the first frame of the replay at ``url`` (or the
    one ``page`` shows; empty: the machine is in view)."""
    if url is not None:
        page.goto(url)
    page.wait_for_function(SCENE_LOADED, timeout=LOAD_MS)
    page.evaluate(FIRST_FRAME)
    problems = []
    corners = np.array(page.evaluate(PROJECTED_MACHINE))
    ndc, depth = corners[:, :3], corners[:, 3]
    if (depth <= 0).any():
        problems.append(
            f"{(depth <= 0).sum()} of the machine's 8 "
            "bounding-box corners are behind the camera"
        )
    elif (np.abs(ndc) > 1).any():
        problems.append(
            "the machine's bounding box leaves the view: "
            f"corners at {ndc[:, :2].round(2).tolist()}"
        )
    elif np.ptp(ndc[:, 0]) < 0.5:
        problems.append(
            f"the machine spans {np.ptp(ndc[:, 0]) / 2:.0%} "
            "of the view's width, less than a quarter"
        )
    machine, green = machine_pixels(page)
    if machine.mean() < 0.005 or green.mean() < 0.002:
        problems.append(
            f"the machine covers {machine.mean():.2%} of the "
            f"screenshot, its green {green.mean():.2%} (at "
            "least 0.5 % and 0.2 % expected)"
        )
    else:
        rows, cols = np.nonzero(machine)
        x, y = cols.mean() / machine.shape[1], rows.mean() / machine.shape[0]
        if not (0.25 <= x <= 0.75 and 0.25 <= y <= 0.75):
            problems.append(
                f"the machine's pixels centre on ({x:.0%}, "
                f"{y:.0%}) of the screenshot, not in its "
                "middle half"
            )
    return problems


@pytest.fixture(scope="module")
def page():
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM), args=CHROMIUM_ARGS
        )
        page = browser.new_page(viewport=VIEW)
        page.add_init_script(COUNT_COMMANDS)
        yield page
        browser.close()


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A study folder holding one run, ``sprayer-drake simulate --replay``
    (0.5 s on the single ramp) into ``runs/ramp``, and its report."""
    from sprayer_drake.cli.main import main
    from sprayer_drake.study.report import write_report

    out = tmp_path_factory.mktemp("study")
    assert (
        main(
            [
                "simulate",
                "--terrain",
                "single_ramp",
                "--duration",
                "0.5",
                "--replay",
                "--out",
                str(out / "runs" / "ramp"),
            ]
        )
        == 0
    )
    return write_report(out)["html"]


@pytest.fixture(scope="module")
def notebook_replays(tmp_path_factory):
    """A notebook's plain ``Meshcat()``, saved as notebook 01 used to
    (``meshcat.StaticHtml()``) and through ``replay_html``."""
    from pydrake.geometry import Meshcat

    from sprayer_drake.scenario.load import load_scenario
    from sprayer_drake.sim.replay import replay_html
    from sprayer_drake.sim.simulate import simulate

    out = tmp_path_factory.mktemp("notebook")
    scenario = load_scenario(
        None, {"terrain": "single_ramp", "duration_s": 0.5}
    )
    meshcat = Meshcat()
    simulate(scenario, meshcat=meshcat)
    (out / "static_html.html").write_text(meshcat.StaticHtml())
    (out / "replay_html.html").write_text(replay_html(meshcat, scenario))
    return out


def test_the_browser_draws_webgl(page):
    page.set_content("<canvas id=c></canvas>")
    assert page.evaluate(
        "() => !!document.getElementById('c').getContext('webgl2')"
    ), "no WebGL2 in headless Chromium: Meshcat cannot draw"


def test_notebook_replay_opens_on_the_machine(page, notebook_replays):
    url = (notebook_replays / "replay_html.html").as_uri()
    assert view_problems(page, url) == []


def test_the_check_sees_a_replay_without_the_machine_in_view(
    page, notebook_replays
):
    """Notebook 01's replay before the fix: a plain ``Meshcat()``'s
    ``StaticHtml()`` opens on meshcat.html's default camera, inside the
    machine."""
    url = (notebook_replays / "static_html.html").as_uri()
    assert any(
        "behind the camera" in p or "leaves the view" in p
        for p in view_problems(page, url)
    )


def test_report_shows_every_figure_and_no_link_is_broken(page, study):
    page.goto(study.as_uri())
    images = page.evaluate("""() => Array.from(document.images, i =>
        [i.getAttribute('alt') || i.src.slice(0, 40), i.complete,
         i.naturalWidth])""")
    assert images, "the report shows no figure"
    broken = [
        alt for alt, complete, width in images if not (complete and width > 0)
    ]
    assert broken == [], f"figures that did not load: {broken}"
    links = page.evaluate(
        "() => Array.from(document.links, a => a.getAttribute('href'))"
    )
    local = [h for h in links if ":" not in h and not h.startswith("#")]
    missing = [h for h in local if not (study.parent / h).is_file()]
    assert missing == [], f"the report links to missing files: {missing}"


def test_cli_replay_opens_on_the_machine(page, study):
    """The replay ``simulate --replay`` wrote, opened from the report's
    link (``study --replay`` makes its replays the same way)."""
    page.goto(study.as_uri())
    link = "a[href='runs/ramp/replay.html']"
    assert page.locator(link).count() == 1, "the report links no replay"
    with page.expect_navigation():
        page.click(link)
    assert view_problems(page) == []


@pytest.fixture(scope="module")
def wide_study(study, tmp_path_factory):
    """The one run copied under the paper study's longest run ids, two
    comparisons with the paper's values: a report with its widest
    tables."""
    import json
    import shutil

    from sprayer_drake.study.report import write_report

    out = tmp_path_factory.mktemp("wide")
    ids = [
        "baseline_aggressive_identified_contact",
        "optimized_aggressive_identified_contact",
        "baseline_aggressive_identified",
        "optimized_aggressive_identified",
    ]
    for run_id in ids:
        shutil.copytree(study.parent / "runs" / "ramp", out / "runs" / run_id)
    paper = {
        "max_tire_load_N": 81029,
        "rms_accel_comfort_m_s2": 1.50,
        "boom_height_std_mm": 970.47,
        "stroke_in_range_pct_101_6": 81.0,
        "stroke_in_range_pct_152_4": 95.4,
    }
    study_json = {
        "name": "wide",
        "runs": [{"id": i} for i in ids],
        "comparisons": [
            {"baseline": ids[0], "variant": ids[1]},
            {"baseline": ids[2], "variant": ids[3]},
        ],
        "paper": {i: paper for i in ids},
    }
    (out / "study.json").write_text(json.dumps(study_json))
    return write_report(out)["html"]


@pytest.mark.parametrize("width", [800, 1280])
def test_every_report_table_fits_the_page(page, wide_study, width):
    """No table of the report is wider than the page, at a laptop's and a
    narrow window's width: nothing to scroll sideways."""
    page.set_viewport_size({"width": width, "height": 800})
    page.goto(wide_study.as_uri())
    too_wide = page.evaluate("""() => {
        const right = document.body.getBoundingClientRect().right;
        return Array.from(document.querySelectorAll('table'), (t, i) =>
            [i, t.querySelector('th') ? t.querySelector('th').textContent
             : '', t.getBoundingClientRect().right - right])
          .filter(([, , over]) => over > 0.5);
    }""")
    assert page.locator("table").count() >= 3
    assert too_wide == [], f"tables wider than the page: {too_wide}"
    assert page.evaluate(
        "() => document.documentElement.scrollWidth <= window.innerWidth"
    ), "the report scrolls sideways"
