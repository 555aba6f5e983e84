"""Serving the explorer: a Bokeh server (through Panel) on one address and port, a
fresh ``Explorer`` per browser session, its design from the link's query string.

A page answers at once: its design is built once the browser shows it, on the build
threads (``explore.builds``), never on the event loop.  A session whose browser has
gone is ended within SESSION_LINGER_MS + SESSION_CHECK_MS, and that stops its builds
and its sweep."""

from __future__ import annotations

import logging
import warnings
from urllib.parse import urlencode

from panel.io.state import set_curdoc

from quadsym.dynamics.api import GaitWarning
from quadsym.explore import require_panel
from quadsym.explore.builds import PageBuilds
from quadsym.present.links import Design

# How long a session without a browser lives, and how often the server looks for such
# sessions [ms] (Bokeh's defaults, 15 s and 17 s, left a reloading client's builds running).
SESSION_LINGER_MS = 5000
SESSION_CHECK_MS = 1000


def session_query(arguments: dict) -> str:
    """The query string of a session's request arguments (name -> list of bytes)."""
    return urlencode(
        [(name, value.decode("utf-8", "replace")) for name, values in arguments.items() for value in values],
        safe=",",
    )


def deliver_to(document):
    """A callback runner onto ``document``'s thread, with Panel's current document set."""

    def deliver(callback) -> None:
        def run() -> None:
            with set_curdoc(document):
                callback()

        document.add_next_tick_callback(run)  # Bokeh's one thread-safe Document method

    return deliver


def make_server(start: Design, host: str = "127.0.0.1", port: int = 0, auth: dict | None = None):
    """A Bokeh server, not yet started, serving the explorer at '/' (port 0: a free one).
    ``auth``: Panel's basic authentication (basic_auth, cookie_secret), or None."""
    pn = require_panel()
    from panel.io.server import get_server

    from quadsym.explore.app import Explorer

    # Tornado logs every closed websocket as a warning; the explorer says what matters itself.
    logging.getLogger("tornado.access").setLevel(logging.ERROR)
    # The page shows each solve's warnings beside its views (DesignViews.notes), not in the log;
    # set once here, before any thread starts, as the warnings filters are the process's.
    warnings.filterwarnings("ignore", category=GaitWarning)

    def page():
        builds = PageBuilds(deliver_to(pn.state.curdoc))
        explorer = Explorer(start, session_query(pn.state.session_args or {}), builds=builds)
        pn.state.on_session_destroyed(lambda _context: explorer.close())
        pn.state.onload(explorer.begin)
        return explorer.layout

    return get_server(
        {"/": page},
        address=host,
        port=port,
        show=False,
        start=False,
        verbose=False,
        title="quadsym explore",
        location=False,  # the page keeps its own address (explore.history)
        check_unused_sessions_milliseconds=SESSION_CHECK_MS,
        unused_session_lifetime_milliseconds=SESSION_LINGER_MS,
        **(auth or {}),
    )


def url_of(server) -> str:
    return f"http://{server.address or 'localhost'}:{server.port}/"


__all__ = ["make_server", "session_query", "url_of"]
