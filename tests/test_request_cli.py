"""`semplan task`: the done-when of issue 26 through click and as a process, the --json contract, exit codes, files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

REPO = Path(__file__).resolve().parents[1]
HOUSE, RULES = "maps/house.yaml", "specs/house-rules.spec"
KEYS = ["request", "understood", "question", "spec", "rules", "check", "simulation", "explanation"]


@pytest.fixture(autouse=True)
def in_repo(monkeypatch, tmp_path):
    monkeypatch.chdir(REPO)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))  # no knowledge file of the tester's


def invoke(*args: str):
    return CliRunner().invoke(main, ["task", *args], catch_exceptions=False)


def task_json(*args: str) -> tuple[int, dict]:
    result = invoke(*args, "--json")
    return result.exit_code, json.loads(result.output)


def test_the_beer_request_is_simulated_to_task_done():
    result = invoke("bring me a beer from the fridge", "--map", HOUSE, "--rules", RULES, "--simulate")
    assert result.exit_code == 0, result.output
    assert "never grab beer unless next to beer and fridge_door is open" in result.output
    assert "grab beer" in result.output
    assert result.output.rstrip().splitlines()[-1].startswith("task done")


def test_the_beer_request_as_a_process():
    done = subprocess.run([sys.executable, "-m", "semplan", "task", "bring me a beer from the fridge", "--map", HOUSE,
                           "--rules", RULES, "--simulate"], cwd=REPO, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "COLUMNS": "100"})
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr + done.stdout
    assert done.stdout.rstrip().splitlines()[-1].startswith("task done")


def test_json_has_the_contract_keys_and_simulate_s_document():
    code, document = task_json("bring me a beer from the fridge", "--map", HOUSE, "--rules", RULES, "--simulate")
    assert code == 0 and list(document) == KEYS
    assert document["understood"] and document["question"] is None and document["explanation"] is None
    assert document["check"]["realizable"] and "explanation" in document["check"]
    assert set(document["simulation"]) == {"ok", "vacuity", "trace"}
    assert document["simulation"]["trace"]["outcome"]["task"] == "done"
    assert any("has_beer and in bedroom" in rule for rule in document["rules"])
    assert 'include "specs/house-rules.spec"' in document["spec"]


def test_the_printed_spec_is_one_semplan_checks_as_it_is(tmp_path):
    code, document = task_json("take the cup to the living room", "--map", HOUSE, "--rules", RULES)
    spec = tmp_path / "cup.spec"
    spec.write_text(document["spec"].replace('"maps/', f'"{REPO}/maps/').replace('"specs/', f'"{REPO}/specs/'))
    checked = CliRunner().invoke(main, ["check", "realizability", str(spec), "--json"])
    assert code == 0 and checked.exit_code == 0 and json.loads(checked.output)["realizable"]


def test_a_question_is_structured_and_exits_1():
    code, document = task_json("open the door", "--map", HOUSE, "--rules", RULES)
    assert code == 1 and list(document) == KEYS
    assert document["understood"] is False and document["spec"] is None and document["check"] is None
    assert document["question"]["about"] == "door"
    assert set(document["question"]["choices"]) == {"bedroom_door", "bathroom_door"}


def test_an_unrealizable_request_is_explained_in_its_own_words():
    code, document = task_json("bring me the book and stay out of the living room", "--map", HOUSE, "--rules", RULES,
                               "--simulate")
    assert code == 1 and document["simulation"] is None and not document["check"]["realizable"]
    assert document["explanation"] == ("I cannot bring you the book and stay out of the living room: "
                                       "the book is in the living room")


def test_a_way_through_a_forbidden_room_is_the_reason():
    code, document = task_json("go to the fridge and never go into the kitchen", "--map", HOUSE, "--rules", RULES)
    assert code == 1
    assert "the fridge is in the kitchen" in document["explanation"]
    code, document = task_json("go to the hallway and stay out of the kitchen and the living room", "--map", HOUSE,
                               "--rules", RULES)
    assert code == 1 and "passes through the" in document["explanation"]


@pytest.mark.parametrize("said, map_name, rules", [
    ("patrol the kitchen and the hallway", "house", RULES),
    ("when the door bell rings, go to the hallway", "house", RULES),
    ("vacuum the living room, then close the bedroom door", "house", RULES),
    ("stay out of the bathroom if it is busy and check the fridge", "house", RULES),
    ("put the cup in the fridge", "house", RULES),
    ("bring me the milk", "house", RULES),
    ("stay out of the kitchen and patrol the living room and the hallway", "flat", None),
    ("bring the parcel to the reception", "office", None),
])
def test_request_forms_simulate_to_task_done(said, map_name, rules):
    args = [said, "--map", f"maps/{map_name}.yaml", "--simulate"] + (["--rules", rules] if rules else [])
    code, document = task_json(*args)
    assert code == 0, document
    assert document["simulation"]["trace"]["outcome"]["task"] == "done"


@pytest.mark.parametrize("args, words", [
    (["", "--map", HOUSE], "the request is empty"),
    (["   ", "--map", HOUSE], "the request is empty"),
    (["go to the kitchen", "--map", "maps/nowhere.yaml"], "no such file"),
    (["go to the kitchen", "--map", HOUSE, "--simulate", "--run", "robots/house-zenoh.yaml"], "choose one"),
    (["go to the kitchen", "--map", HOUSE, "--run", "robots/house-zenoh.yaml"], "--run needs -o"),
    (["go to the kitchen", "--map", HOUSE, "--rules", "specs/nowhere.spec"], "no such file"),
])
def test_bad_input_exits_2_with_a_message(args, words):
    result = CliRunner().invoke(main, ["task", *args])
    assert result.exit_code == 2 and words in result.output
    assert "Traceback" not in result.output


def test_json_errors_are_json():
    result = CliRunner().invoke(main, ["task", "", "--map", HOUSE, "--json"])
    assert result.exit_code == 2 and json.loads(result.output)["ok"] is False


def test_the_spec_is_written_and_never_over_a_users_file(tmp_path):
    target = tmp_path / "beer.spec"
    result = invoke("bring me a beer", "--map", HOUSE, "--rules", RULES, "-o", str(target))
    assert result.exit_code == 0 and target.is_file()
    written = target.read_text()
    assert f'map "{os.path.relpath(REPO / HOUSE, tmp_path)}"' in written
    assert CliRunner().invoke(main, ["check", "realizability", str(target)]).exit_code == 0
    target.write_text("# mine\n")
    again = CliRunner().invoke(main, ["task", "go to the kitchen", "--map", HOUSE, "-o", str(target)])
    assert again.exit_code == 2 and "refusing to overwrite" in again.output and target.read_text() == "# mine\n"
    forced = invoke("go to the kitchen", "--map", HOUSE, "-o", str(target), "--force")
    assert forced.exit_code == 0 and "done_go_to_kitchen" in target.read_text()


def test_a_question_writes_nothing(tmp_path):
    target = tmp_path / "t.spec"
    result = invoke("open the door", "--map", HOUSE, "-o", str(target))
    assert result.exit_code == 1 and not target.exists()


def test_run_hands_the_written_task_to_a_robot(tmp_path):
    import toyrobot

    toyrobot.OPENED.clear()
    toyrobot.OPENED.add("bathroom_door")
    toyrobot.STOPS.clear()
    toyrobot.POSE[0] = toyrobot.START
    toyrobot.FAILING_DRIVES[0] = 0
    robot = tmp_path / "toy.yaml"
    robot.write_text(f"""format: 1
name: toy
map: {REPO / HOUSE}
pose: toyrobot:pose
stop: toyrobot:stop
sensors:
  bedroom_door_open: toyrobot:read
  bathroom_door_open: toyrobot:read
actions:
  move: toyrobot:drive
  open: toyrobot:open_door
""")
    spec = tmp_path / "door.spec"
    result = invoke("open the bedroom door", "--map", HOUSE, "--rules", RULES, "-o", str(spec), "--run", str(robot))
    assert spec.is_file()
    assert "the request became these rules" in result.output and "task done" in result.output, result.output
    assert result.exit_code == 0


def test_the_spec_alone_on_standard_output():
    done = subprocess.run([sys.executable, "-m", "semplan", "task", "bring me a beer", "--map", HOUSE, "--rules", RULES,
                           "-o", "-"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("# A task written by `semplan task`") and "check: realizable" not in done.stdout
    assert "check: realizable" in done.stderr


def test_a_bad_knowledge_file_and_a_huge_request_are_input_errors(tmp_path):
    bad = tmp_path / "k.yaml"
    bad.write_text("objects:\n  beer: fridge\n")
    result = CliRunner().invoke(main, ["task", "bring me a beer", "--map", HOUSE, "--knowledge", str(bad)])
    assert result.exit_code == 2 and f"{bad}:2" in result.output
    result = CliRunner().invoke(main, ["task", "go to the kitchen " * 200, "--map", HOUSE])
    assert result.exit_code == 2 and "at most 2,000" in result.output


def test_a_long_sequence_gets_the_steps_it_needs():
    said = ", then ".join(["go to the kitchen", "go to the bedroom"] * 12)
    code, document = task_json(said, "--map", HOUSE, "--rules", RULES, "--simulate")
    assert code == 0 and document["simulation"]["trace"]["outcome"]["task"] == "done"
    code, document = task_json(said, "--map", HOUSE, "--rules", RULES, "--simulate", "--steps", "20")
    assert code == 1 and document["simulation"]["trace"]["outcome"]["task"] == "not-done"


@pytest.mark.parametrize("said, map_name, words", [
    ("go to the living room and stay out of the corridor and the kitchen", "flat", "I am in the corridor now"),
    ("go to the server room and never go into corridor 4", "office",
     "every way from the reception to the server room passes through corridor 4"),
    ("clean the kitchen and stay out of the kitchen", "flat", "that means going into the kitchen"),
])
def test_reasons_an_unrealizable_request_is_told(said, map_name, words):
    code, document = task_json(said, "--map", f"maps/{map_name}.yaml")
    assert code == 1 and document["explanation"].endswith(words)


def test_the_printed_spec_is_neither_wrapped_nor_padded_so_it_can_be_copied_as_it_is():
    """A narrow terminal must not break a rule over two lines: the printed spec is the file ``-o`` writes."""
    request = ["task", "bring me a beer from the fridge", "--map", HOUSE, "--rules", RULES]
    env = dict(os.environ, COLUMNS="40")
    printed = subprocess.run([sys.executable, "-m", "semplan", *request], capture_output=True, text=True, env=env,
                             cwd=REPO).stdout
    written = subprocess.run([sys.executable, "-m", "semplan", *request, "-o", "-"], capture_output=True, text=True,
                             env=env, cwd=REPO).stdout
    assert written.strip() and written in printed


@pytest.mark.parametrize("said, doors", [
    ("close all doors", ["bedroom_door", "bathroom_door"]),
    ("close the bedroom door", ["bedroom_door"]),
    ("close the bedroom door, then go to the kitchen", []),  # a later step may go back through it
])
def test_closed_doors_are_closed_at_the_end_of_the_run(said, doors):
    """Issue 26: "task done" while the bedroom door was left open, counted closed before the robot opened it."""
    code, document = task_json(said, "--map", HOUSE, "--rules", RULES, "--simulate")
    trace = document["simulation"]["trace"]
    assert code == 0 and trace["outcome"]["task"] == "done"
    assert all(trace["final_world"]["open"][door] is False for door in doors)


def test_opened_doors_are_open_at_the_end_of_the_run():
    code, document = task_json("open all doors", "--map", HOUSE, "--rules", RULES, "--simulate")
    trace = document["simulation"]["trace"]
    assert code == 0 and trace["outcome"]["task"] == "done"
    assert trace["final_world"]["open"]["bedroom_door"] is True and trace["final_world"]["open"]["bathroom_door"] is True
