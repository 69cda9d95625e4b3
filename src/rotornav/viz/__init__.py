"""Figures (matplotlib, drawn off-screen to PNG files)."""

from rotornav.viz.world_plot import draw_world, plot_world

__all__ = ["draw_world", "plot_world"]
