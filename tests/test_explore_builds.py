"""The explorer's design builds (explore/builds.py): the newest request first, a closed
page's builds stopped, the shared cache bounded, and a page on build threads that
shows its design only after ``begin``; the server's memory over many updates."""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

import quadsym
from quadsym.explore import builds as builds_module
from quadsym.explore.app import Explorer
from quadsym.explore.builds import BuildCancelled, PageBuilds, ViewCache
from quadsym.explore.views import design_views
from quadsym.present.links import Design

SEPTIC = quadsym.Gait(swing_z="septic")


class HeldPool:
    """A pool that runs a submitted job only when told (``run_next``)."""

    def __init__(self):
        self.jobs = []

    def submit(self, function, *args):
        self.jobs.append((function, args))

    def run_next(self) -> None:
        function, args = self.jobs.pop(0)
        function(*args)


def speeds(count: int) -> list:
    return [Design(gait=quadsym.Gait(swing_z="septic", v=0.10 + 0.001 * i)) for i in range(count)]


def test_a_page_builds_its_newest_request_and_skips_the_ones_in_between():
    pool, delivered = HeldPool(), []
    page = PageBuilds(lambda callback: callback(), pool=pool, cache=ViewCache())
    designs = speeds(4)
    for design in designs:
        page.request(design, lambda views: delivered.append(views.design), lambda exc: delivered.append(exc))
    assert len(pool.jobs) == 1 and page.busy  # the first runs, the fourth waits, two were replaced
    pool.run_next()
    assert delivered == [designs[0]] and len(pool.jobs) == 1
    pool.run_next()
    assert delivered == [designs[0], designs[3]] and not pool.jobs and not page.busy
    assert page.built == 2


def test_a_refused_design_reaches_its_page_as_the_apis_message():
    pool, refused = HeldPool(), []
    page = PageBuilds(lambda callback: callback(), pool=pool, cache=ViewCache())
    bad = Design(robot=quadsym.Robot.paper().replace(x_stroke=0.01), gait=SEPTIC)  # too short a stroke
    with pytest.raises(ValueError) as api:
        quadsym.solve(bad.robot, bad.gait, [0.0])
    page.request(bad, lambda views: refused.append(views), refused.append)
    pool.run_next()
    assert [str(exc) for exc in refused] == [str(api.value)]


def test_design_views_stops_at_the_stage_its_page_asks_it_to():
    calls = []

    def go_on():
        calls.append(len(calls))
        if len(calls) == 3:
            raise BuildCancelled

    with pytest.raises(BuildCancelled):
        design_views(Design(gait=SEPTIC), go_on=go_on)
    assert calls == [0, 1, 2]
    every = []
    design_views(Design(gait=SEPTIC), go_on=lambda: every.append(1))
    assert len(every) == 6  # curves | frames | solve | limit speed | energy | slope up | slope down


def test_a_closed_page_stops_its_running_build_and_starts_no_other(monkeypatch):
    entered, release = threading.Event(), threading.Event()
    stages = []

    def slow_views(design, go_on):
        entered.set()
        release.wait(timeout=60)
        stages.append("after the wait")
        go_on()  # the next stage: raises for a closed page
        stages.append("went on")
        return design

    monkeypatch.setattr(builds_module, "design_views", slow_views)
    delivered = []
    with ThreadPoolExecutor(max_workers=1) as pool:
        page = PageBuilds(lambda callback: callback(), pool=pool, cache=ViewCache())
        first, second = speeds(2)
        page.request(first, delivered.append, delivered.append)
        assert entered.wait(timeout=60)
        page.request(second, delivered.append, delivered.append)
        page.close()
        release.set()
    assert stages == ["after the wait"] and delivered == [] and page.cancelled == 1 and page.built == 0
    page.request(first, delivered.append, delivered.append)  # a closed page takes no new request
    assert not page.busy and delivered == []


def test_the_cache_gives_a_design_once_built_and_keeps_only_the_newest():
    cache = ViewCache(size=3)
    designs = speeds(5)
    for design in designs:
        cache.put(design, design.gait.v)
    assert len(cache) == 3 and cache.get(designs[0]) is None and cache.get(designs[1]) is None
    assert [cache.get(d) for d in designs[2:]] == [d.gait.v for d in designs[2:]] and cache.hits == 3
    equal = Design(gait=quadsym.Gait(swing_z="septic", v=designs[4].gait.v))  # equal, not the same object
    assert cache.get(equal) == designs[4].gait.v


def test_a_second_page_on_the_same_design_is_served_from_the_cache():
    cache, pool = ViewCache(), HeldPool()
    shown = []
    for _ in range(2):
        page = PageBuilds(lambda callback: callback(), pool=pool, cache=cache)
        page.request(Design(gait=SEPTIC), shown.append, shown.append)
        pool.run_next()
    assert shown[0] is shown[1] and cache.hits == 1


def test_a_page_on_build_threads_shows_its_design_only_after_begin():
    pool = HeldPool()
    explorer = Explorer(Design(gait=SEPTIC), builds=PageBuilds(lambda callback: callback(), pool=pool))
    assert explorer.views is None and not pool.jobs
    assert "computing the design" in explorer.summary.object and "computing" in explorer.status_text
    explorer.begin()
    assert len(pool.jobs) == 1 and explorer.views is None
    pool.run_next()
    limit = quadsym.limit_speed(quadsym.Robot.paper(), SEPTIC)
    assert explorer.views.limit == limit and f'data-v-max="{limit.v!r}"' in explorer.summary.object
    # a slider dragged over three values while one build runs: the last is shown next
    slider = explorer.inputs["v"].widgets[0]
    for v in (0.13, 0.14, 0.15):
        slider.value = v
    assert len(pool.jobs) == 1
    pool.run_next()
    assert explorer.views.design.gait.v == 0.13
    pool.run_next()
    assert explorer.views.design.gait.v == 0.15 and not pool.jobs
    assert f'data-v="{0.15!r}"' in explorer.summary.object
    explorer.close()
    slider.value = 0.11
    assert not pool.jobs and explorer.views.design.gait.v == 0.15


def test_a_closed_page_stops_its_sweep():
    explorer = Explorer(Design(gait=SEPTIC))
    explorer.sweep_x_range.value = "0.40, 0.50, 21"
    explorer.sweep_y_range.value = "0.12, 0.18, 40"
    assert explorer.start_sweep()
    explorer.close()
    explorer.job.join(timeout=600)
    assert explorer.job.finished and explorer.job.done < explorer.job.rows


def resident_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS in /proc/self/status")


def test_the_memory_stays_flat_over_many_updates():
    """300 slider changes over 200 speeds (the cache full and turning over): the page
    and the cache hold what they show, not a history."""
    explorer = Explorer(Design(gait=SEPTIC))
    slider = explorer.inputs["v"].widgets[0]
    values = [0.08 + 0.0002 * (i % 200) for i in range(400)]
    for v in values[:100]:  # the cache filled, the allocator warm
        slider.value = v
    before = resident_mb()
    for v in values[100:]:
        slider.value = v
    grown = resident_mb() - before
    assert explorer.views.design.gait.v == values[-1]
    assert grown < 20.0, f"the resident memory grew by {grown:.1f} MB over 300 updates"
