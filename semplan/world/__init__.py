"""The world: floorplan, regions, the abstraction function and region adjacency."""

from semplan.world.loader import load_floorplan, parse_floorplan
from semplan.world.model import Adjacency, Container, Door, Floorplan, Obstacle, Region, Robot, WorldObject

__all__ = ["load_floorplan", "parse_floorplan", "Adjacency", "Container", "Door", "Floorplan", "Obstacle", "Region", "Robot", "WorldObject"]
