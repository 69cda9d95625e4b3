"""What the vehicle senses: laser scans and the simulated laser range finder."""

from rotornav.sensors.laser import LaserRangeFinder, LaserScan

__all__ = ["LaserRangeFinder", "LaserScan"]
