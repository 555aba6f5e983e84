"""The output directory of a command."""

from __future__ import annotations

from pathlib import Path


def out_directory(text: str) -> Path:
    """--out as a directory (made when the files are written), checked."""
    if not text.strip():
        raise ValueError("--out must name a directory, got an empty string")
    directory = Path(text)
    if directory.exists() and not directory.is_dir():
        raise ValueError(f"--out {text} exists and is not a directory")
    return directory
