"""Path planning: A* on a coarse grid, the potential field, replanning in an unknown map."""

from rotornav.planning.astar import AStarPath, NoPathError, astar
from rotornav.planning.field import FieldPath, PotentialField, segment_clear
from rotornav.planning.planner import PathPlanner, Plan, inflate

__all__ = ["AStarPath", "FieldPath", "NoPathError", "PathPlanner", "Plan", "PotentialField", "astar", "inflate",
           "segment_clear"]
