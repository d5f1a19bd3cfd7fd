"""Robot files: which handler reads each sensor and carries out each action (the format is in docs/robots.md).

A robot file is YAML, read with the safe composer so that every mistake points
at its file, line and column. Each handler is one of

- ``module:function``: a Python callable, imported when the file is read;
- ``plugin``: the robot class named by ``plugin:``, registered under the
  ``semplan.robots`` entry point group (a package such as ``semplan-turtlebot``);
- ``zenoh``: the robot process on the other end of the ``zenoh:`` settings;
- ``ros2 <how> <name>``: a topic, service or Nav2 action of the ROS 2 system of
  the ``ros2:`` settings (``semplan.runtime.ros2``).

:func:`check_against_spec` then holds the file to the spec: every input and
every action the spec has needs a handler, and a handler for something the
spec does not have is an error too, each reported in both files.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import sys
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from yaml.nodes import MappingNode, Node

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.gr1 import EnumDomain, GR1Spec
from semplan.runtime.zenoh_link import DEFAULT_PREFIX, MODES, ZenohSettings, endpoint_host, prefix_problem
from semplan.world.yamlnodes import YamlSource, suggest

ENTRY_POINT_GROUP = "semplan.robots"
FORMAT = 1
#: verbs the runtime issues without the spec declaring them: moves come from `location`, stay when nothing is on
RUNTIME_VERBS = ("move", "stay")
TOP_KEYS = ("format", "name", "map", "zenoh", "ros2", "plugin", "options", "pose", "stop", "sensors", "actions", "timeouts")
#: the keys of ``zenoh:`` (docs/robots.md, "Zenoh"); ``endpoints`` is the shorthand of ``connect``
ZENOH_KEYS = ("prefix", "mode", "connect", "listen", "endpoints", "scouting", "config")
#: default seconds a handler call may take before it counts as hung
DEFAULT_CALL_TIMEOUT = 5.0


@dataclass(frozen=True)
class Handler:
    """Where one mapping goes: ``kind`` is "python", "plugin", "zenoh" or "ros2"."""

    kind: str
    text: str
    span: SourceSpan
    function: Callable | None = None
    #: a ros2 handler's topic, service or action (semplan.runtime.ros2.Ros2Binding)
    ros2: object | None = None

    @property
    def label(self) -> str:
        return f"handler {self.text} ({self.span})"


@dataclass
class RobotConfig:
    path: str
    name: str
    source: YamlSource
    map_path: str | None = None
    #: the map as written in the file, and where
    map_line: tuple[str, SourceSpan] | None = None
    zenoh: ZenohSettings | None = None
    #: the ``ros2:`` settings (semplan.runtime.ros2.Ros2Settings)
    ros2: object | None = None
    plugin: type | None = None
    plugin_name: str | None = None
    options: dict = field(default_factory=dict)
    pose: Handler | None = None
    stop: Handler | None = None
    #: sensor name -> handler
    sensors: dict[str, Handler] = field(default_factory=dict)
    #: "verb" or "verb target" -> handler
    actions: dict[str, Handler] = field(default_factory=dict)
    #: "call" (one handler call), "action" (default per action), or a verb -> seconds
    timeouts: dict[str, float] = field(default_factory=dict)
    spans: dict[str, SourceSpan] = field(default_factory=dict)

    def action_handler(self, verb: str, target: str | None = None) -> Handler | None:
        return self.actions.get(f"{verb} {target}" if target else verb) or self.actions.get(verb)

    @property
    def call_timeout(self) -> float:
        return self.timeouts.get("call", DEFAULT_CALL_TIMEOUT)

    def floorplan(self):
        """The floorplan of ``map:``, or None; quoted in errors as a spec's map is (docs/architecture.md, "Files")."""
        if self.map_line is None:
            return None
        from semplan.world.loader import load_named_floorplan

        written, span = self.map_line
        return load_named_floorplan(Path(self.map_path), Path(self.path).parent.resolve(), written, span, self.source.text)


def load_robot(path: str) -> RobotConfig:
    return parse_robot(read_user_file(path, kind="robot file"), path)


@contextmanager
def _modules_beside(path: str):
    """While a robot file's handlers are imported, its folder comes first on ``sys.path``; after, sys.path is as it was.

    So `handlers:read` finds `handlers.py` beside the robot file without PYTHONPATH, and neither that folder
    nor what a handler module adds to the path outlives the load.
    """
    saved = list(sys.path)
    if not path.startswith("<"):
        sys.path.insert(0, str(Path(path).parent.resolve()))
        importlib.invalidate_caches()
    try:
        yield
    finally:
        sys.path[:] = saved


def parse_robot(text: str, path: str = "<robot>") -> RobotConfig:
    with _modules_beside(path):
        return _parse_robot(text, path)


def _parse_robot(text: str, path: str) -> RobotConfig:
    src = YamlSource(path, text, max_magnitude=1e9)
    root = src.compose()
    if root is None:
        raise src.error(None, "the robot file is empty", hint="see docs/robots.md for the format")
    entries = src.mapping(root, "the robot file", TOP_KEYS)
    config = RobotConfig(path, Path(path).stem, src)
    config.spans = {key: src.span(key_node) for key, key_node, _ in src.entries(root, "the robot file")}
    if "format" in entries and src.number(entries["format"], "format") != FORMAT:
        raise src.error(entries["format"], f"this is robot file format {entries['format'].value}; semplan reads format {FORMAT}")
    if "name" in entries:
        config.name = src.string(entries["name"], "name")
    if "map" in entries:
        config.map_path, config.map_line = _map_file(src, entries["map"], path)
    if "zenoh" in entries:
        config.zenoh = _zenoh(src, entries["zenoh"], path)
    if "ros2" in entries:
        from semplan.runtime.ros2 import DEFAULT_ROUTER, parse_ros2_section

        config.ros2 = parse_ros2_section(src, entries["ros2"])
        if config.zenoh is None:  # the ROS 2 session: to rmw_zenoh's router on this machine
            config.zenoh = ZenohSettings(connect=(DEFAULT_ROUTER,))
    if "plugin" in entries:
        config.plugin_name = src.string(entries["plugin"], "plugin")
        config.plugin = _plugin(src, entries["plugin"], config.plugin_name)
    if "options" in entries:
        config.options = {key: _plain(src, value) for key, _, value in src.entries(entries["options"], "options")}
    for key in ("pose", "stop"):
        if key in entries:
            setattr(config, key, _handler(src, entries[key], config, key))
    if "sensors" in entries:
        for name, _, node in src.entries(entries["sensors"], "sensors"):
            config.sensors[name] = _handler(src, node, config, f"sensor {name}")
    if "actions" in entries:
        for key, key_node, node in src.entries(entries["actions"], "actions"):
            if len(key.split()) not in (1, 2):
                raise src.error(key_node, f"'{key}' is not an action", hint="write 'verb' (every target) or 'verb target'")
            config.actions[" ".join(key.split())] = _handler(src, node, config, f"action {key}")
    if "timeouts" in entries:
        for key, key_node, node in src.entries(entries["timeouts"], "timeouts"):
            seconds = src.number(node, f"timeout {key}")
            if seconds <= 0:
                raise src.error(node, f"timeout {key} must be more than 0 seconds")
            config.timeouts[key] = seconds
    if config.pose is None:
        raise src.error(root, "the robot file needs a 'pose' handler", hint="the runtime reads the pose to know the region")
    return config


def _map_file(src: YamlSource, node: Node, robot_path: str) -> tuple[str, tuple[str, SourceSpan]]:
    """The floorplan named by ``map:``, held to the rule of a spec's map line: a `.yaml` or `.yml` file, nothing else."""
    from semplan.spec.compiler import map_line_problem

    written = src.string(node, "map")
    target = Path(robot_path).parent / written
    problem = map_line_problem(written, target)
    if problem:
        raise src.error(node, f"cannot use the map '{written}': {problem}")
    return str(target), (written, src.span(node))


def _zenoh(src: YamlSource, node: Node, robot_path: str) -> ZenohSettings:
    """The ``zenoh:`` settings, each checked at its place; what the file leaves out is its config file's or semplan's."""
    entries = src.mapping(node, "zenoh", ZENOH_KEYS)
    prefix = src.string(entries["prefix"], "zenoh prefix").strip("/") if "prefix" in entries else DEFAULT_PREFIX
    if prefix_problem(prefix):
        raise src.error(entries.get("prefix", node), prefix_problem(prefix), hint=f"e.g. {DEFAULT_PREFIX}")
    mode = None
    if "mode" in entries:
        mode = src.string(entries["mode"], "zenoh mode")
        if mode not in MODES:
            raise src.error(entries["mode"], f"'{mode}' is not a Zenoh mode a run's session takes",
                            hint=f"write {' or '.join(MODES)}; a router is zenohd's (or rmw_zenohd's) job")
    if "connect" in entries and "endpoints" in entries:
        raise src.error(entries["endpoints"], "'endpoints' is the shorthand of 'connect': give one of them")
    connect_node = entries.get("connect", entries.get("endpoints"))
    connect = _endpoints(src, connect_node) if connect_node is not None else None
    listen = _endpoints(src, entries["listen"]) if "listen" in entries else None
    multicast = gossip = None
    if "scouting" in entries:
        scouting = entries["scouting"]
        if isinstance(scouting, MappingNode):
            kinds = src.mapping(scouting, "zenoh scouting", ("multicast", "gossip"))
            multicast = src.boolean(kinds["multicast"], "multicast scouting") if "multicast" in kinds else None
            gossip = src.boolean(kinds["gossip"], "gossip scouting") if "gossip" in kinds else None
        else:  # the one flag of format 1's first robot files: both kinds at once
            multicast = gossip = src.boolean(scouting, "scouting (true, false, or {multicast: ..., gossip: ...})")
    config_file = None
    if "config" in entries:
        written = src.string(entries["config"], "zenoh config")
        target = Path(robot_path).parent / written
        if not target.is_file():
            raise src.error(entries["config"], f"the Zenoh configuration file '{written}' is not a file ({target})",
                            hint="a JSON5 file, relative to the robot file")
        config_file = str(target)
    return ZenohSettings(prefix, mode, connect, listen, multicast, gossip, config_file)


def _endpoints(src: YamlSource, node: Node) -> tuple[str, ...]:
    """A list of Zenoh endpoints, each held to endpoint_host at its place."""
    items = src.sequence(node, "zenoh endpoints")
    endpoints = tuple(src.string(item, "a zenoh endpoint") for item in items)
    for item, endpoint in zip(items, endpoints):
        try:
            endpoint_host(endpoint)
        except SemplanError as wrong:
            raise src.error(item, wrong.diagnostics[0].message) from None
    return endpoints


def _plugin(src: YamlSource, node: Node, name: str) -> type:
    found = {ep.name: ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}
    if name not in found:
        raise src.error(node, f"no robot '{name}' is registered under the '{ENTRY_POINT_GROUP}' entry points",
                        hint=suggest(name, sorted(found), "installed robots"))
    try:
        return found[name].load()
    except Exception as exc:  # a broken plugin package: say which, whatever it raised
        raise src.error(node, f"cannot load robot '{name}' ({found[name].value}): {type(exc).__name__}: {exc}") from None


def _plain(src: YamlSource, node: Node):
    """An option value as plain data (scalars, lists, mappings), for a plugin's constructor."""
    import yaml

    try:
        return yaml.safe_load(yaml.serialize(node))
    except ValueError:  # an int over Python's 4,300 digits
        raise src.error(node, "this option holds a number too large to read") from None


def _handler(src: YamlSource, node: Node, config: RobotConfig, what: str) -> Handler:
    text = src.string(node, f"the handler of {what}").strip()
    span = src.span(node)
    if text == "zenoh":
        if config.zenoh is None:
            raise src.error(node, f"{what} is mapped to zenoh, but the file has no 'zenoh:' settings (give them before the mappings)")
        return Handler("zenoh", text, span)
    if text.split()[:1] == ["ros2"]:
        return _ros2_handler(src, node, config, what, text, span)
    if text == "plugin":
        if config.plugin is None:
            raise src.error(node, f"{what} is mapped to the plugin, but the file names no 'plugin:' (give it before the mappings)")
        return Handler("plugin", text, span)
    module_name, colon, function_name = text.partition(":")
    if not colon or not module_name or not function_name:
        raise src.error(node, f"'{text}' is not a handler", hint="write module:function, plugin, zenoh, or ros2 ...")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # whatever importing the user's module raised
        raise src.error(node, f"cannot import module '{module_name}': {type(exc).__name__}: {exc}") from None
    function = module
    for part in function_name.split("."):
        function = getattr(function, part, None)
    if not callable(function):
        raise src.error(node, f"module '{module_name}' has no function '{function_name}'")
    return Handler("python", text, span, function)


def _ros2_handler(src: YamlSource, node: Node, config: RobotConfig, what: str, text: str, span: SourceSpan) -> Handler:
    from semplan.runtime.ros2 import parse_binding

    if config.ros2 is None:
        raise src.error(node, f"{what} is mapped to ROS 2, but the file has no 'ros2:' settings (give them before the mappings)")
    if what in ("pose", "stop") or what.startswith("sensor "):
        place = what.split()[0]
    else:
        place = "move" if what.split()[1] == "move" else "action"
    return Handler("ros2", text, span, ros2=parse_binding(src, node, text, place))


def check_against_spec(config: RobotConfig, spec: GR1Spec) -> None:
    """Every input and action of the spec has a handler, and every handler belongs to one; else errors in both files."""
    src = config.source
    spec_file = spec.metadata.get("spec_file") or spec.metadata.get("source") or spec.name
    spec_span = SourceSpan(str(spec_file), 1, 1)
    problems: list[Diagnostic] = []

    def missing(what: str, section: str, origin: SourceSpan | None) -> None:
        where = config.spans.get(section, SourceSpan(config.path, 1, 1))
        problems.append(Diagnostic(f"{what} of the spec has no handler in {config.path}", where, source_text=src.text,
                                   hint=f"add it under '{section}:'"))
        problems.append(Diagnostic(f"{what} is declared here", origin or spec_span, severity="note"))

    def extra(what: str, handler: Handler, known: list[str]) -> None:
        problems.append(Diagnostic(f"{what} is not in the spec {spec_file}", handler.span, source_text=src.text,
                                   hint=suggest(what.split(" ", 1)[1].strip("'"), known, "the spec has")))
        problems.append(Diagnostic(f"the spec has no {what}", spec_span, severity="note"))

    inputs = {v.name: v for v in spec.inputs}
    # a robot file describes the robot, not one task: a sensor of the map that this spec never reads is no error
    left_out = {entry["name"] for entry in spec.metadata.get("left_out", ())}
    for name, variable in inputs.items():
        if name not in config.sensors:
            missing(f"the input '{name}'", "sensors", variable.origin)
    for name, handler in config.sensors.items():
        if name not in inputs and name not in left_out:
            extra(f"input '{name}'", handler, sorted(inputs))

    wanted: dict[str, SourceSpan | None] = {}
    for v in spec.variables:
        if v.role == "action":
            wanted[f"{v.verb} {v.target}" if v.target else str(v.verb)] = v.origin
        elif v.role == "location" and isinstance(v.domain, EnumDomain) and len(v.domain.values) > 1:
            wanted.update({f"move {region}": v.origin for region in v.domain.values})
    verbs = {key.split()[0] for key in wanted}
    per_region_moves = any(key.startswith("move ") for key in config.actions)
    for key, origin in wanted.items():
        if key.startswith("move ") and not per_region_moves:
            key = "move"  # one message for every region, not one each
        if config.action_handler(*key.split(" ", 1)) is None and not any(p.message.startswith(f"the action '{key}'") for p in problems):
            missing(f"the action '{key}'", "actions", origin)
    for key, handler in config.actions.items():
        known = key in wanted if " " in key else (key in verbs or key in RUNTIME_VERBS)
        if not known:
            extra(f"action '{key}'", handler, sorted(wanted))
    if problems:
        raise SemplanError(problems)
