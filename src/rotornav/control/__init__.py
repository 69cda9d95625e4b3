"""The onboard controller: inverse simulation and the limiter filter."""

from rotornav.control.inverse_simulation import (
    InverseSimulation,
    IsStep,
    tracking_target,
)
from rotornav.control.limiter import Limiter

__all__ = ["InverseSimulation", "IsStep", "Limiter", "tracking_target"]
