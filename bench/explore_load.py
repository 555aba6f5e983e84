"""``quadsym explore`` under load: eight browser pages at once, each moving its speed
slider; the server's memory over 1000 updates; a page closed during its sweep.

The server is the command itself (``quadsym explore --no-browser --port 0``) and the
pages are Debian's chromium, headless, driven by Playwright: both run on this machine,
so the pages' own drawing shares its cores with the server.  An update's time is
measured in the page, from the slider's new value to the page holding the views of
that value (the summary's ``data-v``), and in the server, from the change's arrival to
its views applied (the page's status line), which leaves out the pages' own drawing
and their share of the cores.  ``python bench/explore_load.py`` runs it alone."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

PAGES = 8
UPDATES_PER_PAGE = 15  # the timed run: 120 updates
MEMORY_UPDATES = 1000
THINK_MS = 150  # a designer's pause between two moves
# Eight pages in one headless browser: none of them a background tab, whose timers and
# drawing the browser would slow to a crawl.
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
]

# In the page: move the speed slider `count` times, each time waiting for the views of
# the new value; the times [ms] land in window.quadsymLoad, each as (in the page, in
# the server: from the change's arrival to its views applied, as the status line says).
MOVE_SLIDER = r"""([count, base, think]) => {
  const models = [...Bokeh.documents[0].all_models];
  const slider = models.find(m => m.css_classes && m.css_classes.includes("input-v"));
  const summary = models.find(m => m.css_classes && m.css_classes.includes("summary"));
  const status = models.find(m => m.css_classes && m.css_classes.includes("status"));
  const sleep = ms => new Promise(done => setTimeout(done, ms));
  window.quadsymLoad = null;
  (async () => {
    const times = [];
    for (let i = 0; i < count; i++) {
      const v = Math.round(1000 * (base + 0.001 * (i % 9 + 1))) / 1000;
      const mark = `data-v=&quot;${v}&quot;`;
      const start = performance.now();
      slider.value = v;
      while (!summary.text.includes(mark)) await sleep(2);
      const server = /design shown \((\d+) ms\)/.exec(status.text);
      times.push([performance.now() - start, server ? Number(server[1]) : NaN]);
      await sleep(think);
    }
    window.quadsymLoad = times;
  })();
}"""


def resident_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start_server():
    process = subprocess.Popen(
        [sys.executable, "-m", "quadsym", "explore", "--no-browser", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env={**os.environ, "QUADSYM_COMPILE_NOTICE": "0"},
    )
    match = re.search(r"serving (http://\S+/)", process.stdout.readline())
    if not match:
        process.kill()
        raise RuntimeError("quadsym explore did not start")
    return process, match.group(1)


def move_sliders(pages, count: int) -> list:
    """Every page moves its slider ``count`` times, all at once; the update times [ms]."""
    for index, page in enumerate(pages):
        page.evaluate(MOVE_SLIDER, [count, 0.05 + 0.01 * index, THINK_MS])
    times = []
    for page in pages:
        page.wait_for_function("() => window.quadsymLoad !== null", timeout=600_000, polling=100)
        times += page.evaluate("window.quadsymLoad")
    return times


def idle_after(pid: int, limit_s: float = 60.0) -> float:
    """Seconds until the process uses under 5 % of a core over half a second."""
    start = time.perf_counter()
    while time.perf_counter() - start < limit_s:
        before = cpu_seconds(pid)
        time.sleep(0.5)
        if cpu_seconds(pid) - before < 0.025:
            return time.perf_counter() - start - 0.5
    return float("inf")


def measure() -> dict:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return {"peer_note_explore_load": "playwright (the dev extra) is not installed"}
    chromium = os.environ.get("QUADSYM_CHROMIUM") or shutil.which("chromium")
    if not chromium:
        return {"peer_note_explore_load": "Debian's chromium is missing (make browser installs it)"}
    process, url = start_server()
    results = {}
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
            pages = []
            for _ in range(PAGES):
                page = browser.new_page(viewport={"width": 1400, "height": 1000})
                page.set_default_timeout(600_000)
                page.goto(url + "?swing_z=septic")
                pages.append(page)
            for page in pages:
                page.wait_for_selector(".v-max")
            move_sliders(pages, 3)  # every kernel loaded, every page drawn once
            times = np.array(move_sliders(pages, UPDATES_PER_PAGE))
            for column, where in ((0, "page"), (1, "server")):
                values = times[:, column]
                results[f"explore_8_pages_{where}_update_ms_median"] = float(np.median(values))
                results[f"explore_8_pages_{where}_update_ms_p95"] = float(np.percentile(values, 95))
                results[f"explore_8_pages_{where}_update_ms_max"] = float(values.max())
            results["explore_8_pages_updates"] = int(times.shape[0])
            before = resident_mb(process.pid)
            move_sliders(pages, MEMORY_UPDATES // PAGES)
            results["explore_memory_growth_mb_1000_updates"] = resident_mb(process.pid) - before
            results["explore_server_mb"] = resident_mb(process.pid)
            for page in pages[1:]:
                page.close()
            page = pages[0]
            page.get_by_text("Sweep", exact=True).click()
            for selector, text in (
                (".sweep-x-range input", "0.40, 0.50, 60"),
                (".sweep-y-range input", "0.12, 0.20, 80"),
            ):
                page.locator(selector).fill(text)
                page.locator(selector).press("Enter")
            page.locator(".sweep-run button").click()
            page.wait_for_function(
                "() => Array.from(Bokeh.documents[0].get_model_by_name('sweep-cells').data.value).some(Number.isFinite)"
            )
            page.close()
            results["explore_closed_sweep_idle_s"] = idle_after(process.pid)
            browser.close()
    finally:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        process.stdout.close()
    return results


if __name__ == "__main__":
    print(json.dumps(measure(), indent=1))
