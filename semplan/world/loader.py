"""Load a floorplan YAML file (format: docs/floorplan.md) into a validated :class:`Floorplan`.

Validation happens here, once, so later stages can trust the map: every error
is a SemplanError pointing at the YAML node that caused it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import shapely
from shapely import STRtree
from shapely.geometry import LinearRing, LineString, Point, Polygon, box
from shapely.ops import unary_union
from shapely.validation import explain_validity
from yaml.nodes import MappingNode, Node, ScalarNode

from semplan.errors import SemplanError, SourceSpan, read_user_file, unquoted_outside
from semplan.world.abstraction import AREA_TOLERANCE, RegionIndex
from semplan.world.adjacency import derive_adjacency, reachable
from semplan.world.clearance import MIN_GAP, GrownObstacles, grown_radius, needed_width
from semplan.world.model import Adjacency, Container, Door, Floorplan, Obstacle, Region, Robot, WorldObject
from semplan.world.yamlnodes import YamlSource, suggest

#: no coordinate or size in a house plan (metres) comes near this
MAX_MAGNITUDE = 1e5
#: names a spec gives its own meaning, so no map name may take them
RESERVED_NAMES = {"location": "the robot's region in a spec (the variable 'location')"}
_TOP_KEYS = ("name", "description", "units", "robot", "regions", "walls", "furniture", "doors", "containers", "objects",
             "actions")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_VALIDITY = re.compile(r"(?P<reason>.*?)\s*\[(?P<x>\S+) (?P<y>\S+)\]\s*$")


@dataclass
class _Shape:
    """A polygon and the node it was written at."""

    polygon: Polygon
    node: Node


def load_floorplan(path: str) -> Floorplan:
    """Parse, build and validate a floorplan; raises SemplanError with the offending node's position."""
    return parse_floorplan(read_user_file(path), str(path))


def load_named_floorplan(path: Path, folder: Path, written: str, span: SourceSpan | None,
                         source_text: str | None) -> Floorplan:
    """The floorplan a spec's `map` line or a robot file's `map:` names, as ``written`` at ``span``.

    Its errors are quoted when it lies in ``folder`` (of the naming file) or
    is a floorplan at its top level, as `../maps/house.yaml` of a spec in
    `specs/` is; otherwise only the position of the first problem is given:
    a `.yaml` file of secrets named as a map is never shown (docs/architecture.md, "Files").
    """
    try:
        return load_floorplan(str(path))
    except SemplanError as exc:
        if _floorplan_at_top(path):
            raise
        raise unquoted_outside(exc, Path(path), folder, written, span, "a valid floorplan", source_text) from None


def _floorplan_at_top(path: Path) -> bool:
    """Whether the file is a mapping of a floorplan's top-level keys, with its robot and regions, and no other key."""
    try:
        root = YamlSource(str(path), read_user_file(path)).compose()
    except SemplanError:
        return False
    if not isinstance(root, MappingNode):
        return False
    keys = [key.value if isinstance(key, ScalarNode) else None for key, _ in root.value]
    return {"robot", "regions"} <= set(keys) and all(key in _TOP_KEYS for key in keys)


def parse_floorplan(text: str, path: str = "<floorplan>") -> Floorplan:
    """Like load_floorplan for text already in memory (an editor buffer); ``path`` names it in errors."""
    return _MapReader(YamlSource(path, text, max_magnitude=MAX_MAGNITUDE)).read()


class _MapReader:
    def __init__(self, source: YamlSource):
        self.src = source
        #: every name a spec can mention (regions, doors, containers, objects) -> its key node
        self.names: dict[str, tuple[str, Node]] = {}
        self.obstacle_names: dict[str, Node] = {}
        #: the fields of each object, for errors found once the whole map is built
        self.object_nodes: dict[str, dict[str, Node]] = {}
        #: the abstraction index over the regions, once they are read
        self.index: RegionIndex | None = None

    def read(self) -> Floorplan:
        root = self.src.compose()
        if root is None:
            raise self.src.error(None, "the floorplan is empty", hint="see docs/floorplan.md for the format")
        top = self.src.mapping(root, "the floorplan", _TOP_KEYS, required=("robot", "regions"))
        if "units" in top and self.src.string(top["units"], "units") != "m":
            raise self.src.error(top["units"], "units must be 'm': floorplans are in metres")
        for key in ("name", "description"):
            if key in top:
                self.src.string(top[key], key)

        robot, robot_nodes = self.robot(top["robot"])
        regions = self.regions(top["regions"])
        self.index = RegionIndex(regions)
        obstacles = self.walls(top.get("walls")) + self.furniture(top.get("furniture"))
        #: the obstacles as the planner grows them, built once for every check below
        self.grown = GrownObstacles([o.polygon for o in obstacles], robot.radius)
        doors = self.doors(top.get("doors"), regions, obstacles, robot)
        containers = self.containers(top.get("containers"), regions)
        objects = self.objects(top.get("objects"), regions, containers)
        containers = self.fill_containers(containers, objects)
        self.check_open_states()

        plan = Floorplan(
            path=self.src.path, regions=regions, doors=doors, containers=containers,
            objects=objects, obstacles=obstacles, robot=robot, action_seconds=self.action_seconds(top.get("actions")),
        )
        self.check_objects_placed(plan, objects)
        self.check_room_for_robot(plan)
        start_region = self.check_start(plan, robot_nodes)
        plan.adjacency = derive_adjacency(regions, doors, obstacles, robot.radius, self.grown)
        self.check_reachable(plan.adjacency, regions, start_region)
        return plan

    # -- names -----------------------------------------------------------

    def claim(self, key_node: Node, name: str, kind: str) -> None:
        """Register a spec-visible name, which must be an identifier used once across the map."""
        self.check_identifier(key_node, name, kind)
        if name in RESERVED_NAMES:
            raise self.src.error(key_node, f"the {kind} name '{name}' is reserved for {RESERVED_NAMES[name]}", hint="choose another name")
        if name in self.names:
            other_kind, other = self.names[name]
            raise self.src.error(
                key_node, f"the name '{name}' is already used by {other_kind} '{name}' on line {other.start_mark.line + 1}",
                hint="regions, doors, containers and objects share one namespace",
            )
        self.names[name] = (kind, key_node)

    def check_open_states(self) -> None:
        """A door or container ``d`` gives a spec the variable ``d_open``: no other map name may be that."""
        for name, (kind, _) in self.names.items():
            if kind in ("door", "container") and f"{name}_open" in self.names:
                other_kind, node = self.names[f"{name}_open"]
                raise self.src.error(
                    node, f"the {other_kind} name '{name}_open' is taken by the open state of {kind} '{name}'",
                    hint="choose another name",
                )

    def check_identifier(self, node: Node, name: str, kind: str) -> None:
        if not _NAME.match(name):
            raise self.src.error(
                node, f"{kind} name '{name}' is not an identifier",
                hint="use letters, digits and underscores, not starting with a digit (e.g. living_room)",
            )

    def named_items(self, node: Node | None, what: str):
        """(name, key node, value node) for each entry of a ``name: {...}`` section."""
        if _absent(node):
            return []
        return list(self.src.entries(node, what))

    def action_seconds(self, node: Node | None) -> dict[str, float]:
        """``actions: {radio: {seconds: 2}}``: actions of the house's own, each a timed action (docs/simulation.md)."""
        found = {}
        for name, key_node, value in self.named_items(node, "actions"):
            self.check_identifier(key_node, name, "action")
            seconds = self.src.number(self.src.mapping(value, f"action '{name}'", ("seconds",), required=("seconds",))["seconds"], "seconds")
            if seconds < 0:
                raise self.src.error(value, f"an action takes 0 seconds or more, not {seconds:g}")
            found[name] = seconds
        return found

    # -- geometry --------------------------------------------------------

    def polygon(self, node: Node, what: str) -> Polygon:
        points = self.src.points(node, what, at_least=3)
        if points[0] == points[-1]:
            points = points[:-1]
        if len(points) < 3:
            raise self.src.error(node, f"{what}: at least 3 distinct points are needed, got {len(points)}")
        polygon = Polygon(points)
        self.check_polygon(polygon, node, what)
        return polygon

    def check_polygon(self, polygon: Polygon, node: Node, what: str) -> None:
        if not polygon.is_valid:
            reason = explain_validity(polygon)
            match = _VALIDITY.match(reason)
            if match:
                reason = f"{match['reason'].lower()} at ({float(match['x']):g}, {float(match['y']):g})"
            raise self.src.error(
                node, f"{what} is not a valid polygon: {reason}",
                hint="list the corners in order around the outline; edges may not cross",
            )
        if polygon.area <= AREA_TOLERANCE:
            raise self.src.error(node, f"{what} has no area")

    def shape(self, node: Node, what: str, extra_keys: tuple[str, ...] = ()) -> _Shape:
        """A ``polygon: [[x, y], ...]`` or ``box: [xmin, ymin, xmax, ymax]`` entry."""
        fields = self.src.mapping(node, what, ("polygon", "box") + extra_keys)
        given = [k for k in ("polygon", "box") if k in fields]
        if len(given) != 1:
            raise self.src.error(node, f"{what} needs exactly one of 'polygon' or 'box'")
        if given[0] == "polygon":
            return _Shape(self.polygon(fields["polygon"], f"the polygon of {what}"), fields["polygon"])
        return _Shape(self.box(fields["box"], f"the box of {what}"), fields["box"])

    def box(self, node: Node, what: str) -> Polygon:
        items = self.src.sequence(node, what)
        if len(items) != 4:
            raise self.src.error(node, f"{what} must be [xmin, ymin, xmax, ymax], not a list of {len(items)} values")
        xmin, ymin, xmax, ymax = (self.src.number(v, f"a coordinate of {what}") for v in items)
        if xmax <= xmin or ymax <= ymin:
            raise self.src.error(node, f"{what} must be [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax")
        return box(xmin, ymin, xmax, ymax)

    # -- sections --------------------------------------------------------

    def robot(self, node: Node) -> tuple[Robot, dict[str, Node]]:
        fields = self.src.mapping(node, "robot", ("radius", "speed", "start"), required=("radius", "start"))
        radius = self.src.number(fields["radius"], "the robot radius")
        if radius <= 0:
            raise self.src.error(fields["radius"], f"the robot radius must be positive, not {radius:g}")
        speed = 0.5
        if "speed" in fields:
            speed = self.src.number(fields["speed"], "the robot speed")
            if speed <= 0:
                raise self.src.error(fields["speed"], f"the robot speed must be positive, not {speed:g} m/s")
        start = self.src.point(fields["start"], "the robot start")
        return Robot(radius=radius, start=start, speed=speed), fields

    def regions(self, node: Node) -> tuple[Region, ...]:
        items = self.named_items(node, "regions")
        if not items:
            raise self.src.error(node, "the floorplan needs at least one region")
        shapes: list[tuple[str, _Shape]] = []
        for name, key_node, value in items:
            self.claim(key_node, name, "region")
            shapes.append((name, self.shape(value, f"region '{name}'")))
        return self.nest(shapes)

    def nest(self, shapes: list[tuple[str, _Shape]]) -> tuple[Region, ...]:
        """Give each region its parent (the smallest region containing it); forbid partial overlaps."""
        parents: dict[str, str | None] = {}
        tree = STRtree([shape.polygon for _, shape in shapes])
        for i, (name, shape) in enumerate(shapes):
            best: tuple[float, str] | None = None
            # only regions whose boxes meet can overlap: the R-tree keeps this near-linear in the map size
            for j in sorted(int(k) for k in tree.query(shape.polygon, predicate="intersects")):
                other, other_shape = shapes[j]
                if i == j:
                    continue
                overlap = shape.polygon.intersection(other_shape.polygon).area
                if overlap <= AREA_TOLERANCE:
                    continue
                inside = shape.polygon.difference(other_shape.polygon).area <= AREA_TOLERANCE
                around = other_shape.polygon.difference(shape.polygon).area <= AREA_TOLERANCE
                if inside and around:
                    if j < i:
                        raise self.src.error(shape.node, f"region '{name}' has the same outline as region '{other}'")
                    continue
                if not inside and not around:
                    if j < i:
                        raise self.src.error(
                            shape.node,
                            f"region '{name}' overlaps region '{other}' by {overlap:.3g} m^2 without either containing the other",
                            hint="regions must be disjoint or nested; draw rooms to the centre lines of shared walls",
                        )
                    continue
                if inside and (best is None or other_shape.polygon.area < best[0]):
                    best = (other_shape.polygon.area, other)
            parents[name] = best[1] if best else None
        return tuple(
            Region(name, shape.polygon, "area" if parents[name] else "room", parents[name], self.src.span(self.names[name][1]))
            for name, shape in shapes
        )

    def walls(self, node: Node | None) -> tuple[Obstacle, ...]:
        if _absent(node):
            return ()
        walls = []
        for number, item in enumerate(self.src.sequence(node, "walls"), start=1):
            what = f"wall {number}"
            fields = self.src.mapping(item, what, ("name", "points", "thickness", "closed", "polygon", "box"))
            name = f"wall_{number}"
            if "name" in fields:
                name = self.src.string(fields["name"], f"the name of {what}")
                what = f"wall '{name}'"
            self.claim_obstacle(fields.get("name", item), name)
            if "points" in fields:
                polygon = self.thick_polyline(item, fields, what)
            else:
                polygon = self.shape(item, what, extra_keys=("name",)).polygon
            walls.append(Obstacle(name, polygon, "wall", self.src.span(item)))
        return tuple(walls)

    def thick_polyline(self, item: Node, fields: dict[str, Node], what: str) -> Polygon:
        """A wall drawn along its centre line: flat ends at the first and last point, mitred corners."""
        for shape_key in ("polygon", "box"):
            if shape_key in fields:
                raise self.src.error(fields[shape_key], f"{what} has 'points' already; give either points or {shape_key}")
        if "thickness" not in fields:
            raise self.src.error(item, f"{what} needs a 'thickness' for its points")
        thickness = self.src.number(fields["thickness"], f"the thickness of {what}")
        if thickness <= 0:
            raise self.src.error(fields["thickness"], f"the thickness of {what} must be positive, not {thickness:g}")
        closed = self.src.boolean(fields["closed"], f"'closed' of {what}") if "closed" in fields else False
        points = self.src.points(fields["points"], f"the points of {what}", at_least=3 if closed else 2)
        line = LinearRing(points) if closed else LineString(points)
        if line.length <= 0:
            raise self.src.error(fields["points"], f"the points of {what} have no length")
        polygon = line.buffer(thickness / 2, cap_style="flat", join_style="mitre")
        if not isinstance(polygon, Polygon) or not polygon.is_valid or polygon.is_empty:
            raise self.src.error(fields["points"], f"the points of {what} do not make one wall outline")
        return polygon

    def claim_obstacle(self, key_node: Node, name: str) -> None:
        self.check_identifier(key_node, name, "obstacle")
        if name in self.obstacle_names:
            first = self.obstacle_names[name].start_mark.line + 1
            raise self.src.error(key_node, f"the obstacle name '{name}' is already used on line {first}")
        self.obstacle_names[name] = key_node

    def furniture(self, node: Node | None) -> tuple[Obstacle, ...]:
        pieces = []
        for name, key_node, value in self.named_items(node, "furniture"):
            self.claim_obstacle(key_node, name)
            polygon = self.shape(value, f"furniture '{name}'").polygon
            pieces.append(Obstacle(name, polygon, "furniture", self.src.span(key_node)))
        return tuple(pieces)

    def initial_state(self, fields: dict[str, Node], what: str, default: bool) -> bool:
        if "initially" not in fields:
            return default
        state = self.src.string(fields["initially"], f"the initial state of {what}")
        if state not in ("open", "closed"):
            raise self.src.error(fields["initially"], f"the initial state of {what} must be 'open' or 'closed', not '{state}'")
        return state == "open"

    def known_region(self, node: Node, regions: tuple[Region, ...], what: str) -> str:
        name = self.src.string(node, what)
        if name not in {r.name for r in regions}:
            raise self.src.error(node, f"{what} names an unknown region '{name}'", hint=suggest(name, [r.name for r in regions]))
        return name

    def doors(self, node: Node | None, regions: tuple[Region, ...], obstacles: tuple[Obstacle, ...], robot: Robot) -> tuple[Door, ...]:
        walls = STRtree([o.polygon for o in obstacles if o.kind == "wall"])
        doors = []
        for name, key_node, value in self.named_items(node, "doors"):
            self.claim(key_node, name, "door")
            what = f"door '{name}'"
            fields = self.src.mapping(value, what, ("joins", "opening", "initially"), required=("joins", "opening"))
            join_nodes = self.src.sequence(fields["joins"], f"'joins' of {what}")
            if len(join_nodes) != 2:
                raise self.src.error(fields["joins"], f"{what} must join exactly two regions, not {len(join_nodes)}")
            joins = tuple(self.known_region(n, regions, f"{what}") for n in join_nodes)
            if joins[0] == joins[1]:
                raise self.src.error(join_nodes[1], f"{what} joins region '{joins[0]}' to itself")
            ends = self.src.points(fields["opening"], f"the opening of {what}", at_least=2)
            if len(ends) != 2 or ends[0] == ends[1]:
                raise self.src.error(fields["opening"], f"the opening of {what} must be a segment [[x1, y1], [x2, y2]]")
            opening = LineString(ends)
            self.check_door_sides(opening, joins, join_nodes, fields["opening"], regions, robot, what)
            self.check_door_in_wall(opening, walls, fields["opening"], robot, what)
            self.check_door_width(opening, walls, fields["opening"], robot, what)
            self.check_door_clear(opening, obstacles, self.grown, fields["opening"], robot, what)
            doors.append(Door(name, joins, opening, self.initial_state(fields, what, True), self.src.span(key_node)))
        return tuple(doors)

    def check_door_sides(self, opening, joins, join_nodes, opening_node, regions, robot: Robot, what: str) -> None:
        """Both joined regions must come within one robot radius of the opening."""
        by_name = {r.name: r for r in regions}
        near = [opening.distance(by_name[j].polygon) <= robot.radius for j in joins]
        if not any(near):
            raise self.src.error(
                opening_node, f"the opening of {what} touches neither '{joins[0]}' nor '{joins[1]}'",
                hint="put the opening in the wall gap between the two regions",
            )
        for node, region, ok in zip(join_nodes, joins, near):
            if not ok:
                raise self.src.error(
                    node, f"{what} joins region '{region}', which is not next to its opening",
                    hint=f"a joined region must come within the robot radius ({robot.radius:g} m) of the opening",
                )

    def check_door_in_wall(self, opening: LineString, walls: STRtree, opening_node: Node, robot: Robot, what: str) -> None:
        """Both ends of the opening must meet a wall (within the robot radius), or a closed door blocks nothing."""
        if not len(walls.geometries):
            raise self.src.error(
                opening_node, f"{what} has no wall around it: closed, it would block nothing",
                hint="draw the walls with a gap where the door is (see 'walls' in docs/floorplan.md)",
            )
        for end in (Point(opening.coords[0]), Point(opening.coords[-1])):
            gap = end.distance(walls.geometries[walls.nearest(end)])
            if gap > robot.radius:
                raise self.src.error(
                    opening_node,
                    f"the opening of {what} ends at ({end.x:g}, {end.y:g}), {gap:.3g} m from the nearest wall: "
                    f"the robot (radius {robot.radius:g} m) could pass beside the closed door",
                    hint="put both ends of the opening on the walls either side of the gap",
                )

    def check_door_width(self, opening: LineString, walls: STRtree, opening_node: Node, robot: Robot, what: str) -> None:
        near = [walls.geometries[i] for i in walls.query(opening, predicate="intersects")]
        free = opening.difference(unary_union(near)) if near else opening
        pieces = list(getattr(free, "geoms", [free]))
        widest = max((p.length for p in pieces), default=0.0)
        needed = needed_width(robot.radius)
        if widest + 1e-9 < needed:
            raise self.src.error(
                opening_node,
                f"the opening of {what} leaves {widest:.4g} m between walls; the robot (radius {robot.radius:g} m) "
                f"needs {needed:.4g} m, {needed - widest:.3g} m more",
                hint="widen the gap in the wall, or move the opening into it "
                "(the needed width is the diameter plus the planner's margin, docs/floorplan.md)",
            )

    def check_door_clear(self, opening: LineString, obstacles, grown: GrownObstacles, opening_node: Node, robot: Robot, what: str) -> None:
        """Some stretch of the opening (MIN_GAP long) must keep the whole robot clear of every obstacle."""
        if grown.free_part(opening).length > MIN_GAP:
            return
        near = [o.name for o in obstacles if o.kind == "furniture" and o.polygon.distance(opening) < grown_radius(robot.radius)]
        raise self.src.error(
            opening_node,
            f"the robot (radius {robot.radius:g} m) cannot pass the opening of {what}: "
            f"{', '.join(repr(n) for n in near) or 'obstacles'} too close to it",
            hint="move the furniture away from the door",
        )

    def containers(self, node: Node | None, regions: tuple[Region, ...]) -> list[tuple[Container, dict[str, Node]]]:
        out = []
        for name, key_node, value in self.named_items(node, "containers"):
            self.claim(key_node, name, "container")
            what = f"container '{name}'"
            fields = self.src.mapping(value, what, ("region", "initially", "holds"), required=("region",))
            region = self.known_region(fields["region"], regions, f"the region of {what}")
            holds: list[str] = []
            for item in self.src.sequence(fields["holds"], f"'holds' of {what}") if "holds" in fields else ():
                held = self.src.string(item, f"an object held by {what}")
                if held in holds:
                    raise self.src.error(item, f"{what} lists object '{held}' twice")
                holds.append(held)
            container = Container(name, region, self.initial_state(fields, what, False), tuple(holds), self.src.span(key_node))
            out.append((container, fields))
        return out

    def objects(self, node: Node | None, regions, containers) -> tuple[WorldObject, ...]:
        holders: dict[str, str] = {}
        for container, _ in containers:
            for held in container.holds:
                holders.setdefault(held, container.name)
        region_names = {r.name for r in regions}
        container_names = {c.name for c, _ in containers}
        objects = []
        for name, key_node, value in self.named_items(node, "objects"):
            self.claim(key_node, name, "object")
            what = f"object '{name}'"
            fields = self.src.mapping(value, what, ("in", "at"))
            position = self.src.point(fields["at"], f"the position of {what}") if "at" in fields else None
            if "in" in fields:
                location = self.src.string(fields["in"], f"the location of {what}")
                if location not in region_names | container_names:
                    raise self.src.error(
                        fields["in"], f"{what} is in an unknown region or container '{location}'",
                        hint=suggest(location, [r.name for r in regions] + [c.name for c, _ in containers]),
                    )
                if name in holders and holders[name] != location:
                    raise self.src.error(fields["in"], f"{what} is in '{location}' but container '{holders[name]}' holds it")
            elif name in holders:
                location = holders[name]
            elif position is not None:
                location = self.index.locate(*position)
                if location is None:
                    raise self.src.error(fields["at"], f"the position of {what} is outside every region")
            else:
                raise self.src.error(value, f"{what} needs 'in' (a region or container) or 'at' (a point)")
            if location in container_names and position is not None:
                raise self.src.error(fields["at"], f"{what} is inside container '{location}', so it has no position of its own")
            self.object_nodes[name] = fields
            objects.append(WorldObject(name, location, position, self.src.span(key_node)))
        return tuple(objects)

    def fill_containers(self, containers, objects: tuple[WorldObject, ...]) -> tuple[Container, ...]:
        """Check every held name is an object, and list as held every object placed in the container."""
        known = {o.name for o in objects}
        out = []
        for container, fields in containers:
            for item in self.src.sequence(fields["holds"], "holds") if "holds" in fields else ():
                if item.value not in known:
                    raise self.src.error(
                        item, f"container '{container.name}' holds an unknown object '{item.value}'",
                        hint="declare it under 'objects'",
                    )
            inside = tuple(o.name for o in objects if o.location == container.name)
            held = container.holds + tuple(n for n in inside if n not in container.holds)
            out.append(Container(container.name, container.region, container.initially_open, held, container.origin))
        return tuple(out)

    # -- whole-map checks ------------------------------------------------

    def check_objects_placed(self, plan: Floorplan, objects: tuple[WorldObject, ...]) -> None:
        """An object with a position and a region must lie in that region's polygon."""
        for obj in objects:
            if obj.position is None or obj.location not in plan.region_names:
                continue
            if not plan.region(obj.location).polygon.covers(Point(obj.position)):
                raise self.src.error(
                    self.object_nodes[obj.name]["at"],
                    f"object '{obj.name}' is at ({obj.position[0]:g}, {obj.position[1]:g}), outside its region '{obj.location}'",
                )

    def check_room_for_robot(self, plan: Floorplan) -> None:
        """Each region must have some place of its own where the whole robot fits: inside the map's
        outline and clear of the obstacles as the planner grows them, MIN_GAP wide at least."""
        radius = plan.robot.radius
        grown = self.grown
        inside_map = unary_union([r.polygon for r in plan.regions]).buffer(-radius)
        shapely.prepare(inside_map)
        for region in plan.regions:
            own = self.index.own_space(region.name)
            if _fits_at_centre(own, inside_map, grown):
                continue  # most rooms: no geometry to build
            if not inside_map.intersects(own) or own.intersection(inside_map).area <= AREA_TOLERANCE:
                size = region.polygon.bounds
                raise self.src.error(
                    self.names[region.name][1],
                    f"the robot (radius {radius:g} m) does not fit in region '{region.name}' "
                    f"({size[2] - size[0]:.3g} m x {size[3] - size[1]:.3g} m) without leaving the map",
                    hint="check the robot's radius (metres) and the region's size",
                )
            free = grown.free_part(own.intersection(inside_map))
            if free.area <= AREA_TOLERANCE or free.buffer(-MIN_GAP / 2).is_empty:
                raise self.src.error(
                    self.names[region.name][1],
                    f"region '{region.name}' has no free space for the robot (radius {radius:g} m)",
                    hint="obstacles, walls or nested areas cover all of it, or leave only a strip the robot cannot reach",
                )

    def check_start(self, plan: Floorplan, robot_nodes: dict[str, Node]) -> str:
        x, y = plan.robot.start
        region = plan.abstraction(x, y)
        if region is None:
            raise self.src.error(robot_nodes["start"], f"the robot starts at ({x:g}, {y:g}), outside every region")
        centre = Point(x, y)
        radius = plan.robot.radius
        grown = self.grown
        if grown.blocks(centre):
            obstacle = plan.obstacles[grown.nearest(centre)]
            gap = obstacle.polygon.distance(centre)
            how = "overlaps" if gap < radius else f"is {gap:.4g} m from, within the planner's clearance {grown_radius(radius):.4g} m of,"
            raise self.src.error(
                robot_nodes["start"],
                f"the robot at its start ({x:g}, {y:g}) {how} {obstacle.kind} '{obstacle.name}'",
                hint=f"the robot is a disc of radius {radius:g} m; move the start into free space",
            )
        return region

    def check_reachable(self, adjacency: tuple[Adjacency, ...], regions: tuple[Region, ...], start: str) -> None:
        seen = reachable(adjacency, start)
        for region in regions:
            if region.name not in seen:
                raise self.src.error(
                    self.names[region.name][1],
                    f"region '{region.name}' cannot be reached from the robot's start in '{start}'",
                    hint="add a door or a wall gap at least the robot's diameter wide",
                )


def _fits_at_centre(own, inside_map, grown: GrownObstacles) -> bool:
    """A quick sufficient test for room: the region's centroid has MIN_GAP / 2 of room all round."""
    probe = own.centroid
    margin = MIN_GAP / 2
    return (
        own.contains(probe) and own.boundary.distance(probe) >= margin and inside_map.contains(probe)
        and not grown.blocks(probe, margin)
    )


def _absent(node: Node | None) -> bool:
    """An optional section left out or left empty (``doors:`` with nothing after it)."""
    return node is None or node.tag == "tag:yaml.org,2002:null"
