"""The Zenoh payloads: a message of another version, or one that does not fit its schema, is a clear robot fault."""

from __future__ import annotations

import json

import pytest

from semplan.runtime.robot import RobotFault
from semplan.runtime.schema import SCHEMA_VERSION, SCHEMAS, check_message, encode


def test_every_message_the_runtime_sends_fits_its_schema():
    request = encode("request", op="start", id="a1", run="r1", step=3, believed="kitchen")
    assert check_message("request", request, "k") == {"version": SCHEMA_VERSION, "op": "start", "id": "a1", "run": "r1",
                                                       "step": 3, "believed": "kitchen"}
    assert check_message("stop", encode("stop", run="r1"), "k") == {"version": SCHEMA_VERSION, "run": "r1"}
    assert check_message("lease", encode("lease", op="acquire", run="r1"), "k")["op"] == "acquire"


@pytest.mark.parametrize(
    ("kind", "payload", "message"),
    [
        ("sensor", {"version": 2, "name": "has_beer", "value": True}, "schema version 2, but semplan speaks version 1"),
        ("sensor", {"version": 1, "name": "has_beer"}, "semplan.sensor lacks 'value'"),
        ("sensor", {"version": 1, "name": "has_beer", "value": [1]}, "'value' = [1] does not fit semplan.sensor"),
        ("pose", {"version": 1, "x": "2", "y": 5.0}, "'x' = '2' does not fit semplan.pose"),
        ("pose", {"version": 1, "x": True, "y": 5.0}, "'x' = True does not fit semplan.pose"),
        ("status", {"version": 1, "id": "a1", "state": "done"}, "'state' = 'done' does not fit semplan.action_status"),
        ("status", [1, 2], "expected a JSON object (semplan.action_status), got list"),
        ("status", "{not json", "the payload is not JSON"),
    ],
)
def test_messages_that_do_not_fit_are_faults_naming_the_key(kind, payload, message):
    raw = payload if isinstance(payload, str) else json.dumps(payload)
    with pytest.raises(RobotFault) as caught:
        check_message(kind, raw, "semplan/robot/pose")
    assert message in str(caught.value) and str(caught.value).startswith("semplan/robot/pose: ")


def test_the_schemas_are_json_schema_documents_with_a_version():
    for schema in SCHEMAS.values():
        assert schema["type"] == "object" and "version" in schema["required"]
        assert schema["properties"]["version"] == {"const": SCHEMA_VERSION}
