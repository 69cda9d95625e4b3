"""Model-free SLAM on the paper's occupancy grid of hit counts."""

from rotornav.slam.grid import CoarseGrid, OccupancyGrid

__all__ = ["CoarseGrid", "OccupancyGrid"]
