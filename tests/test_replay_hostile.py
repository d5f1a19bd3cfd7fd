"""``replay`` of damaged, hostile and foreign recordings (issue 21, item 9): each one a clear error, exit 2.

The recordings are made here: a good one cut at many offsets and with a byte
flipped at many offsets, zstd and lz4 bombs built with the same libraries the
MCAP writer uses, MCAP files of other profiles and schemas, and semplan
recordings whose messages are not what semplan writes. They are replayed in
one child process whose address space is capped (``RLIMIT_AS``), so a bomb
that got decompressed would end in a MemoryError instead of passing slowly.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
#: a gibibyte of zeros: what each bomb decompresses to (about 40 KB of zstd)
BOMB_BYTES = 1 << 30
#: the address space the replays get: room for semplan and a recording, none for a bomb
ADDRESS_SPACE = 900 << 20

#: the child: replays every recording it is given under the cap, and says how each ended
DRIVER = """
import json, resource, sys
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
from click.testing import CliRunner
from semplan.cli import main
ended = {}
for path in sys.argv[2:]:
    for extra in ([], ["--json"], ["--render", path + ".svg"], ["--animate", path + ".html"]):
        result = CliRunner().invoke(main, ["replay", path, *extra])
        raised = result.exception if result.exception is not None and not isinstance(result.exception, SystemExit) else None
        ended[" ".join([path, *extra])] = {"exit": result.exit_code, "raised": repr(raised) if raised else None,
                                           "stdout": result.stdout[-2000:], "stderr": result.stderr[-600:]}
print(json.dumps(ended))
"""


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> bytes:
    record = tmp_path_factory.mktemp("good") / "beer.mcap"
    result = CliRunner().invoke(main, ["simulate", BEER, "--samples", "600", "--record", str(record)])
    assert result.exit_code == 0, result.output
    return record.read_bytes()


def _mcap(profile: str, channels: list[tuple[str, str, str]], messages: list[tuple[int, bytes]]) -> bytes:
    """An MCAP file written by the mcap library: ``channels`` as (topic, message encoding, schema encoding)."""
    from mcap.writer import Writer

    stream = io.BytesIO()
    writer = Writer(stream)
    writer.start(profile=profile, library="a test")
    ids = []
    for topic, encoding, schema_encoding in channels:
        schema = writer.register_schema(f"{topic}.schema", schema_encoding, b"{}")
        ids.append(writer.register_channel(topic, encoding, schema))
    for index, data in messages:
        writer.add_message(ids[index], 0, data, 0)
    writer.finish()
    return stream.getvalue()


def _bomb(compression: str, declared: int) -> bytes:
    """A semplan-profile MCAP whose one chunk decompresses to BOMB_BYTES of zeros but says it holds ``declared``."""
    from mcap.data_stream import RecordBuilder
    from mcap.records import Chunk, DataEnd, Footer, Header

    if compression == "zstd":
        import zstandard

        packer = zstandard.ZstdCompressor(level=3).compressobj()
        zeros = bytes(1 << 20)
        data = b"".join(packer.compress(zeros) for _ in range(BOMB_BYTES >> 20)) + packer.flush()
    else:
        import lz4.frame

        packer = lz4.frame.LZ4FrameCompressor()
        zeros = bytes(1 << 20)
        data = packer.begin() + b"".join(packer.compress(zeros) for _ in range(BOMB_BYTES >> 24)) + packer.flush()
    builder = RecordBuilder()
    Header(profile="semplan", library="a bomb").write(builder)
    Chunk(compression=compression, data=data, message_start_time=0, message_end_time=0, uncompressed_crc=0,
          uncompressed_size=declared).write(builder)
    DataEnd(data_section_crc=0).write(builder)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(builder)
    magic = b"\x89MCAP0\r\n"
    return magic + builder.end() + magic


def _semplan_with(messages: dict[str, object]) -> bytes:
    """A semplan-profile recording whose run messages are ``messages`` (topic -> JSON value, or raw bytes)."""
    topics = list(messages)
    encoded = [value if isinstance(value, bytes) else json.dumps(value).encode() for value in messages.values()]
    return _mcap("semplan", [(topic, "json", "jsonschema") for topic in topics], list(enumerate(encoded)))


def _recorded(good: bytes) -> list[tuple[str, object]]:
    """The JSON messages of a good recording (semplan's channels, not Foxglove's protobuf ones), as (topic, JSON value)."""
    from mcap.reader import make_reader

    return [(channel.topic, json.loads(message.data)) for _, channel, message in make_reader(io.BytesIO(good)).iter_messages()
            if channel.message_encoding == "json"]


def _rewritten(messages: list[tuple[str, object]]) -> bytes:
    """A semplan recording of ``messages``, as the mcap library writes it."""
    topics = list(dict.fromkeys(topic for topic, _ in messages))
    channels = [(topic, "json", "jsonschema") for topic in topics]
    return _mcap("semplan", channels, [(topics.index(topic), json.dumps(value).encode()) for topic, value in messages])


def misshapen(good: bytes) -> dict[str, bytes]:
    """The good recording with one field of its first step, or of its end, of another type."""
    messages = _recorded(good)
    cases = {}
    for label, index in (("step", next(i for i, (t, _) in enumerate(messages) if t == "/semplan/steps")),
                         ("end", next(i for i, (t, v) in enumerate(messages) if t == "/semplan/run" and v["kind"] == "end"))):
        topic, value = messages[index]
        for key in value:
            for name, wrong in (("int", 5), ("str", "x"), ("null", None), ("dict", {}), ("nested", [[1]])):
                changed = list(messages)
                changed[index] = (topic, {**value, key: wrong})
                cases[f"{label}-{key}-{name}"] = _rewritten(changed)
    end = next(i for i, (t, v) in enumerate(messages) if t == "/semplan/run" and v["kind"] == "end")
    for world in ("initial_world", "final_world"):
        for name, key, wrong in (("short", "pose", [1]), ("nan", "pose", [float("nan"), 0]), ("none", "open", {}),
                                 ("attic", "objects", {"beer": "attic"}), ("attic", "person", "attic"),
                                 ("yes", "open", {"bedroom_door": "yes"})):
            changed = list(messages)
            topic, value = changed[end]
            changed[end] = (topic, {**value, world: {**value[world], key: wrong}})
            cases[f"{world}-{key}-{name}"] = _rewritten(changed)
    return cases


def _start() -> dict:
    return {"kind": "start", "spec": "beer", "map": "", "scenario": "none", "sync": "on-completion"}


def hostile(good: bytes) -> dict[str, bytes]:
    """Every damaged, hostile or foreign recording of the test, by name."""
    cases: dict[str, bytes] = {}
    stride = max(1, len(good) // 160)
    for offset in [*range(0, len(good), stride), *range(len(good) - 40, len(good))]:
        cases[f"cut-{offset:06d}"] = good[:offset]
    for offset in [*range(0, len(good), stride), *range(len(good) - 60, len(good))]:
        flipped = bytearray(good)
        flipped[offset] ^= 0xFF
        cases[f"flip-{offset:06d}"] = bytes(flipped)
    cases["zstd-bomb-declared"] = _bomb("zstd", BOMB_BYTES)
    cases["zstd-bomb-understated"] = _bomb("zstd", 1000)
    cases["lz4-bomb-understated"] = _bomb("lz4", 1000)
    cases["ros2-bag"] = _mcap("ros2", [("/chatter", "cdr", "ros2msg")], [(0, b"\x00\x01\x00\x00hello")])
    cases["foxglove-json"] = _mcap("", [("/semplan/steps", "json", "jsonschema")], [(0, b'{"step": 0}')])
    cases["steps-in-protobuf"] = _mcap("semplan", [("/semplan/steps", "protobuf", "protobuf")], [(0, b"\x08\x01")])
    cases["other-topics-only"] = _mcap("semplan", [("/camera", "json", "jsonschema")], [(0, b"{}")])
    cases["step-is-a-list"] = _semplan_with({"/semplan/run": _start(), "/semplan/steps": [1, 2]})
    cases["step-missing-fields"] = _semplan_with({"/semplan/run": _start(), "/semplan/steps": {"step": 0},
                                                 "/semplan/pose": {"kind": "end"}})
    step = json.loads(_first_step(good))
    cases["step-of-wrong-types"] = _semplan_with({"/semplan/run": _start(), "/semplan/steps": {**step, "path": 5}})
    cases["end-of-wrong-types"] = _semplan_with({"/semplan/steps": step, "/semplan/run": {"kind": "end", "spec": 1}})
    cases["deep-json"] = _semplan_with({"/semplan/run": _start(), "/semplan/steps": b"[" * 200_000 + b"]" * 200_000})
    cases["huge-number"] = _semplan_with({"/semplan/run": _start(), "/semplan/steps": b'{"step": ' + b"9" * 5000 + b"}"})
    cases["floorplan-not-text"] = _semplan_with({"/semplan/floorplan": {"path": 3, "yaml": []}})
    cases["not-mcap"] = b"PK\x03\x04 a zip file, not a recording"
    cases["empty"] = b""
    return cases


def _first_step(good: bytes) -> bytes:
    from mcap.reader import make_reader

    reader = make_reader(io.BytesIO(good))
    return next(message.data for _, channel, message in reader.iter_messages() if channel.topic == "/semplan/steps")


def test_every_damaged_or_foreign_recording_is_a_clear_error_in_bounded_memory(good, tmp_path):
    files = {}
    refused = hostile(good)
    for name, data in {**refused, **misshapen(good)}.items():
        files[name] = tmp_path / f"{name}.mcap"
        files[name].write_bytes(data)
    files["good"] = tmp_path / "good.mcap"
    files["good"].write_bytes(good)
    child = subprocess.run([sys.executable, "-c", DRIVER, str(ADDRESS_SPACE), *map(str, files.values())],
                           capture_output=True, text=True, timeout=900)
    assert child.returncode == 0, child.stderr[-3000:]
    ended = json.loads(child.stdout)
    good_path = str(files.pop("good"))
    assert {run: result["exit"] for run, result in ended.items() if run.split()[0] == good_path} == {
        good_path: 0, f"{good_path} --json": 0, f"{good_path} --render {good_path}.svg": 0,
        f"{good_path} --animate {good_path}.html": 0}  # the cap leaves room for a real replay
    names = {str(path): name for name, path in files.items()}
    wrong, errors = {}, set()
    for run, result in ended.items():
        path = run.split()[0]
        if path == good_path:
            continue
        said = result["stderr"] + result["stdout"] if "--json" in run else result["stderr"]
        error = result["exit"] == 2 and path in said.replace("\n", "")
        errors |= {run} if error else set()
        # a field changed to a value of its own type is still a recording: it replays, it only must not crash
        fits = result["exit"] in (0, 1) and names[path] not in refused
        if result["raised"] is not None or "Traceback" in said or not (error or fits):
            wrong[run] = result
    assert not wrong, json.dumps(wrong, indent=1)[:6000]
    assert len(ended) == 4 * (len(files) + 1)
    misfits = ["step-path-int", "step-times-str", "step-outcomes-nested", "end-outcome-null", "end-stop_message-int",
               "end-openings-nested", "initial_world-pose-nan", "final_world-objects-attic"]
    assert all(f"{files[name]} --render {files[name]}.svg" in errors for name in misfits)


def test_a_cut_off_recording_says_where_it_ends_and_shows_its_steps(good, tmp_path):
    record = tmp_path / "cut.mcap"
    record.write_bytes(good[: len(good) * 2 // 3])
    result = CliRunner().invoke(main, ["replay", str(record), "--json"])
    assert result.exit_code == 2
    data = json.loads(result.stdout)
    assert "cut off at byte" in data["cut_off"] and data["trace"]["steps"]
    assert [s["step"] for s in data["trace"]["steps"]] == list(range(len(data["trace"]["steps"])))


def test_a_bomb_is_refused_before_it_is_decompressed(tmp_path):
    record = tmp_path / "bomb.mcap"
    record.write_bytes(_bomb("zstd", BOMB_BYTES))
    result = CliRunner().invoke(main, ["replay", str(record)])
    assert result.exit_code == 2 and "beyond the limit" in result.stderr and "--max-input-mb" in result.stderr


@pytest.mark.parametrize("kind", ["fifo", "directory", "too-big"])
def test_replay_reads_only_regular_files_under_the_size_cap(good, tmp_path, monkeypatch, kind):
    record = tmp_path / "run.mcap"
    if kind == "fifo":
        os.mkfifo(record)  # nobody writes it: opening it for reading must not wait
    elif kind == "directory":
        record.mkdir()
    else:
        record.write_bytes(good)
        monkeypatch.setenv("SEMPLAN_MAX_INPUT_MB", str(len(good) / 2 / 2 ** 20))
    result = CliRunner().invoke(main, ["replay", str(record)])
    assert result.exit_code == 2 and str(record) in result.stderr
    assert {"fifo": "FIFO", "directory": "directory", "too-big": "larger than the limit"}[kind] in result.stderr
