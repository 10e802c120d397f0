"""Plots, videos and replay viewers."""

from navrl.viz.terrain_plot import plot_slope_histogram, plot_terrain

__all__ = ["plot_slope_histogram", "plot_terrain"]
