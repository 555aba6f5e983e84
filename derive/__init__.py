"""SymPy derivation of quadsym's numba kernels.  Entry point: ``python -m derive``."""
