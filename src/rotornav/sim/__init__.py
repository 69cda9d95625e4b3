"""The outside world: what only the simulator knows (wind, command noise, the true vehicle)."""

from rotornav.sim.disturbances import Disturbances

__all__ = ["Disturbances"]
