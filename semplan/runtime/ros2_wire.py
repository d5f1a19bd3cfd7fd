"""ROS 2 over Zenoh in rmw_zenoh's wire conventions, with CDR from the ROS 2 type definitions (docs/robots.md, ROS 2).

What a ROS 2 node on rmw_zenoh (Jazzy and later) sends, learnt from rmw_zenoh's
design notes and key-expression code, re-stated here:

- a topic, or a service, lives under ``<domain_id>/<name>/<type>/<type hash>``:
  the fully qualified name without its outer slashes, the DDS type name
  (``std_msgs::msg::dds_::Bool_``) and the type's RIHS01 hash (REP-2011);
- each sample, request and reply carries an attachment: the sequence number
  and the source timestamp (nanoseconds) as little-endian int64, then the
  16-byte GID of the sender as a length-prefixed byte string (33 bytes);
- a service is a queryable; a request is a query whose payload is the request
  message, answered by a reply whose payload is the response;
- each node and each publisher, subscription, service and client declares a
  liveliness token ``@ros2_lv/<domain>/<zid>/<nid>/<id>/<NN|MP|MS|SS|SC>/<enclave>/
  <namespace>/<node>[/<name>/<type>/<hash>/<qos>]``, with ``/`` written ``%``;
- a subscription or publisher with transient-local durability (a "latched"
  topic: AMCL's /amcl_pose, published only when the estimate changes) is a
  Zenoh advanced subscriber that asks the publishers' caches for their last
  samples, also of publishers that appear later, and an advanced publisher
  with a cache;
- payloads are CDR with its 4-byte encapsulation header.

The CDR comes from ``rosbags``, whose type store holds the ROS 2 Jazzy
messages; the few types it lacks (Nav2's NavigateToPose action, std_srvs'
Trigger, action_msgs' CancelGoal) are registered from their definition texts
below, with the library's own parser. rosbags is imported on first use, and
its absence named with the ``[robot]`` extra (semplan.extras).
"""

from __future__ import annotations

import hashlib
import itertools
import re
import struct
import threading
import time
from collections.abc import Callable
from functools import cache

#: the ROS 2 distribution whose message definitions the type store holds
DISTRO = "ros2_jazzy"
#: Nav2's nav2_msgs/action/NavigateToPose.action (ros-navigation/navigation2, main branch, as of Jazzy)
NAVIGATE_TO_POSE_ACTION = """\
geometry_msgs/PoseStamped pose
string behavior_tree
---
uint16 NONE=0
uint16 FAILED_TO_LOAD_BEHAVIOR_TREE=901
uint16 GOAL_TRANSFORMATION_ERROR=902
uint16 POSE_NOT_AVAILABLE=912
uint16 UNKNOWN=999
uint16 error_code
string error_msg
---
geometry_msgs/PoseStamped current_pose
builtin_interfaces/Duration navigation_time
builtin_interfaces/Duration estimated_time_remaining
int16 number_of_recoveries
float32 distance_remaining
"""
#: std_srvs/srv/Trigger.srv (ros2/common_interfaces)
TRIGGER_SERVICE = """\
---
bool success
string message
"""
#: action_msgs/srv/CancelGoal.srv (ros2/rcl_interfaces), comments left out
CANCEL_GOAL_SERVICE = """\
action_msgs/GoalInfo goal_info
---
int8 ERROR_NONE=0
int8 ERROR_REJECTED=1
int8 ERROR_UNKNOWN_GOAL_ID=2
int8 ERROR_GOAL_TERMINATED=3
int8 return_code
action_msgs/GoalInfo[] goals_canceling
"""
#: action_msgs/msg/GoalStatus codes
STATUS_ACCEPTED, STATUS_EXECUTING, STATUS_CANCELING, STATUS_SUCCEEDED, STATUS_CANCELED, STATUS_ABORTED = 1, 2, 3, 4, 5, 6
TERMINAL_STATUSES = (STATUS_SUCCEEDED, STATUS_CANCELED, STATUS_ABORTED)
ADMIN_SPACE = "@ros2_lv"
#: the QoS part of a liveliness token for reliable, volatile, keep-last-10 (rmw's default and its services' default)
DEFAULT_QOS = "::,10:,:,:,,"
#: the same for reliable, transient-local, keep-last-1: a topic of which the last message is what counts
LATCHED_QOS = ":1:,1:,:,:,,"
GID_BYTES = 16
ATTACHMENT = struct.Struct("<qqB16s")
#: a ROS 2 name: slash-separated tokens of letters, digits and underscores, not beginning with a digit
NAME_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class WireError(ValueError):
    """A message from the ROS side that does not follow the conventions above (it names what and why)."""


@cache
def typestore():
    """The ROS 2 Jazzy type store, with NavigateToPose, Trigger and CancelGoal registered."""
    from semplan.extras import require

    require("rosbags", "a robot file's ros2 handlers")
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores(DISTRO))
    types: dict = {}
    types.update(_action_types("nav2_msgs/action/NavigateToPose", NAVIGATE_TO_POSE_ACTION))
    types.update(_service_types("std_srvs/srv/Trigger", TRIGGER_SERVICE))
    types.update(_service_types("action_msgs/srv/CancelGoal", CANCEL_GOAL_SERVICE))
    store.register(types)
    return store


def _parts(text: str, count: int) -> list[str]:
    parts = re.split(r"^---\s*$", text, flags=re.MULTILINE)
    if len(parts) != count:
        raise ValueError(f"a definition with {count} parts separated by --- was expected")
    return parts


def _messages(definitions: dict[str, str]) -> dict:
    """Parse each ``name: text`` with rosbags' .msg parser, keeping names in any namespace (msg, srv, action).

    The parser files a type it does not know the namespace of under ``msg``; the
    names of this batch are moved back where they belong, in keys and references.
    """
    from rosbags.typesys import get_types_from_msg
    from rosbags.typesys.base import Nodetype

    filed = {name.replace("/srv/", "/msg/"): name for name in definitions}

    def moved(desc):
        if desc[0] == Nodetype.NAME:
            return (desc[0], filed.get(desc[1], desc[1]))
        if desc[0] in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            return (desc[0], (moved(desc[1][0]), desc[1][1]))
        return desc

    parsed: dict = {}
    for name, text in definitions.items():
        parsed.update(get_types_from_msg(text.replace("/srv/", "/msg/"), name.replace("/srv/", "/msg/")))
    return {filed.get(key, key): (consts, [(field, moved(desc)) for field, desc in fields])
            for key, (consts, fields) in parsed.items()}


def _service_parts(name: str, request: str, response: str) -> dict[str, str]:
    """A service's request, response, event and the service itself, as REP-2011 describes them for its type hash."""
    return {
        f"{name}_Request": request,
        f"{name}_Response": response,
        f"{name}_Event": (f"service_msgs/msg/ServiceEventInfo info\n{name}_Request[<=1] request\n"
                          f"{name}_Response[<=1] response\n"),
        name: f"{name}_Request request_message\n{name}_Response response_message\n{name}_Event event_message\n",
    }


def _service_types(name: str, text: str) -> dict:
    request, response = _parts(text, 2)
    return _messages(_service_parts(name, request, response))


def _action_types(name: str, text: str) -> dict:
    """An action's goal, result and feedback, and the services and topic rcl_action builds from them."""
    goal, result, feedback = _parts(text, 3)
    uuid = "unique_identifier_msgs/UUID goal_id\n"
    definitions = {f"{name}_Goal": goal, f"{name}_Result": result, f"{name}_Feedback": feedback,
                   f"{name}_FeedbackMessage": f"{uuid}{name}_Feedback feedback\n"}
    definitions.update(_service_parts(f"{name}_SendGoal", f"{uuid}{name}_Goal goal\n",
                                      "bool accepted\nbuiltin_interfaces/Time stamp\n"))
    definitions.update(_service_parts(f"{name}_GetResult", uuid, f"int8 status\n{name}_Result result\n"))
    return _messages(definitions)


# -- names and keys ------------------------------------------------------------


def dds_type_name(type_name: str) -> str:
    """``std_msgs/msg/Bool`` as rmw names it on the wire: ``std_msgs::msg::dds_::Bool_``."""
    package, kind, name = type_name.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def type_hash(type_name: str) -> str:
    """The RIHS01 hash of a message or service type (REP-2011), from its definition in the type store."""
    return typestore().hash_rihs01(type_name)


def name_problem(name: str) -> str | None:
    """Why ``name`` is not a ROS 2 topic, service or action name (relative or absolute), or None."""
    tokens = name[1:].split("/") if name.startswith("/") else name.split("/")
    if not name or name == "/" or not all(NAME_TOKEN.fullmatch(t) for t in tokens):
        return (f"'{name}' is not a ROS 2 name: write tokens of letters, digits and underscores between slashes, "
                f"e.g. /navigate_to_pose")
    return None


def qualified(name: str, namespace: str) -> str:
    """The fully qualified name of ``name`` in ``namespace`` (an absolute name is its own)."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def entity_key(domain_id: int, name: str, type_name: str, hash_part: str | None = None) -> str:
    """The key expression of a topic or service; ``hash_part`` ``*`` matches every hash of the type."""
    return f"{domain_id}/{name.strip('/')}/{dds_type_name(type_name)}/{hash_part or type_hash(type_name)}"


def mangled(name: str) -> str:
    return name.replace("/", "%")


def liveliness_key(domain_id: int, zid: str, node_id: int, entity_id: int, kind: str, namespace: str, node: str,
                   name: str | None = None, type_name: str | None = None, qos: str = DEFAULT_QOS) -> str:
    """The liveliness token of a node (``NN``) or of one of its entities (``MP``, ``MS``, ``SS``, ``SC``)."""
    parts = [ADMIN_SPACE, str(domain_id), zid, str(node_id), str(entity_id), kind, mangled("/"), mangled(namespace),
             mangled(node)]
    if name is not None and type_name is not None:
        parts += [mangled(name), mangled(dds_type_name(type_name)), type_hash(type_name), qos]
    return "/".join(parts)


def encode_attachment(sequence: int, stamp_ns: int, gid: bytes) -> bytes:
    return ATTACHMENT.pack(sequence, stamp_ns, GID_BYTES, gid)


def decode_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence number, source timestamp in ns, GID) of an rmw_zenoh attachment."""
    if len(data) != ATTACHMENT.size:
        raise WireError(f"an attachment of {len(data)} bytes; rmw_zenoh's has {ATTACHMENT.size}")
    sequence, stamp, length, gid = ATTACHMENT.unpack(data)
    if length != GID_BYTES:
        raise WireError(f"an attachment whose GID is {length} bytes; rmw_zenoh's is {GID_BYTES}")
    return sequence, stamp, gid


def encode(message, type_name: str) -> bytes:
    return bytes(typestore().serialize_cdr(message, type_name))


def decode(data: bytes, type_name: str):
    """The message of CDR ``data``; anything the type cannot read is a WireError naming the type."""
    try:
        return typestore().deserialize_cdr(data, type_name)
    except Exception as exc:  # rosbags raises several kinds for a payload that is not this type
        raise WireError(f"{len(data)} bytes that are not a CDR {type_name}: {type(exc).__name__}: {exc}") from None


def message(type_name: str, **fields):
    """A message of the type store's class for ``type_name``."""
    return typestore().types[type_name](**fields)


def stamp(seconds: float):
    """A builtin_interfaces/msg/Time."""
    whole = int(seconds // 1)
    return message("builtin_interfaces/msg/Time", sec=whole, nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


# -- a node on a Zenoh session ---------------------------------------------------------


class Node:
    """One ROS 2 node on a Zenoh session, as rmw_zenoh makes one: tokens, publishers, subscriptions, services, clients.

    Subscriptions and service calls match every type hash of their type
    (``*``): a robot on another distribution, or a hash computed differently,
    still answers; what the node itself declares carries the hash of the
    type store.
    """

    def __init__(self, session, domain_id: int, namespace: str, name: str):
        self.session, self.domain_id, self.namespace, self.name = session, domain_id, namespace, name
        self.zid = str(session.zid())
        self._ids = itertools.count(1)
        #: GID -> the sequence numbers of that publisher's samples or that client's requests, each from 1 as rmw's
        self._sequences: dict[bytes, itertools.count] = {}
        self._declared: list = []
        self._lock = threading.Lock()
        self._token(liveliness_key(domain_id, self.zid, 0, 0, "NN", namespace, name))

    def _token(self, key: str) -> bytes:
        """Declare the liveliness token ``key``; the GID of its entity is derived from it (unique, as rmw's is)."""
        self._declared.append(self.session.liveliness().declare_token(key))
        return hashlib.sha256(key.encode()).digest()[:GID_BYTES]

    def _entity(self, kind: str, name: str, type_name: str, qos: str = DEFAULT_QOS) -> tuple[str, bytes]:
        full = qualified(name, self.namespace)
        gid = self._token(liveliness_key(self.domain_id, self.zid, 0, next(self._ids), kind, self.namespace, self.name,
                                         full, type_name, qos))
        return full, gid

    def attachment(self, gid: bytes, sequence: int | None = None) -> bytes:
        """The attachment of the entity ``gid``'s next sample or request, or of a reply to request ``sequence``."""
        if sequence is None:
            sequence = next(self._sequences.setdefault(gid, itertools.count(1)))
        return encode_attachment(sequence, time.time_ns(), gid)

    def subscribe(self, name: str, type_name: str, callback: Callable[[object], None],
                  on_error: Callable[[str], None]) -> None:
        """Call ``callback(message)`` for each sample; a sample that is not the type goes to ``on_error``.

        The subscription is transient-local: it also gets the last message a
        latched publisher sent before it (or it) appeared; a volatile
        publisher's messages come as they are sent.
        """
        import zenoh.ext

        full, _ = self._entity("MS", name, type_name, LATCHED_QOS)

        def received(sample) -> None:
            try:
                callback(decode(sample.payload.to_bytes(), type_name))
            except WireError as wrong:
                on_error(f"{full}: {wrong}")

        history = zenoh.ext.HistoryConfig(detect_late_publishers=True, max_samples=1)
        self._declared.append(zenoh.ext.declare_advanced_subscriber(
            self.session, entity_key(self.domain_id, full, type_name, "*"), received, history=history))

    def publisher(self, name: str, type_name: str, latched: bool = False) -> Callable[[object], None]:
        """A function that publishes one message on ``name``; a latched publisher keeps the last for late subscribers
        (its session needs Zenoh's timestamping, as rmw_zenoh's sessions have it)."""
        import zenoh.ext

        full, gid = self._entity("MP", name, type_name, LATCHED_QOS if latched else DEFAULT_QOS)
        key = entity_key(self.domain_id, full, type_name)
        if latched:
            publisher = zenoh.ext.declare_advanced_publisher(self.session, key, cache=zenoh.ext.CacheConfig(max_samples=1),
                                                             publisher_detection=True)
        else:
            publisher = self.session.declare_publisher(key)
        self._declared.append(publisher)
        return lambda msg: publisher.put(encode(msg, type_name), attachment=self.attachment(gid))

    def client(self, name: str, service_type: str) -> Callable[[object, float], object]:
        """A function ``call(request, timeout)`` that returns the response; TimeoutError when none came,
        ConnectionError when the session closed, WireError when the answer is not the response."""
        full, gid = self._entity("SC", name, service_type)
        key = entity_key(self.domain_id, full, service_type, "*")

        def call(request, timeout: float):
            import zenoh

            try:
                replies = list(self.session.get(key, payload=encode(request, f"{service_type}_Request"),
                                                attachment=self.attachment(gid), timeout=timeout))
            except zenoh.ZError as exc:  # the session closed under the call (the run ended)
                raise ConnectionError(f"{full}: {exc}") from None
            for reply in replies:
                if reply.ok is None:
                    raise WireError(f"{full} answered with an error: {reply.err.payload.to_string()}")
                return decode(reply.ok.payload.to_bytes(), f"{service_type}_Response")
            raise TimeoutError(f"{full} did not answer within {timeout:g} s")

        return call

    def service(self, name: str, service_type: str, handler: Callable[[object, Callable[[object], None]], None]) -> None:
        """Serve ``name``: ``handler(request, respond)`` may respond at once or later (an action's result).

        A response carries the request's sequence number and the client's GID, as rmw_zenoh's do.
        """
        full, gid = self._entity("SS", name, service_type)
        key = entity_key(self.domain_id, full, service_type)

        def queried(query) -> None:
            try:
                sequence, _, client = decode_attachment(query.attachment.to_bytes()) if query.attachment else (0, 0, gid)
                request = decode(query.payload.to_bytes(), f"{service_type}_Request")
            except WireError as wrong:
                query.reply_err(str(wrong))
                return

            def respond(response) -> None:
                with self._lock:
                    query.reply(key, encode(response, f"{service_type}_Response"), attachment=self.attachment(client, sequence))
                    query.drop()

            handler(request, respond)

        self._declared.append(self.session.declare_queryable(key, queried))

    def close(self) -> None:
        for entity in reversed(self._declared):
            entity.undeclare()
        self._declared.clear()
