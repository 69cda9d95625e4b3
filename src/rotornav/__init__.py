"""rotornav: a rotary-wing MAV flies itself to a target inside an unknown building, with
one 2D laser as its only sensor (after Potyagaylo, Rand and Kanza, AHS Forum 68, 2012)."""

from importlib.metadata import PackageNotFoundError, version

from rotornav.geometry import Pose2, wrap_angle
from rotornav.sensors import LaserRangeFinder, LaserScan
from rotornav.slam import OccupancyGrid
from rotornav.world import World

try:
    __version__ = version("rotornav")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["LaserRangeFinder", "LaserScan", "OccupancyGrid", "Pose2", "World", "__version__", "wrap_angle"]
