"""The explorer's design builds: off the server's event loop, the latest first, and
stopped when their page has gone.

A page asks for a design's views (``request``) and gets them back through
``deliver``, which the server points at the page's own document thread.  Each page
has at most one build running and one waiting: a newer request replaces the waiting
one, so a dragged slider never queues a backlog.  Builds share a pool (one thread per
core: most of a build runs in kernels that release the GIL) and a cache of recent designs, so a reloaded page,
or a second page on the same design, costs nothing.  A closed page cancels its builds:
a waiting one never starts, a running one stops at its next stage.

``InlineBuilds`` has the same interface and builds at once in the caller's thread (a
notebook, the tests)."""

from __future__ import annotations

import logging
import os
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from functools import partial

from quadsym.explore import one_line
from quadsym.explore.views import design_views

LOG = logging.getLogger("quadsym.explore")
# Designs whose views are kept (a few hundred kB each: a bound, not a leak).
CACHED_DESIGNS = 32


class BuildCancelled(Exception):
    """A build stopped because its page has closed."""


class ViewCache:
    """The views of the last CACHED_DESIGNS designs, shared by every page (thread-safe)."""

    def __init__(self, size: int = CACHED_DESIGNS):
        self.size = size
        self._views: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0

    @staticmethod
    def _key(design):
        try:
            hash(design)
        except TypeError:  # a field the cache cannot key on: built every time
            return None
        return design

    def get(self, design):
        key = self._key(design)
        with self._lock:
            views = self._views.get(key) if key is not None else None
            if views is not None:
                self._views.move_to_end(key)
                self.hits += 1
            return views

    def put(self, design, views) -> None:
        key = self._key(design)
        if key is None:
            return
        with self._lock:
            self._views[key] = views
            self._views.move_to_end(key)
            while len(self._views) > self.size:
                self._views.popitem(last=False)

    def __len__(self) -> int:
        return len(self._views)


_SHARED: dict = {}
_SHARED_LOCK = threading.Lock()


def shared_pool() -> ThreadPoolExecutor:
    """The process's build threads, one per core (made on first use)."""
    with _SHARED_LOCK:
        if "pool" not in _SHARED:
            _SHARED["pool"] = ThreadPoolExecutor(max_workers=os.cpu_count() or 2, thread_name_prefix="quadsym-build")
        return _SHARED["pool"]


def shared_cache() -> ViewCache:
    with _SHARED_LOCK:
        return _SHARED.setdefault("cache", ViewCache())


def build(design, cache: ViewCache | None, go_on):
    """A design's views, from the cache when it holds them."""
    views = cache.get(design) if cache is not None else None
    if views is None:
        views = design_views(design, go_on=go_on)
        if cache is not None:
            cache.put(design, views)
    return views


class InlineBuilds:
    """Builds at once, in the caller's thread: ``on_views(views)`` or ``on_refused(error)``
    has run when ``request`` returns."""

    def __init__(self, cache: ViewCache | None = None):
        self.cache = cache
        self.closed = False

    def request(self, design, on_views, on_refused) -> None:
        if self.closed:
            return
        try:
            views = build(design, self.cache, lambda: None)
        except ValueError as exc:
            on_refused(exc)
            return
        on_views(views)

    @property
    def busy(self) -> bool:
        return False

    def close(self) -> None:
        self.closed = True


class PageBuilds:
    """One page's builds on a shared pool: one running, the newest request waiting.

    ``deliver(callback)`` runs a callback where the page may change its models (on a
    server: the session's document thread); ``on_views``/``on_refused`` arrive there."""

    def __init__(self, deliver, pool: ThreadPoolExecutor | None = None, cache: ViewCache | None = None):
        self._deliver = deliver
        self._pool = pool if pool is not None else shared_pool()
        self.cache = cache if cache is not None else shared_cache()
        self._lock = threading.Lock()
        self._waiting = None
        self._running = False
        self.closed = False
        self.built = 0  # builds delivered
        self.cancelled = 0

    def request(self, design, on_views, on_refused) -> None:
        with self._lock:
            if self.closed:
                return
            self._waiting = (design, on_views, on_refused)  # replaces an older waiting one
            if not self._running:
                self._start_locked()

    @property
    def busy(self) -> bool:
        with self._lock:
            return self._running or self._waiting is not None

    def close(self) -> None:
        """The page has gone: nothing more starts, the running build stops at its next stage."""
        with self._lock:
            self.closed = True
            self._waiting = None

    def _start_locked(self) -> None:
        job, self._waiting, self._running = self._waiting, None, True
        try:
            self._pool.submit(self._build, job)
        except RuntimeError:  # the pool has shut down: the server is stopping
            self._running = False

    def _go_on(self) -> None:
        if self.closed:
            raise BuildCancelled

    def _build(self, job) -> None:
        design, on_views, on_refused = job
        outcome = None
        try:
            outcome = partial(on_views, build(design, self.cache, self._go_on))
        except BuildCancelled:
            self.cancelled += 1
        except ValueError as exc:
            outcome = partial(on_refused, exc)
        except Exception as exc:  # noqa: BLE001 - one line in the log, never a traceback
            LOG.error("internal error building a design (%s: %s)", type(exc).__name__, one_line(exc))
            outcome = partial(on_refused, ValueError(f"internal error ({type(exc).__name__}: {one_line(exc)})"))
        # Delivered before the next build starts: the page sees its designs in order.
        if outcome is not None and not self.closed:
            self.built += 1
            try:
                self._deliver(outcome)
            except Exception as exc:  # noqa: BLE001 - a document that has just closed
                LOG.info("a build's views were not delivered (%s: %s)", type(exc).__name__, one_line(exc))
        with self._lock:
            self._running = False
            if self._waiting is not None and not self.closed:
                self._start_locked()


__all__ = ["CACHED_DESIGNS", "BuildCancelled", "InlineBuilds", "PageBuilds", "ViewCache", "build", "shared_cache"]
