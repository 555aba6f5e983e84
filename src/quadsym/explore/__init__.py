"""``quadsym explore``: the design studio in the browser (HoloViz Panel on Bokeh).

``views`` computes what is shown from the API alone, ``sweeping`` runs a sweep in a
background thread, ``app`` lays out the page and ``server`` serves it.  Panel is the
optional extra ``quadsym[explore]``; everything but ``app`` and ``server`` works without it.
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
