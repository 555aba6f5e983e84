"""``quadsym explore``: the design studio in the browser (HoloViz Panel on Bokeh).

``views`` computes what is shown from the API alone and ``sweeping`` runs a sweep in a
background thread; neither needs Panel.  ``inputs`` and ``figures`` are the page's
widgets and Bokeh figures, ``app`` lays out the page and ``server`` serves it: these
need the optional extra ``quadsym[explore]`` (Panel, which brings Bokeh).
"""

EXTRA = "pip install 'quadsym[explore]'"


def one_line(message) -> str:
    """An error or warning as the page shows it: one line."""
    return " ".join(str(message).split())


def require_panel():
    """The panel module, or an ImportError that says which extra to install."""
    try:
        import panel
    except ImportError:
        raise ImportError(f"quadsym explore needs HoloViz Panel, the optional extra: {EXTRA}") from None
    return panel
