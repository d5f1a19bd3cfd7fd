"""The terminal trace table of simulate and replay: laid out for the width it is printed at, never a name split."""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from rich.console import Console

from semplan.cli import main
from semplan.execution import parse_scenario, simulate
from semplan.render.animate import render_animation_html
from semplan.render.table import run_title, trace_table
from semplan.spec import compile_file
from semplan.world.loader import load_floorplan
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start

ROOT = Path(__file__).resolve().parents[1]
#: the README's beer run and the office run: (spec, scenario)
RUNS = {
    "beer": ("specs/beer.spec", "scenarios/beer-door-closed.yaml"),
    "office": ("specs/office-delivery.spec", "scenarios/office-door-closed.yaml"),
}
RULE = "\u2500"
#: the person shuts the bedroom door just after the robot set off through it
SHUT = "events:\n  - when: {at_time: 6.0}\n    close: bedroom_door\n"


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """Each run simulated once as the README runs it (recorded); the tables are printed by replaying it."""
    folder, runner, recorded = tmp_path_factory.mktemp("runs"), CliRunner(), {}
    for name, (spec, scenario) in RUNS.items():
        recorded[name] = folder / f"{name}.mcap"
        done = runner.invoke(main, ["simulate", str(ROOT / spec), "--scenario", str(ROOT / scenario),
                                    "--record", str(recorded[name])])
        assert done.exit_code == 0, done.output
    return recorded


def printed(command: list[str], width: int) -> list[str]:
    """What ``command`` prints on a terminal ``width`` columns wide (the CLI's console fixes its width when it is
    made, from COLUMNS as it was then: the commands get a console of this width instead)."""
    with pytest.MonkeyPatch.context() as patch:
        for module in ("simulate", "robot"):
            patch.setattr(f"semplan.cli.commands.{module}.console", Console(width=width, highlight=False, emoji=False))
        done = CliRunner().invoke(main, command)
    assert done.exit_code == 0, done.output
    return done.output.splitlines()


def names_of(spec_path: str) -> set[str]:
    """Every name a run's table can show: regions, doors, containers, objects, the spec's variables and targets."""
    spec = compile_file(str(ROOT / spec_path))
    plan = load_floorplan(spec.metadata["map"])
    names = set(plan.region_names) | {d.name for d in plan.doors} | {c.name for c in plan.containers}
    names |= {o.name for o in plan.objects} | {v.name for v in spec.variables}
    return names | {part for v in spec.variables if v.target for part in v.target.split(" in ")}


def whole(name: str, lines: list[str]) -> int:
    """How often ``name`` stands whole in ``lines`` (not as part of a longer name)."""
    return sum(len(re.findall(rf"(?<![\w]){re.escape(name)}(?![\w])", line)) for line in lines)


@pytest.mark.parametrize("run", sorted(RUNS))
def test_the_table_fits_the_width_and_never_splits_a_name(recordings, run):
    names = names_of(RUNS[run][0])
    unbroken = printed(["replay", str(recordings[run])], 1000)  # one line per paragraph: what each name count is
    assert any(line.lstrip().startswith("0 ") for line in unbroken)
    for width in (60, 80, 120):
        lines = printed(["replay", str(recordings[run])], width)
        assert max(len(line) for line in lines) <= width, width
        for name in names:
            assert whole(name, lines) == whole(name, unbroken), (width, name)
        for line in lines:
            assert not line.strip() or set(line.strip()) == {RULE} or re.search(r"\w", line), (width, line)


def test_the_readme_run_keeps_what_happened_beside_the_step_at_80_columns(recordings):
    """At 80 columns each step of the beer run is one line, but the one with the person's event (two)."""
    lines = printed(["replay", str(recordings["beer"])], 80)
    head = next(i for i, line in enumerate(lines) if line.startswith("step"))
    assert lines[head].split()[-2:] == ["what", "happened"] and set(lines[head + 1]) == {RULE}
    body = lines[head + 2: lines.index("", head)]
    assert len(body) == 11 + 2 and body[3].split()[-3:] == ["go", "to", "kitchen"]
    assert body[4].lstrip().startswith("! the person closes bedroom_door")


def test_simulate_prints_the_table_replay_prints(recordings):
    spec, scenario = RUNS["beer"]
    simulated = printed(["simulate", str(ROOT / spec), "--scenario", str(ROOT / scenario)], 60)
    assert simulated == printed(["replay", str(recordings["beer"])], 60)


def render(table, width: int) -> list[str]:
    console = Console(width=width, record=True, file=io.StringIO(), color_system=None)
    console.print(table)
    return console.export_text().splitlines()


@pytest.fixture(scope="module")
def blocked_trace(house, roadmap):
    """The bedroom door shut in front of the robot: its move to the kitchen fails half-way."""
    scenario = parse_scenario(SHUT, "shut.yaml")
    return simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)


def test_a_narrow_console_puts_what_happened_and_then_the_sensors_under_each_step(blocked_trace):
    columns = {width: render(trace_table(blocked_trace), width) for width in (36, 60, 120)}
    for width, lines in columns.items():
        assert max(len(line) for line in lines) <= width
        assert whole("bedroom_door_open", lines) == whole("bedroom_door_open", columns[120])
    assert any(line.startswith("step") and line.rstrip().endswith("what happened") for line in columns[120])
    assert any(line.strip() == "what happened" for line in columns[60])
    assert sum(line.strip().startswith("sensors:") for line in columns[36]) == len(blocked_trace.steps)


def test_a_failed_move_says_which_actions_were_not_tried(house, roadmap):
    """The actions the controller chose with a move that failed are never begun; the table says so."""
    def open_on_the_way(values, inputs):
        move = beer_rule(values, inputs)
        leaving = move["location"] == "kitchen" and values["location"] == "bedroom"
        return {**move, "open_fridge_door": True} if leaving else move
    trace = simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), open_on_the_way), house, roadmap,
                     parse_scenario(SHUT, "shut.yaml"))
    failed = next(s for s in trace.steps if not all(o.success for o in s.outcomes))
    assert "open fridge_door" in failed.actions
    assert "; not tried: open fridge_door" in "\n".join(render(trace_table(trace), 200))


def test_a_run_without_a_scenario_is_titled_so(house, roadmap):
    trace = simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, None)
    assert run_title(trace) == "hand-written beer \u2014 no scenario"
    assert render(trace_table(trace), 80)[0].startswith("hand-written beer \u2014 no scenario (seed 0")
    page = render_animation_html(house, trace)
    assert "<title>hand-written beer \u2014 no scenario</title>" in page and "<h2>hand-written beer \u2014 no scenario</h2>" in page
