"""Figures (matplotlib, drawn off-screen to PNG files)."""

from rotornav.viz.drift_plot import drift_figure
from rotornav.viz.maneuver_plot import plot_maneuver
from rotornav.viz.map_plot import draw_grid, plot_map
from rotornav.viz.mission_plot import animate_flight, plot_commands, plot_errors, plot_flight
from rotornav.viz.plan_plot import plot_exploration, plot_plan
from rotornav.viz.world_plot import draw_world, plot_world

__all__ = ["animate_flight", "draw_grid", "drift_figure", "draw_world", "plot_commands", "plot_errors", "plot_exploration", "plot_flight", "plot_maneuver", "plot_map", "plot_plan", "plot_world"]
