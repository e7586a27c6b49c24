"""Figures: risk-contour maps, plans, calibration plots (matplotlib, no display needed)."""
