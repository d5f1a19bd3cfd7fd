"""The JSON payloads robots and the runtime exchange over Zenoh, with their version (docs/robots.md).

Each message is a JSON object with ``"version": 1``. The schemas below are
JSON Schema documents: docs/robots.md prints them and the MCAP recording
stores its own beside its channels. :func:`check_message` holds an incoming
payload to its schema's required keys and types, so a robot that speaks
another version or sends nonsense is a clear fault, not a KeyError.
"""

from __future__ import annotations

import json

from semplan.runtime.robot import ACTION_STATES, RobotFault

SCHEMA_VERSION = 1

_VERSION = {"const": SCHEMA_VERSION}
_NUMBER = {"type": "number"}
_VALUE = {"type": ["boolean", "integer", "string"]}

SCHEMAS: dict[str, dict] = {
    "sensor": {
        "title": "semplan.sensor",
        "description": "published on <prefix>/sensors/<name> whenever the value may have changed, and periodically",
        "type": "object",
        "required": ["version", "name", "value"],
        "properties": {
            "version": _VERSION,
            "name": {"type": "string"},
            "value": _VALUE,
            "seq": {"type": "integer", "description": "the robot's state counter when the value was read"},
            "time": _NUMBER,
        },
    },
    "pose": {
        "title": "semplan.pose",
        "description": "published on <prefix>/pose",
        "type": "object",
        "required": ["version", "x", "y"],
        "properties": {
            "version": _VERSION, "x": _NUMBER, "y": _NUMBER,
            "region": {"type": ["string", "null"], "description": "A(x, y); omitted: the runtime computes it from the map"},
            "seq": {"type": "integer", "description": "as for sensors"},
            "time": _NUMBER,
        },
    },
    "request": {
        "title": "semplan.action_request",
        "description": "query payload on <prefix>/actions/<verb>/<target> (or <prefix>/actions/<verb> without a target)",
        "type": "object",
        "required": ["version", "op", "id"],
        "properties": {
            "version": _VERSION,
            "op": {"enum": ["start", "status", "cancel"]},
            "id": {"type": "string", "description": "chosen by the runtime at start, the same for status and cancel"},
            "step": {"type": "integer", "description": "the controller step the action belongs to"},
            "believed": {"type": ["string", "null"],
                         "description": "where the controller put the robot the step before: a move may pass it"},
        },
    },
    "status": {
        "title": "semplan.action_status",
        "description": "the reply to every request",
        "type": "object",
        "required": ["version", "id", "state"],
        "properties": {
            "version": _VERSION,
            "id": {"type": "string"},
            "state": {"enum": list(ACTION_STATES)},
            "note": {"type": "string", "description": "why it failed, or what it found"},
            "no_effect": {"type": "boolean"},
            "blocked_by": {"type": ["string", "null"]},
            "interrupted_in": {"type": ["string", "null"]},
            "words": {"type": "string"},
            "seq": {"type": "integer", "description": "sensor readings at least this fresh show the action's effect"},
            "quiet": {"type": "boolean", "description": "nothing is scheduled to change the world by itself"},
            "events": {"type": "array", "items": {"type": "string"}},
            "path": {"type": "array", "items": {"type": "array", "items": _NUMBER}, "description": "[time, x, y] driven"},
            "regions_entered": {"type": "array", "items": {"type": "string"}},
            "entered_at": {"type": "array", "items": {"type": "integer"}, "description": "index in path of each entry"},
        },
    },
    "stop": {
        "title": "semplan.stop",
        "description": "query payload on <prefix>/stop: stop moving now; the reply is the same object",
        "type": "object",
        "required": ["version"],
        "properties": {"version": _VERSION},
    },
}

_TYPES = {"object": dict, "array": list, "string": str, "number": (int, float), "integer": int, "boolean": bool, "null": type(None)}


def _fits(value, rule: dict) -> bool:
    if "const" in rule:
        return value == rule["const"] and not isinstance(value, bool)
    if "enum" in rule:
        return value in rule["enum"]
    kinds = rule.get("type")
    if kinds is None:
        return True
    kinds = [kinds] if isinstance(kinds, str) else kinds
    for kind in kinds:
        if isinstance(value, bool) and kind not in ("boolean",):
            continue
        if isinstance(value, _TYPES[kind]):
            return True
    return False


def check_message(kind: str, payload: bytes | str, where: str) -> dict:
    """The payload as a dict, or a RobotFault naming ``where`` and what is wrong with it."""
    try:
        data = json.loads(payload)
    except (ValueError, UnicodeDecodeError) as exc:
        raise RobotFault(f"{where}: the payload is not JSON ({exc})") from None
    schema = SCHEMAS[kind]
    if not isinstance(data, dict):
        raise RobotFault(f"{where}: expected a JSON object ({schema['title']}), got {type(data).__name__}")
    if data.get("version") != SCHEMA_VERSION:
        raise RobotFault(f"{where}: schema version {data.get('version')!r}, but semplan speaks version {SCHEMA_VERSION}")
    for key in schema["required"]:
        if key not in data:
            raise RobotFault(f"{where}: {schema['title']} lacks '{key}'")
    for key, rule in schema["properties"].items():
        if key in data and not _fits(data[key], rule):
            raise RobotFault(f"{where}: '{key}' = {data[key]!r} does not fit {schema['title']}")
    return data


def encode(kind: str, **fields) -> str:
    """A message of ``kind`` with the version field, as JSON text."""
    assert kind in SCHEMAS
    return json.dumps({"version": SCHEMA_VERSION, **fields})
