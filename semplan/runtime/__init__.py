"""The runtime: follow a controller on a robot, simulated or real (docs/robots.md)."""
