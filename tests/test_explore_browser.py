"""quadsym explore in a real browser: Debian's chromium, headless, driven by Playwright.

The server is the command itself (`quadsym explore --no-browser --port 0`) on
127.0.0.1; the page's numbers are read from its Bokeh documents and compared with
the API's.  A missing browser fails these tests: `make test` installs it."""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import quadsym
from quadsym.explore.figures import force_data
from quadsym.explore.views import design_views
from quadsym.present.links import Design

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build"
# The flags a sandboxed, offline machine needs (no GPU, no network services of the browser's own).
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
# Seconds to wait for the server (its first page may compile kernels into a fresh cache).
START_TIMEOUT = 300
PAGE_TIMEOUT_MS = 240_000


def chromium_path() -> str:
    path = os.environ.get("QUADSYM_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(path).exists():
        pytest.fail("Debian's chromium is missing: `make test` installs it (apt-get install chromium)")
    return path


@pytest.fixture(scope="module")
def server():
    """The explorer's URL; at the end, its log must hold no traceback."""
    process = subprocess.Popen(
        [sys.executable, "-m", "quadsym", "explore", "--no-browser", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "QUADSYM_COMPILE_NOTICE": "0"},
    )
    log: list = []
    reader = threading.Thread(target=lambda: log.extend(process.stderr), daemon=True)
    reader.start()
    line = process.stdout.readline()
    match = re.search(r"serving (http://127\.0\.0\.1:\d+/)", line)
    if not match:
        process.kill()
        pytest.fail(f"quadsym explore did not start: {line!r} {''.join(log)}")
    SERVER_PIDS[match.group(1)] = process.pid
    yield match.group(1)
    process.send_signal(signal.SIGINT)
    # Ctrl-C is handled once the main thread leaves the call it is in: a design build
    # that compiles a kernel can hold it for a minute while the other test worker
    # compiles too (seen once in make test), so the bound is generous; a hang still fails.
    try:
        code = process.wait(timeout=240)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        process.stdout.close()  # closed here too: a pipe left open fails a later test (ResourceWarning)
        process.stderr.close()
        pytest.fail(f"quadsym explore did not stop within 240 s of Ctrl-C; its log: {''.join(log)[-2000:]}")
    assert code == 130
    reader.join(timeout=10)
    process.stdout.close()
    process.stderr.close()
    text = "".join(log)
    assert "Traceback" not in text and "internal error" not in text, text
    assert text.strip().splitlines()[-1] == "quadsym: explore stopped", text


SERVER_PIDS: dict = {}


@pytest.fixture(scope="module")
def server_pid(server) -> int:
    return SERVER_PIDS[server]


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright  # the dev extra: a missing one fails, as a missing browser

    with sync_playwright() as playwright:
        user_data = BUILD / "chromium-profile"
        shutil.rmtree(user_data, ignore_errors=True)
        context = playwright.chromium.launch_persistent_context(
            str(user_data),
            executable_path=chromium_path(),
            args=CHROMIUM_FLAGS,
            viewport={"width": 1400, "height": 1000},
        )
        version = subprocess.run([chromium_path(), "--version"], capture_output=True, text=True).stdout
        assert version.startswith("Chromium"), version
        yield context
        context.close()
        shutil.rmtree(user_data, ignore_errors=True)


def open_page(browser, url: str):
    page = browser.new_page()
    page.set_default_timeout(PAGE_TIMEOUT_MS)
    page.goto(url)
    page.wait_for_selector(".v-max")
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0")
    return page


def source_column(page, source: str, column: str) -> np.ndarray:
    values = page.evaluate(
        "([source, column]) => Array.from(Bokeh.documents[0].get_model_by_name(source).data[column])",
        [source, column],
    )
    return np.array([math.nan if v is None else v for v in values], dtype=float)


def shown_limit(page) -> float:
    return float(page.locator(".limit").first.get_attribute("data-v-max"))


def test_the_page_loads_and_shows_the_default_design(server, browser):
    page = open_page(browser, server)
    assert page.title() == "quadsym explore"
    views = design_views(Design())
    for quantity in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(
            source_column(page, f"force-{quantity}", "B1"), force_data(views, quantity)["B1"], rtol=0, atol=1e-9
        )
    assert shown_limit(page) == quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait()).v
    BUILD.mkdir(exist_ok=True)
    page.goto(server + "?swing_z=septic")
    page.wait_for_selector(".v-max")
    page.wait_for_timeout(1500)
    page.screenshot(path=str(BUILD / "explore.png"), full_page=True)
    assert (BUILD / "explore.png").stat().st_size > 10_000
    page.close()


def test_a_slider_changes_the_plotted_data(server, browser):
    page = open_page(browser, server + "?swing_z=septic")
    before = source_column(page, "force-N", "B1")
    handle = page.locator(".input-v .noUi-handle").first
    handle.focus()
    for _ in range(10):
        page.keyboard.press("ArrowRight")
    page.wait_for_function("() => location.search.includes('v=0.13')")
    page.wait_for_function(
        "(old) => Bokeh.documents[0].get_model_by_name('force-N').data['B1'].length && "
        "Bokeh.documents[0].get_model_by_name('force-N').data['B1'][5] !== old",
        arg=before[5],
    )
    after, t = source_column(page, "force-N", "B1"), source_column(page, "force-N", "t")
    assert not np.allclose(np.nan_to_num(after), np.nan_to_num(before))
    # The browser's curve is a solve at v = 0.13 at the plotted times (inside the phases).
    gait = quadsym.Gait(v=0.13, swing_z="septic")
    T = quadsym.solve(quadsym.Robot.paper(), gait, [0.0]).T
    inside = np.isfinite(t) & (np.abs(t / T - np.round(t / T)) > 1e-6)
    result = quadsym.solve(quadsym.Robot.paper(), gait, t[inside])
    down = result.support[0]
    np.testing.assert_allclose(after[inside][down], result.N[0][down], rtol=0, atol=1e-9)
    assert np.all(np.isnan(after[inside][~down]))
    page.close()


def test_the_shown_limit_speed_is_the_apis(server, browser):
    query = "swing_z=septic&clearance=0.04&L2=0.42&duty=0.8"
    page = open_page(browser, server + "?" + query)
    robot = quadsym.Robot.paper().replace(L2=0.42)
    gait = quadsym.Gait(swing_z="septic", clearance=0.04, duty=0.8)
    limit = quadsym.limit_speed(robot, gait)
    assert shown_limit(page) == limit.v
    assert page.locator(".v-max").first.inner_text() == f"{limit.v:.5f}"
    assert page.locator(".limit").first.get_attribute("data-leg") == limit.leg
    page.close()


def test_an_invalid_value_shows_the_message_and_keeps_the_plot(server, browser):
    page = open_page(browser, server + "?swing_z=septic")
    before = source_column(page, "force-N", "B2")
    page.get_by_text("Body", exact=True).click()
    box = page.locator(".input-m input").first
    box.fill("-1")
    box.press("Enter")
    message = page.locator(".field-error", has_text="Robot.m must be > 0")
    message.wait_for()
    assert message.first.inner_text() == "Robot.m must be > 0, got -1.0"
    page.wait_for_timeout(500)
    np.testing.assert_array_equal(source_column(page, "force-N", "B2"), before)
    assert shown_limit(page) == quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")).v
    page.close()


def test_a_link_restores_its_design(server, browser):
    page = open_page(browser, server + "?swing_z=septic&clearance=0.05&L2=0.42")
    assert page.locator(".input-swing_z select").first.input_value() == "septic"
    page.get_by_text("Leg geometry", exact=True).click()
    assert page.locator(".input-L2 input").first.input_value() == "0.42"
    robot = quadsym.Robot.paper().replace(L2=0.42)
    assert shown_limit(page) == quadsym.limit_speed(robot, quadsym.Gait(swing_z="septic")).v
    expected = force_data(design_views(Design(robot, quadsym.Gait(swing_z="septic"))), "F_A")["B3"]
    np.testing.assert_allclose(source_column(page, "force-F_A", "B3"), expected, rtol=0, atol=1e-9)
    page.close()


def model(page, name: str, expression: str):
    return page.evaluate(
        f"(name) => {{ const m = Bokeh.documents[0].get_model_by_name(name); return {expression}; }}", name
    )


def test_the_time_slider_moves_the_machine_and_the_cursor(server, browser):
    page = open_page(browser, server + "?swing_z=septic")
    views = design_views(Design(gait=quadsym.Gait(swing_z="septic")))
    legs_before = model(page, "machine-legs", "Array.from(m.data.x[0])")
    page.locator(".time-player input[type=range]").first.focus()
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    frame_time = views.frames.t[3]
    # the three steps reach the server one by one: wait for the last (and the machine drawn after it)
    page.wait_for_function(
        "(t) => Math.abs(Bokeh.documents[0].get_model_by_name('cursor-F_A').location - t) < 1e-9", arg=frame_time
    )
    for quantity in ("N", "F", "F_D", "F_A"):  # one cursor through every force plot
        assert model(page, f"cursor-{quantity}", "m.location") == pytest.approx(frame_time, abs=1e-12)
    from quadsym.explore.figures import machine_data

    expected = machine_data(views, 3)
    np.testing.assert_allclose(model(page, "machine-legs", "Array.from(m.data.x[0])"), expected["legs"]["x"][0])
    assert model(page, "machine-legs", "Array.from(m.data.x[0])") != legs_before
    assert model(page, "machine-feet", "Array.from(m.data.fill)") == expected["feet"]["fill"]
    page.close()


CELL_AT = """([name, x, y]) => {
  const view = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name(name));
  const box = view.canvas_view.el.getBoundingClientRect();
  return [box.left + view.frame.x_scale.compute(x), box.top + view.frame.y_scale.compute(y)];
}"""


def run_sweep(page, x_range: str, y_range: str) -> None:
    """Open the sweep tab, type both ranges ('from, to, points') and run it."""
    page.get_by_text("Sweep", exact=True).click()
    for selector, text in ((".sweep-x-range input", x_range), (".sweep-y-range input", y_range)):
        page.locator(selector).fill(text)
        page.locator(selector).press("Enter")
    page.locator(".sweep-run button").click()


def test_the_sweep_tab_maps_a_sweep_and_a_click_loads_its_cell(server, browser):
    page = open_page(browser, server + "?swing_z=septic")
    run_sweep(page, "0.40, 0.50, 3", "0.14, 0.16, 2")
    page.wait_for_function(
        "() => { const v = Bokeh.documents[0].get_model_by_name('sweep-cells').data.value;"
        " return v.length == 6 && Array.from(v).every(Number.isFinite); }"
    )
    expected = quadsym.sweep(
        quadsym.Robot.paper(), quadsym.Gait(swing_z="septic"), {"h": [0.14, 0.16], "L2": [0.4, 0.45, 0.5]}
    )
    np.testing.assert_array_equal(model(page, "sweep-cells", "Array.from(m.data.value)"), expected.v_max.ravel())
    x, y = page.evaluate(CELL_AT, ["sweep-map", 0.40, 0.14])
    page.mouse.click(x, y)  # the tap tool selects the cell; the server loads its design
    page.wait_for_function("() => location.search.includes('L2=0.4&') && location.search.includes('h=0.14')")
    robot = quadsym.Robot.paper().replace(L2=0.4, h=0.14)
    assert shown_limit_when(page, quadsym.limit_speed(robot, quadsym.Gait(swing_z="septic")).v)
    page.close()


def shown_limit_when(page, value: float) -> bool:
    """Wait until the page shows the limit speed ``value`` (True), or time out."""
    page.locator(f'.limit[data-v-max="{value!r}"]').first.wait_for()
    return shown_limit(page) == value


def test_the_design_downloads_as_toml_and_a_robot_file_loads(server, browser, tmp_path):
    from quadsym.model.robotfile import setup_from_toml

    page = open_page(browser, server + "?swing_z=septic&L2=0.42&y_D=-0.3,0.3,-0.3,0.3")
    page.get_by_text("Robot file", exact=True).click()
    with page.expect_download() as download:
        page.locator(".download-toml button").click()
    text = Path(download.value.path()).read_text()
    robot, gait_fields = setup_from_toml(text)
    assert robot == quadsym.Robot.paper().replace(L2=0.42, y_D=(-0.3, 0.3, -0.3, 0.3))
    assert quadsym.Gait(**gait_fields) == quadsym.Gait(swing_z="septic")
    other = tmp_path / "other.toml"
    other.write_text('L2 = 0.44\nh = 0.16\n\n[gait]\nswing_z = "septic"\nclearance = 0.04\n')
    page.locator(".upload-toml input[type=file]").set_input_files(str(other))
    page.wait_for_function("() => location.search.includes('L2=0.44') && location.search.includes('clearance=0.04')")
    robot = quadsym.Robot.paper().replace(L2=0.44, h=0.16)
    assert shown_limit_when(page, quadsym.limit_speed(robot, quadsym.Gait(swing_z="septic", clearance=0.04)).v)
    page.close()


def test_the_design_downloads_as_mjcf_mujoco_loads(server, browser, tmp_path):
    """The MJCF button beside the TOML one: the design shown, with a keyframe a quarter
    into each phase whose ctrl are quadsym's thrusts there (lateral friction)."""
    mujoco = pytest.importorskip("mujoco")
    page = open_page(browser, server + "?swing_z=septic&L2=0.42&m=60")
    page.get_by_text("Robot file", exact=True).click()
    with page.expect_download() as download:
        page.locator(".download-mjcf button").click()
    assert download.value.suggested_filename == "design.xml"
    model = mujoco.MjModel.from_xml_path(str(download.value.path()))
    robot = quadsym.Robot.paper().replace(L2=0.42, m=60.0)
    gait = quadsym.Gait(swing_z="septic")
    assert mujoco.mj_getTotalmass(model) == pytest.approx(robot.total_mass, rel=1e-14)
    assert model.nkey == 4
    result = quadsym.solve(robot, gait, model.key_time, lateral=True)
    np.testing.assert_array_equal(model.key_ctrl[:, 1::2], result.F_A.T)
    page.close()


def type_speed(page, v: float) -> None:
    """Type a speed into the box beside its slider and wait for the page to show its views."""
    box = page.locator(".typed-v input").first
    box.fill(repr(v))
    box.press("Enter")
    page.locator(f'.limit[data-v="{v!r}"]').first.wait_for()


def test_back_and_forward_show_the_designs_they_pass(server, browser):
    page = open_page(browser, server + "?swing_z=septic")
    for v in (0.1, 0.14):
        type_speed(page, v)
    assert page.evaluate("location.search") == "?v=0.14&swing_z=septic"
    page.go_back()
    page.locator('.limit[data-v="0.1"]').first.wait_for()
    assert page.evaluate("location.search") == "?v=0.1&swing_z=septic"
    assert page.locator(".typed-v input").first.input_value() == "0.1"
    expected = force_data(design_views(Design(gait=quadsym.Gait(v=0.1, swing_z="septic"))), "N")["B1"]
    np.testing.assert_allclose(source_column(page, "force-N", "B1"), expected, rtol=0, atol=1e-9)
    page.go_forward()
    page.locator('.limit[data-v="0.14"]').first.wait_for()
    page.go_back()
    page.go_back()
    page.locator('.limit[data-v="0.12"]').first.wait_for()
    assert page.evaluate("location.search") == "?swing_z=septic"
    assert page.locator(".typed-v input").first.input_value() == "0.12"
    page.close()


def test_eight_pages_at_once_each_show_their_own_design(server, browser):
    """Eight sessions opened together, each typing its own speed: every page shows the
    API's curves and limit speed for its own design, none another's."""
    pages = []
    for _ in range(8):
        page = browser.new_page()
        page.set_default_timeout(PAGE_TIMEOUT_MS)
        page.goto(server + "?swing_z=septic&duty=0.8")
        pages.append(page)
    speeds = [0.05 + 0.01 * i for i in range(8)]
    for page in pages:
        page.wait_for_selector(".v-max")
    for page, v in zip(pages, speeds):  # all typed before any is awaited
        box = page.locator(".typed-v input").first
        box.fill(repr(v))
        box.press("Enter")
    for page, v in zip(pages, speeds):
        page.locator(f'.limit[data-v="{v!r}"]').first.wait_for()
        gait = quadsym.Gait(swing_z="septic", duty=0.8, v=v)
        expected = force_data(design_views(Design(gait=gait)), "F_A")["B2"]
        np.testing.assert_allclose(source_column(page, "force-F_A", "B2"), expected, rtol=0, atol=1e-9)
        assert shown_limit(page) == quadsym.limit_speed(quadsym.Robot.paper(), gait).v
    for page in pages:
        page.close()


def server_cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def test_a_page_closed_during_its_sweep_stops_the_sweep(server, server_pid, browser):
    """The server's CPU while the sweep runs, then after its page closed and the session
    ended: a sweep left running would keep using about as much."""
    from quadsym.explore.server import SESSION_CHECK_MS, SESSION_LINGER_MS

    # four feet down and the friction-ratio split: 10 000 slow cases, far more than the test's seconds
    page = open_page(browser, server + "?swing_z=septic&duty=0.9&criterion=friction-ratio")
    run_sweep(page, "0.40, 0.50, 100", "0.12, 0.20, 100")
    page.wait_for_function(
        "() => Array.from(Bokeh.documents[0].get_model_by_name('sweep-cells').data.value).some(Number.isFinite)"
    )
    before = server_cpu_seconds(server_pid)
    time.sleep(3.0)
    running = server_cpu_seconds(server_pid) - before
    done = page.evaluate(
        "() => Array.from(Bokeh.documents[0].get_model_by_name('sweep-cells').data.value)"
        ".filter(Number.isFinite).length"
    )
    assert done < 5000, f"the sweep was half done ({done} cases) before its page closed: too quick to test"
    page.close()
    time.sleep((SESSION_LINGER_MS + SESSION_CHECK_MS) / 1e3 + 3.0)  # the session ended, its row finished
    before = server_cpu_seconds(server_pid)
    time.sleep(3.0)
    after = server_cpu_seconds(server_pid) - before
    assert after < 0.25 * running, (
        f"the server used {after:.2f} s of CPU in 3 s after its page closed ({running:.2f} s while the sweep ran)"
    )
