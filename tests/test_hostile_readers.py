"""Every reader under hostile input (issue 21, items 8, 12 and 13): alias bombs, huge numbers, absurd rates and counts.

Work is bounded without a timer: the commands run in a subprocess under a CPU
limit (RLIMIT_CPU), and the YAML walk counts the nodes it visits.
"""

from __future__ import annotations

import json
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from semplan.errors import SemplanError
from semplan.synthesis.controller import ExplicitController
from semplan.world.yamlnodes import MAX_REPEATED_VALUES, YamlSource, _Shape

ROOT = Path(__file__).resolve().parents[1]
#: CPU seconds a bounded command may take here; the unbounded ones took minutes
CPU_SECONDS = 20


def _bomb(levels: int = 10, width: int = 9) -> str:
    """``levels`` lists of ``width`` aliases of the one before: width**levels values in a few hundred bytes."""
    lines = [f"a0: &a0 [{', '.join(['x'] * width)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def _limited():
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def semplan(*args, cwd=None):
    """A whole process under the CPU limit: a command that loops is killed (SIGXCPU) and fails the test."""
    code = "from semplan.cli import main; main()"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                          preexec_fn=_limited, cwd=cwd)


@pytest.fixture
def house(tmp_path):
    for folder in ("specs", "maps", "scenarios"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    return tmp_path


def _error_of(result, *words: str) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in result.stderr, result.stderr
    return result.stderr


# ---- item 8: YAML alias bombs


def test_the_yaml_walk_visits_each_node_once_however_the_aliases_nest():
    levels, width = 30, 9  # 9**30 values written out
    shape = _Shape(yaml.compose(_bomb(levels, width), Loader=yaml.SafeLoader))
    references = levels * width + 2 * levels  # the items of the lists, the keys and values of the mapping
    assert shape.visits == 1 + references


@pytest.mark.parametrize("command", [
    ("check", "map", "{bomb}"),
    ("simulate", "specs/beer.spec", "--scenario", "{bomb}"),
    ("campaign", "specs/beer.spec", "--faults", "{bomb}", "--runs", "2"),
    ("run", "specs/beer.spec", "--robot", "{bomb}"),
])
def test_an_alias_bomb_is_an_error_at_its_anchor_in_every_reader(house, command):
    bomb = house / "bomb.yaml"
    bomb.write_text(_bomb(), encoding="utf-8")
    assert bomb.stat().st_size < 600
    result = semplan(*(part.format(bomb=bomb) for part in command), cwd=house)
    _error_of(result, "aliases repeat values until the document holds 4,412,961,516 values", "bomb.yaml:9:")


def test_an_alias_bomb_in_a_map_the_language_server_reads_is_bounded(house):
    (house / "maps" / "house.yaml").write_text(_bomb(), encoding="utf-8")
    code = (
        "import sys; from semplan.lsp import analysis;"
        "table = analysis.symbol_table(open(sys.argv[1]).read(), sys.argv[1], analysis.FloorplanCache());"
        "print('regions' if table.lookup('kitchen') else 'no map')"
    )
    result = subprocess.run([sys.executable, "-c", code, str(house / "specs" / "beer.spec")], capture_output=True,
                            text=True, preexec_fn=_limited)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "no map"


def test_a_value_that_contains_itself_is_an_error():
    with pytest.raises(SemplanError, match="contains itself through an alias") as caught:
        YamlSource("loop.yaml", "a: &x [1, *x]\n").compose()
    assert caught.value.diagnostics[0].span.line == 1


def test_aliases_that_repeat_a_modest_part_of_a_file_are_read():
    """A polygon written once and used by two regions, and as many repeats as the cap allows."""
    repeats = MAX_REPEATED_VALUES // 13  # the polygon is 13 values: the list, 4 points, 8 numbers

    def uses(count: int) -> str:
        return "shape: &p [[0, 0], [1, 0], [1, 1], [0, 1]]\nuses: [" + ", ".join(["*p"] * count) + "]\n"

    assert YamlSource("ok.yaml", uses(repeats)).compose() is not None
    with pytest.raises(SemplanError, match="aliases repeat values"):
        YamlSource("too-many.yaml", uses(repeats + 1)).compose()


# ---- item 12: numbers over Python's 4,300 digits, integer domains listed whole

HUGE = "1" * 5000


def _replaced(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


@pytest.mark.parametrize("kind, command, content, where", [
    ("map", ("check", "map", "{file}"), None, "{file}:18:11: error: the robot radius is too large"),
    ("scenario", ("simulate", "specs/beer.spec", "--scenario", "{file}"),
     f"events:\n  - {{when: {{at_step: {HUGE}}}, close: bedroom_door}}\n", "{file}:2:22: error: at_step is too large"),
    ("faults", ("campaign", "specs/beer.spec", "--faults", "{file}", "--runs", "2"),
     f"horizon: {HUGE}\n", "{file}:1:10: error: horizon is too large"),
    ("robot", ("run", "specs/beer.spec", "--robot", "{file}"),
     f"format: 1\npose: math:hypot\ntimeouts: {{call: {HUGE}}}\n", "{file}:3:18: error: timeout call is too large"),
    ("robot options", ("run", "specs/beer.spec", "--robot", "{file}"),
     f"format: 1\npose: toy:pose\noptions: {{speed: [1, {HUGE}]}}\n", "{file}:3:18: error: this option holds a number"),
])
def test_a_number_of_5000_digits_is_an_error_at_it_in_every_yaml_reader(house, kind, command, content, where):
    file = house / "huge.yaml"
    if content is None:
        shutil.copy(house / "maps" / "house.yaml", file)
        _replaced(file, "radius: 0.2", f"radius: {HUGE}")
    else:
        file.write_text(content, encoding="utf-8")
    result = semplan(*(part.format(file=file) for part in command), cwd=house)
    assert where.format(file=file) in _error_of(result)


@pytest.mark.parametrize("suffix", [".json", ".ctrl"])
def test_a_number_of_5000_digits_in_a_controller_file_is_an_error_at_it(house, suffix):
    controller = house / f"c{suffix}"
    assert semplan("synth", "specs/beer.spec", "-o", controller, cwd=house).returncode == 0
    text = controller.read_text(encoding="utf-8")
    line = next(i for i, row in enumerate(text.splitlines(), 1) if '"version": ' in row)
    _replaced(controller, '"version": ', f'"version": {HUGE}, "was": ')
    result = semplan("check", "controller", "specs/beer.spec", controller, cwd=house)
    col = text.splitlines()[line - 1].index('"version": ') + len('"version": ') + 1
    assert f"{controller}:{line}:{col}: error: invalid JSON: a number of more than 4,300 digits" in _error_of(result)


def test_an_integer_domain_in_a_controller_file_is_bounded(tmp_path):
    """Read without a spec (nothing to compare with), the file's domain is all there is; it is checked too."""
    spec = tmp_path / "count.spec"
    spec.write_text("environment variable b: 0..3\nrobot variable c: 0..1\nalways c = 0\n", encoding="utf-8")
    controller = tmp_path / "c.json"
    assert semplan("synth", spec, "-o", controller).returncode == 0
    _replaced(controller, '"high": 3', '"high": 1000000000000')
    with pytest.raises(SemplanError, match="the domain 0..1000000000000 of 'b' is empty or has more than 65,536 values"):
        ExplicitController.from_json(json.loads(controller.read_text(encoding="utf-8")), source=str(controller))


@pytest.mark.parametrize("text, where, message", [
    (f"environment variable b: 0..{HUGE}\n", "1:28", "a number of 5,000 digits: at most 18 are read"),
    (f"environment variable b: 0..3\nassume always b != -{HUGE}\n", "2:20", "a number of 5,000 digits"),
    ("environment variable b: 0..1000000000000\n", "1:23",
     "the range 0..1000000000000 has 1,000,000,000,001 values; an integer variable takes at most 65,536"),
    ("robot variable b: -32768..32768\n", "1:17", "the range -32768..32768 has 65,537 values"),
])
def test_spec_numbers_and_integer_domains_are_bounded(tmp_path, text, where, message):
    spec = tmp_path / "count.spec"
    spec.write_text(text + "robot variable c: 0..1\nalways c = 0\n", encoding="utf-8")
    for command in (("check", "syntax"), ("check", "realizability"), ("fmt", "--check")):
        stderr = _error_of(semplan(*command, spec))
        assert f"{spec}:{where}: error: {message}" in stderr
        assert "hint: " + ("an integer variable takes whole numbers" if "digits" in message else "its values are listed") in stderr


def test_a_domain_of_65536_values_compiles(tmp_path):
    spec = tmp_path / "count.spec"
    spec.write_text("environment variable b: -32768..32767\nrobot variable c: 0..1\nalways c = 0\n", encoding="utf-8")
    assert semplan("check", "syntax", spec).returncode == 0


def test_a_slugsin_buffer_count_of_5000_digits_is_an_error(tmp_path):
    spec = tmp_path / "huge.slugsin"
    spec.write_text(f"[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n$ {HUGE} a ? 0\n", encoding="utf-8")
    assert f"{spec}:6:3: error: '$' is followed by a number larger" in _error_of(semplan("check", "realizability", spec))


# ---- item 13: fault rates and horizons, --runs and --chunk


@pytest.mark.parametrize("faults, where, events", [
    ("doors:\n  bedroom_door:\n    open: {per_second: 1e9}\n", "3:11", "300,000,000,000"),
    ("horizon: 1e12\ndoors:\n  bedroom_door:\n    close: {per_second: 0.01}\n    open: 0.5\n", "4:12",
     "10,000,000,000"),
    ("doors:\n  bedroom_door: {close: {per_second: 20}}\n  bathroom_door: {close: {per_second: 21}}\n", "3:26",
     "12,300"),
])
def test_fault_rates_that_would_draw_millions_of_events_are_an_error_at_the_rate(house, faults, where, events):
    file = house / "faults.yaml"
    file.write_text(faults, encoding="utf-8")
    result = semplan("campaign", "specs/beer.spec", "--faults", file, "--runs", "2", cwd=house)
    assert f"{file}:{where}: error: the changes given per_second draw about {events} events a run" in _error_of(result)


def test_fault_rates_up_to_the_cap_are_drawn(house):
    from semplan.campaign.faults import MAX_TIMED_CHANGES, parse_faults
    from semplan.campaign.generate import scenario_data
    from semplan.world.loader import load_floorplan

    rate = MAX_TIMED_CHANGES / 300
    model = parse_faults(f"doors:\n  bedroom_door: {{close: {{per_second: {rate}}}}}\n", "ok.yaml")
    events = scenario_data(model, load_floorplan(str(house / "maps" / "house.yaml")), seed=1, steps=2)["events"]
    assert 0.9 * MAX_TIMED_CHANGES < len(events) < 1.1 * MAX_TIMED_CHANGES


@pytest.mark.parametrize("options, message", [
    (("--runs", "1000000000"), "--runs 1000000000 is more than the 200,000 runs of one campaign"),
    (("--runs", "200000", "--chunk", "1"), "--runs 200000 in chunks of 1 is 200,000 chunks; at most 10,000: give --chunk 20"),
    (("--runs", "2", "--steps", "10000000"), "--steps 10000000 is more than the 10,000 controller steps a campaign's run"),
])
def test_runs_and_chunks_beyond_what_a_campaign_holds_are_refused_before_any_work(house, options, message):
    result = semplan("campaign", "specs/beer.spec", "--faults", "scenarios/faults-household.yaml", *options, cwd=house)
    assert message in _error_of(result)


def test_a_results_line_with_a_5000_digit_number_is_a_damaged_file_on_resume(tmp_path):
    from semplan.campaign.results import ResultStore
    from semplan.campaign.runner import plan_chunks

    campaign, chunks, path = {"runs": 4, "chunk": 2, "key": "k"}, plan_chunks(4, 2), tmp_path / "r.jsonl"
    with ResultStore(campaign, chunks, str(path)) as store:
        for chunk in chunks:
            store.add(chunk, [{"run": run, "chunk": chunk.id, "duration": 1.5} for run in chunk.runs])
    _replaced(path, '"duration": 1.5', f'"duration": {HUGE}')
    with pytest.raises(SemplanError, match=r"r\.jsonl:2: not a run record; the file is damaged"):
        ResultStore(campaign, chunks, str(path), resume=True)
