"""Figures, curves, animation, the paper's report and printed tables."""
