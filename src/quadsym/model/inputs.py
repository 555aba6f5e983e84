"""Strict checks of user input: every message names the parameter, says what is
allowed and echoes at most about 80 characters of the value."""

from __future__ import annotations

import math
import numbers

import numpy as np

ECHO_LIMIT = 80


def short(value, limit: int = ECHO_LIMIT) -> str:
    """repr(value) on one line (an array's repr spans several), cut to about ``limit`` characters."""
    try:
        text = repr(value)
    except Exception:  # a broken __repr__ must not hide the real error
        text = f"<{type(value).__name__}>"
    return clip(text, limit)


def clip(text: str, limit: int = ECHO_LIMIT) -> str:
    """Plain text on one line, cut to about ``limit`` characters."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def real(name: str, value) -> float:
    """A finite real number (int or float, not bool) as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {short(value)}")
    try:
        result = float(value)
    except OverflowError:
        raise ValueError(f"{name} must be a finite real number; {short(value)} is too large for a float") from None
    if not math.isfinite(result):
        raise ValueError(f"{name} must be finite, got {short(value)}")
    return result


def flag(name: str, value) -> bool:
    """A real bool (True or False), not a number or a string."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {short(value)}")
    return bool(value)


def choice(name: str, value, choices) -> str:
    """One of the names in ``choices``."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {short(value)}")
    return value


def real_sequence(name: str, value, length: int | None = None, order: str = "") -> tuple:
    """A list, tuple or 1-D array of real numbers (``length`` of them when given,
    ``order`` naming what they stand for, e.g. " (B1..B4)")."""
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise ValueError(f"{name} must be a 1-D sequence of numbers, got an array of shape {value.shape}")
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        what = f"a sequence of {length} numbers{order}" if length else "a sequence of numbers"
        raise ValueError(f"{name} must be {what} (a list or tuple), got {short(value)}")
    if length is not None and len(value) != length:
        raise ValueError(f"{name} must hold {length} numbers{order}, got {len(value)}: {short(value)}")
    return tuple(real(f"{name}[{i}]", v) for i, v in enumerate(value))


def thread_cap(value) -> int | None:
    """An optional cap on threads: None, or a whole number >= 1."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise ValueError(f"threads must be a whole number >= 1, got {short(value)}")
    return value
