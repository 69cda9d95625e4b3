"""The true building: walls, generators of indoor places, map-file loaders and writers."""

from rotornav.world.from_log import world_from_log
from rotornav.world.generators import DEFAULT_RADIUS_M, GENERATORS, generate
from rotornav.world.loaders import load, walls_from_occupancy, world_from_spec, world_raster, write_world_map
from rotornav.world.raster import FreeRaster, connected, default_endpoints, free_raster, route
from rotornav.world.world import Door, World

__all__ = [
    "DEFAULT_RADIUS_M",
    "Door",
    "GENERATORS",
    "FreeRaster",
    
    "World",
    "connected",
    "default_endpoints",
    "free_raster",
    "generate",
    "load",
    
    "route",
    "walls_from_occupancy",
    "world_from_log",
    "world_from_spec",
    "world_raster",
    
    "write_world_map",
]
