"""`semplan simulate` from the outside: exit codes, JSON, pictures, controller files, clean errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
SAMPLES = ["--samples", "600"]


def simulate(*args: str):
    return CliRunner().invoke(main, ["simulate", *args, *SAMPLES])


def test_json_trace_and_pictures(tmp_path):
    svg, html = tmp_path / "run.svg", tmp_path / "run.html"
    result = simulate(BEER, "--scenario", str(ROOT / "scenarios" / "beer-door-closed.yaml"), "--json",
                      "--render", str(svg), "--animate", str(html), "--roadmap")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["ok"] is True and data["trace"]["format"] == "semplan-trace"
    assert data["trace"]["final_world"]["region"] == "bedroom"
    assert svg.read_text().startswith("<svg") and 'id="roadmap"' in svg.read_text()
    assert 'id="scrubber"' in html.read_text()


def test_png_picture(tmp_path):
    pytest.importorskip("cairosvg", reason="PNG output is optional and needs cairosvg")
    png = tmp_path / "run.png"
    assert simulate(BEER, "--render", str(png)).exit_code == 0
    assert png.read_bytes().startswith(b"\x89PNG")


def test_table_output():
    result = simulate(BEER)
    assert result.exit_code == 0, result.output
    assert "bedroom_door" in result.output and "settled: " in result.output
    assert "task done: every goal was reached" in result.output
    assert "beer.spec:" in result.output and "never reached" not in result.output


def test_a_run_cut_short_before_the_goals_exits_1():
    result = simulate(BEER, "--steps", "4")
    assert result.exit_code == 1, result.output
    assert "max-steps: stopped after 4 steps" in result.output
    assert "never reached" in result.output and "task not-done" in result.output


def test_controller_file(tmp_path):
    from semplan.spec import compile_file
    from semplan.synthesis.explicit import extract_explicit
    from semplan.synthesis.solver import synthesize

    controller = extract_explicit(synthesize(compile_file(BEER), counterstrategy=False).strategy)
    path = tmp_path / "beer.controller.json"
    path.write_text(json.dumps(controller.to_json()))
    result = simulate(BEER, "--controller", str(path), "--json")
    assert result.exit_code == 0, result.output
    trace = json.loads(result.output)["trace"]
    assert trace["final_world"]["objects"]["beer"] == "robot"


def test_unrealizable_exits_1():
    result = simulate(str(ROOT / "specs" / "unrealizable.spec"))
    assert result.exit_code == 1 and "unrealizable" in result.output


@pytest.mark.parametrize("events, broken", [
    # the beer is taken from the robot: "assume if has_beer then next has_beer"
    ("  - when: {robot_leaves: fridge}\n    move_object: {beer: fridge_door}\n", "assume if has_beer then next has_beer"),
    # the fridge is open before anything happens: the spec's "initially ..." line
    ("  - when: {at_step: 0}\n    open: fridge_door\n", "initially "),
])
def test_broken_assumption_is_named_and_exits_1(tmp_path, events, broken):
    scenario = tmp_path / "meddling.yaml"
    scenario.write_text("events:\n" + events)
    result = simulate(BEER, "--scenario", str(scenario), "--json")
    trace = json.loads(result.output)["trace"]
    assert result.exit_code == 1 and trace["stop"] == "assumption-violated"
    number, line = next((i, t) for i, t in enumerate(Path(BEER).read_text().splitlines(), 1) if t.startswith(broken))
    assert trace["violated"] == [{"text": line, "origin": f"{BEER}:{number}:1"}]


def test_bad_scenario_exits_2_with_position(tmp_path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text("events:\n  - when: {after_passing: front_door}\n    close: bedroom_door\n")
    result = simulate(BEER, "--scenario", str(scenario))
    assert result.exit_code == 2
    assert f"{scenario}:2:27:" in result.output and "error: unknown door 'front_door'" in result.output
    assert "Traceback" not in result.output


def test_unreachable_goal_exits_2_before_the_run(tmp_path):
    (tmp_path / "closet.yaml").write_text(
        "name: closet\nrobot: {radius: 0.2, speed: 0.5, start: [4.0, 1.5]}\n"
        "regions:\n  study: {box: [0, 0, 6, 4]}\n  closet: {box: [0.5, 0.5, 2.5, 2.5]}\n"
        "walls:\n  - {name: outer, points: [[0, 0], [6, 0], [6, 4], [0, 4]], thickness: 0.1, closed: true}\n"
        "furniture:\n"  # shelves all round the closet: it is adjacent to the study but no robot gets in
        "  shelf_south: {box: [0.3, 0.3, 2.7, 0.6]}\n  shelf_north: {box: [0.3, 2.4, 2.7, 2.7]}\n"
        "  shelf_west: {box: [0.3, 0.3, 0.6, 2.7]}\n  shelf_east: {box: [2.4, 0.3, 2.7, 2.7]}\n"
    )
    spec = tmp_path / "closet.spec"
    spec.write_text('map "closet.yaml"\nthe robot starts in study\nvisit closet\n')
    result = simulate(str(spec), "--json")
    assert result.exit_code == 2
    diagnostic = json.loads(result.output)["diagnostics"][0]
    assert "goal region 'closet' cannot be reached" in diagnostic["message"]
    assert (diagnostic["span"]["line"], diagnostic["span"]["col"]) == (3, 1)


@pytest.mark.parametrize("args, message", [
    (["--render", "run.gif"], "must be a .svg or .png"),
    (["--scenario", "/nonexistent.yaml"], "cannot read scenario"),
    (["--controller", "/nonexistent.json"], "cannot read controller"),
])
def test_input_errors_exit_2(args, message):
    result = simulate(BEER, *args)
    assert result.exit_code == 2 and message in result.output


def test_bad_map_exits_2_with_position(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "maps" / "house.yaml").read_text().replace("speed: 0.5", "speed: fast"))
    result = simulate(BEER, "--map", str(bad))
    assert result.exit_code == 2 and "Traceback" not in result.output
    line = next(i for i, text in enumerate(bad.read_text().splitlines(), 1) if "speed: fast" in text)
    assert f"{bad}:{line}:" in result.output


def _controller_missing_a_move(tmp_path) -> Path:
    """The beer controller with one environment move of its initial state dropped: check controller rejects it."""
    from semplan.spec import compile_file
    from semplan.synthesis.explicit import extract_explicit
    from semplan.synthesis.solver import synthesize

    data = extract_explicit(synthesize(compile_file(BEER), counterstrategy=False).strategy).to_json()
    first = next(s for s in data["states"] if len(s["transitions"]) > 1)
    first["transitions"].pop()
    path = tmp_path / "broken.controller.json"
    path.write_text(json.dumps(data))
    return path


def test_a_controller_that_violates_the_spec_is_not_simulated(tmp_path):
    path = _controller_missing_a_move(tmp_path)
    assert CliRunner().invoke(main, ["check", "controller", BEER, str(path)]).exit_code == 1
    result = simulate(BEER, "--controller", str(path), "--json")
    assert result.exit_code == 2
    assert "violates the spec, so it is not simulated" in result.output and "Traceback" not in result.output


def test_no_verify_runs_the_controller_and_says_loudly_it_was_not_verified(tmp_path):
    path = _controller_missing_a_move(tmp_path)
    result = CliRunner().invoke(main, ["simulate", BEER, "--controller", str(path), "--no-verify", "--json", *SAMPLES])
    assert result.exit_code in (0, 1), result.output
    assert "NOT verified" in result.stderr and json.loads(result.stdout)["verified"] is False


def test_simulate_checks_vacuity_on_the_solver_it_synthesized_with(monkeypatch):
    from semplan.synthesis import solver as solver_module

    built = []
    original = solver_module.Solver.__init__

    def counting(self, *args, **kwargs):
        built.append(self)
        original(self, *args, **kwargs)

    monkeypatch.setattr(solver_module.Solver, "__init__", counting)
    result = simulate(BEER, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["vacuity"] == []
    assert len(built) == 1


def test_simulate_steps_are_bounded():
    """The trace keeps every step: more than MAX_SIMULATED_STEPS is a usage error before anything runs."""
    from semplan.runtime.policies import MAX_SIMULATED_STEPS

    result = simulate(BEER, "--steps", str(MAX_SIMULATED_STEPS + 1))
    assert result.exit_code == 2 and f"1<=x<={MAX_SIMULATED_STEPS}" in result.output
