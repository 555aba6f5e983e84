"""The robot in the MuJoCo physics engine: an MJCF model of the machine (``mjcf``) built
from the derivation's own mass layout (``tree``), the planned states quadsym's forces
drive it through (``plan``), the engine's check of those forces (``check``) and a
simulation under feed-forward plus PD (``simulate``).

MuJoCo is the optional extra ``sim`` (``pip install 'quadsym[sim]'``, part of
``make install``); only ``check`` and ``simulate`` import it, through ``require_mujoco``.
"""

from __future__ import annotations

import os

MISSING = "needs the MuJoCo physics engine, the optional extra 'sim': pip install 'quadsym[sim]' (or make install)"


def require_mujoco(what: str):
    """The ``mujoco`` module, or a one-line ImportError naming the extra.  Without a
    display, MuJoCo's renderer is asked for headless EGL (MUJOCO_GL, if unset): it picks
    its OpenGL when first imported."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError:
        raise ImportError(f"{what} {MISSING}") from None
    return mujoco
