"""The page's address and the browser's history: a design change adds an entry, and
Back or Forward tells the server which design's address the browser went to.

Panel's own location pushes an entry for each change but never hears of Back or
Forward, so the page changed its address and not its design."""

from __future__ import annotations

import param
from panel.custom import JSComponent


class BrowserHistory(JSComponent):
    """search: the query string of the design shown (server to browser; an entry is
    pushed when it differs from the address's); popped: the address's query string
    after Back or Forward (browser to server)."""

    search = param.String(default="", doc="the design's query string, without '?'")
    popped = param.String(default="", doc="the query string Back or Forward went to, without '?'")

    _esm = """
export function render({ model }) {
  const query = () => window.location.search.replace(/^[?]/, "")
  model.on("search", () => {
    if (model.search !== query()) {
      const search = model.search ? "?" + model.search : ""
      window.history.pushState({}, "", window.location.pathname + search + window.location.hash)
    }
  })
  const popped = () => { model.popped = "?" + query() }
  window.addEventListener("popstate", popped)
  model.on("remove", () => window.removeEventListener("popstate", popped))
  const mark = document.createElement("span")
  mark.className = "browser-history"
  return mark
}
"""


__all__ = ["BrowserHistory"]
