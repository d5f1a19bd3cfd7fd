"""A run in Foxglove's well-known schemas, so Foxglove and Lichtblick show a recording without a converter.

Messages are protobuf, built with the classes of ``foxglove-schemas-protobuf``
(Foxglove's own schema package, the ``robot`` extra), and each channel's
schema is the message's FileDescriptorSet, as Foxglove reads it natively.
Everything lies in the ``map`` frame (the floorplan's metres, x east, y
north, z up); the robot's frame is ``base_link``. Stamps are Unix-epoch
nanoseconds, the recorder's log times.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from semplan.world.model import Floorplan

MAP_FRAME, ROBOT_FRAME = "map", "base_link"

#: topic -> the Foxglove schema its messages have (the names Foxglove's panels list)
TOPICS = {
    "/floorplan": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransform",
    "/robot/pose": "foxglove.PoseInFrame",
    "/robot/path": "foxglove.PosesInFrame",
    "/log": "foxglove.Log",
}

#: heights in metres of what the 3D panel extrudes from the floorplan's footprints
WALL_HEIGHT, FURNITURE_HEIGHT, DOOR_HEIGHT, OBJECT_SIZE = 0.8, 0.4, 0.8, 0.15

_COLOURS = {
    "region": (0.55, 0.7, 0.9, 0.18), "outline": (0.3, 0.4, 0.6, 1.0), "wall": (0.35, 0.35, 0.38, 1.0),
    "furniture": (0.62, 0.5, 0.38, 0.9), "open": (0.2, 0.7, 0.3, 0.9), "closed": (0.85, 0.2, 0.2, 0.9),
    "object": (0.2, 0.35, 0.9, 1.0), "text": (0.1, 0.1, 0.1, 1.0),
}


def _schemas():
    """The message classes of foxglove-schemas-protobuf, by schema name (imported only when a run is recorded)."""
    from semplan.extras import require

    require("foxglove_schemas_protobuf", "--record (Foxglove's message schemas)")
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.Log_pb2 import Log
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
    from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    return {cls.DESCRIPTOR.full_name: cls for cls in (SceneUpdate, FrameTransform, PoseInFrame, PosesInFrame, Log)}


def message_class(schema: str):
    """The protobuf class of a Foxglove schema name ("foxglove.Log")."""
    return _schemas()[schema]


def descriptor_set(schema: str) -> bytes:
    """The FileDescriptorSet of ``schema`` and the files it imports: the MCAP schema data of a protobuf channel."""
    from google.protobuf.descriptor_pb2 import FileDescriptorSet

    files = FileDescriptorSet()
    seen: set[str] = set()

    def add(file) -> None:
        if file.name in seen:
            return
        seen.add(file.name)
        for dependency in file.dependencies:
            add(dependency)
        file.CopyToProto(files.file.add())

    add(message_class(schema).DESCRIPTOR.file)
    return files.SerializeToString()


def _stamp(message_field, ns: int) -> None:
    message_field.seconds, message_field.nanos = divmod(ns, 1_000_000_000)


def _colour(field, kind: str) -> None:
    field.r, field.g, field.b, field.a = _COLOURS[kind]


def _place(pose, x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> None:
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    pose.orientation.z, pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)


def headings(path: Sequence[tuple[float, float]], before: float = 0.0) -> list[float]:
    """The robot's yaw at each point of ``path``: the direction it moves in there (``before`` until it first moves).

    A point the robot leaves faces where it goes next; the last point of a
    move keeps the direction it arrived in; a robot standing still keeps
    the heading it had.
    """
    #: the first later point that differs from each point, found from the end (so a long wait costs no more)
    ahead: list[tuple[float, float] | None] = [None] * len(path)
    for i in range(len(path) - 2, -1, -1):
        ahead[i] = tuple(path[i + 1]) if tuple(path[i + 1]) != tuple(path[i]) else ahead[i + 1]
    yaws, yaw = [], before
    for (x, y), target in zip(path, ahead):
        if target is not None:
            yaw = math.atan2(target[1] - y, target[0] - x)
        yaws.append(yaw)
    return yaws


class SceneBuilder:
    """The floorplan as ``foxglove.SceneUpdate`` entities: regions, walls, furniture, doors and containers, objects."""

    def __init__(self, floorplan: Floorplan):
        self.floorplan = floorplan
        self.update_class = message_class("foxglove.SceneUpdate")

    def scene(self, ns: int, open_state: Mapping[str, bool], places: Mapping[str, str],
              points: Mapping[str, tuple[float, float]]) -> bytes:
        """Every entity of the floorplan: each door and container as ``open_state`` says, each object in its place
        (``"robot"``: on the robot), at ``points[name]`` when it lies where the robot put it down.

        Whole each time, so a panel that seeks and is given only the latest message still has all of it.
        """
        update = self.update_class()
        for region in self.floorplan.regions:
            self._region(update, ns, region)
        for obstacle in self.floorplan.obstacles:
            self._obstacle(update, ns, obstacle)
        for name in self.floorplan.openables:
            self._openable(update, ns, name, open_state[name])
        for name, place in places.items():
            self._object(update, ns, name, None if place == "robot" else place, points.get(name))
        return update.SerializeToString()

    def _entity(self, update, ns: int, kind: str, name: str, frame: str = MAP_FRAME):
        entity = update.entities.add(frame_id=frame, id=f"{kind}/{name}", frame_locked=frame != MAP_FRAME)
        _stamp(entity.timestamp, ns)
        entity.metadata.add(key="kind", value=kind)
        entity.metadata.add(key="name", value=name)
        return entity

    def _label(self, entity, x: float, y: float, z: float, text: str) -> None:
        label = entity.texts.add(billboard=True, font_size=13.0, scale_invariant=True, text=text)
        _place(label.pose, x, y, z)
        _colour(label.color, "text")

    def _region(self, update, ns: int, region) -> None:
        entity = self._entity(update, ns, "region", region.name)
        ring = list(region.polygon.exterior.coords)[:-1]
        outline = entity.lines.add(type=1, thickness=2.0 if region.kind == "room" else 1.0, scale_invariant=True)  # LINE_LOOP
        _place(outline.pose, 0.0, 0.0)
        outline.points.extend(_points(ring, 0.01))
        _colour(outline.color, "outline")
        floor = entity.triangles.add()
        _place(floor.pose, 0.0, 0.0)
        floor.points.extend(_points(_triangles(region.polygon), 0.0))
        _colour(floor.color, "region")
        spot = region.polygon.representative_point()
        self._label(entity, spot.x, spot.y, 0.05, region.name)

    def _obstacle(self, update, ns: int, obstacle) -> None:
        entity = self._entity(update, ns, obstacle.kind, obstacle.name)
        height = WALL_HEIGHT if obstacle.kind == "wall" else FURNITURE_HEIGHT
        box = _as_box(obstacle.polygon)
        if box is not None:  # a rectangle: one cube
            (cx, cy), (length, width), yaw = box
            cube = entity.cubes.add()
            _place(cube.pose, cx, cy, height / 2, yaw)
            cube.size.x, cube.size.y, cube.size.z = length, width, height
            _colour(cube.color, obstacle.kind if obstacle.kind == "wall" else "furniture")
        else:
            solid = entity.triangles.add()
            _place(solid.pose, 0.0, 0.0)
            solid.points.extend(_points(_extruded(obstacle.polygon, height), None))
            _colour(solid.color, obstacle.kind if obstacle.kind == "wall" else "furniture")
        if obstacle.kind != "wall":
            spot = obstacle.polygon.representative_point()
            self._label(entity, spot.x, spot.y, height + 0.1, obstacle.name)

    def _openable(self, update, ns: int, name: str, is_open: bool) -> None:
        """A door as a slab across its gap (full height when closed, on the floor when open); a container as a box."""
        state = "open" if is_open else "closed"
        doors = {d.name: d for d in self.floorplan.doors}
        if name in doors:
            entity = self._entity(update, ns, "door", name)
            opening = doors[name].opening
            (x0, y0), (x1, y1) = _ends(opening)
            height = 0.02 if is_open else DOOR_HEIGHT
            cube = entity.cubes.add()
            _place(cube.pose, (x0 + x1) / 2, (y0 + y1) / 2, height / 2, math.atan2(y1 - y0, x1 - x0))
            cube.size.x, cube.size.y, cube.size.z = math.hypot(x1 - x0, y1 - y0), 0.06, height
            _colour(cube.color, state)
            self._label(entity, (x0 + x1) / 2, (y0 + y1) / 2, DOOR_HEIGHT + 0.1, f"{name} ({state})")
            return
        container = self.floorplan.container(name)
        entity = self._entity(update, ns, "container", name)
        x, y = self.floorplan.free_point_in_region(container.region)
        cube = entity.cubes.add()
        _place(cube.pose, x, y, 0.2)
        cube.size.x = cube.size.y = cube.size.z = 0.4
        _colour(cube.color, state)
        self._label(entity, x, y, 0.55, f"{name} ({state})")

    def _object(self, update, ns: int, name: str, place: str | None, point: tuple | None = None) -> None:
        """An object in its place (a region or container), at ``point`` when known; on the robot when ``place`` is None."""
        if place is None:
            entity = self._entity(update, ns, "object", name, ROBOT_FRAME)
            x, y, z = 0.0, 0.0, 0.45
        else:
            entity = self._entity(update, ns, "object", name)
            x, y = point or self._object_point(name, place)
            z = OBJECT_SIZE / 2 + (0.4 if place in {c.name for c in self.floorplan.containers} else 0.0)
        cube = entity.cubes.add()
        _place(cube.pose, x, y, z)
        cube.size.x = cube.size.y = cube.size.z = OBJECT_SIZE
        _colour(cube.color, "object")
        self._label(entity, x, y, z + 0.15, name)

    def _object_point(self, name: str, place: str) -> tuple[float, float]:
        own = next((o.position for o in self.floorplan.objects if o.name == name and o.location == place), None)
        if own is not None:
            return own
        containers = {c.name: c.region for c in self.floorplan.containers}
        return self.floorplan.free_point_in_region(containers.get(place, place))


def _ends(opening) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two ends of a door's opening: a segment's, or the long side's of a thin polygon."""
    if opening.geom_type == "LineString":
        coords = list(opening.coords)
        return coords[0], coords[-1]
    box = _as_box(opening.minimum_rotated_rectangle)
    (cx, cy), (length, _), yaw = box
    dx, dy = math.cos(yaw) * length / 2, math.sin(yaw) * length / 2
    return (cx - dx, cy - dy), (cx + dx, cy + dy)


def _as_box(polygon):
    """``((cx, cy), (length, width), yaw)`` when ``polygon`` is a rectangle (to a millimetre), else None."""
    if polygon.geom_type != "Polygon" or polygon.interiors:
        return None
    rectangle = polygon.minimum_rotated_rectangle
    if rectangle.geom_type != "Polygon" or abs(rectangle.area - polygon.area) > 1e-6 * max(1.0, polygon.area):
        return None
    (x0, y0), (x1, y1), (x2, y2) = list(rectangle.exterior.coords)[:3]
    length, width = math.hypot(x1 - x0, y1 - y0), math.hypot(x2 - x1, y2 - y1)
    centre = rectangle.centroid
    return (centre.x, centre.y), (length, width), math.atan2(y1 - y0, x1 - x0)


def _triangles(polygon) -> list[tuple[float, float]]:
    """The corners of a triangulation of ``polygon`` (holes kept), three per triangle."""
    import shapely

    corners = []
    for triangle in shapely.constrained_delaunay_triangles(polygon).geoms:
        corners.extend(list(triangle.exterior.coords)[:3])
    return corners


def _extruded(polygon, height: float) -> list[tuple[float, float, float]]:
    """Triangles of a prism over ``polygon`` (a wall's footprint): its top and its sides."""
    corners = [(x, y, height) for x, y in _triangles(polygon)]
    parts = getattr(polygon, "geoms", [polygon])
    for part in parts:
        for ring in (part.exterior, *part.interiors):
            coords = list(ring.coords)
            for (ax, ay), (bx, by) in zip(coords, coords[1:]):
                corners += [(ax, ay, 0.0), (bx, by, 0.0), (bx, by, height), (ax, ay, 0.0), (bx, by, height), (ax, ay, height)]
    return corners


def _points(coords, z: float | None):
    from foxglove_schemas_protobuf.Point3_pb2 import Point3

    return [Point3(x=c[0], y=c[1], z=c[2] if z is None else z) for c in coords]


def frame_transform(ns: int, x: float, y: float, yaw: float) -> bytes:
    """map -> base_link: where the robot stands and which way it faces."""
    transform = message_class("foxglove.FrameTransform")(parent_frame_id=MAP_FRAME, child_frame_id=ROBOT_FRAME)
    _stamp(transform.timestamp, ns)
    transform.translation.x, transform.translation.y = x, y
    transform.rotation.z, transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return transform.SerializeToString()


def pose_in_frame(ns: int, x: float, y: float, yaw: float) -> bytes:
    pose = message_class("foxglove.PoseInFrame")(frame_id=MAP_FRAME)
    _stamp(pose.timestamp, ns)
    _place(pose.pose, x, y, 0.0, yaw)
    return pose.SerializeToString()


def poses_in_frame(ns: int, path: Sequence[tuple[float, float]], yaws: Sequence[float]) -> bytes:
    poses = message_class("foxglove.PosesInFrame")(frame_id=MAP_FRAME)
    _stamp(poses.timestamp, ns)
    for (x, y), yaw in zip(path, yaws):
        _place(poses.poses.add(), x, y, 0.0, yaw)
    return poses.SerializeToString()


#: Log levels by name (foxglove.Log.Level)
INFO, WARNING, ERROR = 2, 3, 4


def log(ns: int, level: int, name: str, message: str, file: str = "", line: int = 0) -> bytes:
    entry = message_class("foxglove.Log")(level=level, name=name, message=message, file=file, line=line)
    _stamp(entry.timestamp, ns)
    return entry.SerializeToString()
