"""Serving the explorer: a Bokeh server (through Panel) on one address and port, a
fresh ``Explorer`` per browser session, its design from the link's query string."""

from __future__ import annotations

import logging
import warnings
from urllib.parse import urlencode

from quadsym.dynamics.api import GaitWarning
from quadsym.explore import require_panel
from quadsym.present.links import Design


def session_query(arguments: dict) -> str:
    """The query string of a session's request arguments (name -> list of bytes)."""
    return urlencode(
        [(name, value.decode("utf-8", "replace")) for name, values in arguments.items() for value in values],
        safe=",",
    )


def make_server(start: Design, host: str = "127.0.0.1", port: int = 0):
    """A Bokeh server, not yet started, serving the explorer at '/' (port 0: a free one)."""
    pn = require_panel()
    from panel.io.server import get_server

    from quadsym.explore.app import Explorer

    # Tornado logs every closed websocket as a warning; the explorer says what matters itself.
    logging.getLogger("tornado.access").setLevel(logging.ERROR)
    # The page shows each solve's warnings beside its views (DesignViews.notes), not in the log;
    # set once here, before any thread starts, as the warnings filters are the process's.
    warnings.filterwarnings("ignore", category=GaitWarning)

    def page():
        explorer = Explorer(start, session_query(pn.state.session_args or {}))
        pn.state.on_session_destroyed(lambda _context: explorer.close())
        return explorer.layout

    return get_server(
        {"/": page}, address=host, port=port, show=False, start=False, verbose=False, title="quadsym explore"
    )


def url_of(server) -> str:
    return f"http://{server.address or 'localhost'}:{server.port}/"


__all__ = ["make_server", "session_query", "url_of"]
