"""The world: floorplan, regions, the abstraction function and region adjacency."""
