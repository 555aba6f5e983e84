"""Regenerate ``generated/`` (``make derive``) or check it (``make check-generated``).

python -m derive                 write generated/ (only files whose text changed)
python -m derive --check         regenerate in memory and diff against generated/
python -m derive --check --dir D diff against directory D instead
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .emit import BANNER, REGENERATE, diff_trees, render_module, write_if_changed
from .kernels import KERNEL_MODULES

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"

PACKAGE_INIT = BANNER + '"""Kernels emitted by quadsym\'s derivation; importable as quadsym.generated."""\n'


def generate() -> dict[str, str]:
    """File name -> text of every generated file.  The single generator."""
    texts = {"__init__.py": PACKAGE_INIT}
    for filename, (doc, factory, block_points) in KERNEL_MODULES.items():
        texts[filename] = render_module(doc, factory(), block_points)
    return texts


def write(directory: Path) -> list[str]:
    texts = generate()
    changed = [name for name, text in texts.items() if write_if_changed(directory / name, text)]
    stale = [p for p in sorted(directory.glob("*.py")) if p.name not in texts]
    for path in stale:
        path.unlink()
    return changed + [p.name for p in stale]


def check(directory: Path) -> str:
    """Empty string when ``directory`` matches the derivation, else a unified diff."""
    return diff_trees(generate(), directory)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="diff instead of writing")
    parser.add_argument("--dir", type=Path, default=GENERATED, help="generated directory (default: generated/)")
    args = parser.parse_args(argv)
    if args.check:
        diff = check(args.dir)
        if diff:
            sys.stdout.write(diff)
            print(f"\n{args.dir} is out of date with the derivation. Run `{REGENERATE}` and commit the result.")
            return 1
        print(f"{args.dir}: up to date with the derivation.")
        return 0
    changed = write(args.dir)
    print(f"{args.dir}: " + (f"updated {', '.join(changed)}" if changed else "unchanged"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
