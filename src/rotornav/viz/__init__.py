"""Figures (matplotlib, drawn off-screen to PNG files)."""

from rotornav.viz.map_plot import draw_grid, plot_map
from rotornav.viz.world_plot import draw_world, plot_world

__all__ = ["draw_grid", "draw_world", "plot_map", "plot_world"]
