"""The helicopter: its nonlinear model, trim and linearisation."""

from rotornav.vehicle.linearize import LinearModel, linearize
from rotornav.vehicle.model import (
    STATE_NAMES,
    Helicopter,
    flip_frame,
    heading,
    position,
    velocity,
)
from rotornav.vehicle.trim import Trim, TrimError, trim

__all__ = ["Helicopter", "LinearModel", "STATE_NAMES", "Trim", "TrimError", "flip_frame", "heading", "linearize", "position", "trim", "velocity"]
