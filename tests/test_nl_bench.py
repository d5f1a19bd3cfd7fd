"""bench/nl.py, the request corpus of issue 26: the corpus is sound and the effect checker can fail.

The harness judges `semplan task` by what the simulated robot does, so a
checker that passed everything would report any understanding as perfect:
these tests feed it runs that break each kind of effect.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
import nl  # noqa: E402

HOUSE = str(REPO / "maps" / "house.yaml")


@pytest.fixture(scope="module")
def beer_run() -> dict:
    """What `semplan simulate specs/beer.spec --json` prints: the beer fetched from the fridge to the bedroom."""
    done = subprocess.run([sys.executable, "-m", "semplan", "simulate", "specs/beer.spec", "--json"], cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def house() -> nl.World:
    return nl.World(HOUSE)


def request(**expect) -> nl.Request:
    return nl.Request("house", HOUSE, None, "bedroom", 0, "bring me a beer", expect)


def test_the_corpus_has_three_hundred_requests_on_four_maps_that_name_only_what_their_maps_have():
    requests = nl.load_corpus()
    maps = {r.map_name for r in requests}
    assert len(requests) >= 300 and {"house", "flat", "office", "apartment"} <= maps
    nl.check_names(requests, nl.worlds_of(requests))
    questions = [r for r in requests if "question" in r.expect]
    impossible = [r for r in requests if r.expect.get("unrealizable")]
    conditions = [r for r in requests if "trigger" in r.expect]
    assert len(questions) >= 30 and len(impossible) >= 20 and len(conditions) >= 15
    assert len({r.say.lower() for r in requests}) > 0.8 * len(requests)
    fresh = nl.load_corpus(REPO / "bench" / "nl-fresh")
    nl.check_names(fresh, nl.worlds_of(fresh))
    assert {r.map_name for r in fresh} == maps
    assert not {(r.map_name, r.say) for r in fresh} & {(r.map_name, r.say) for r in requests}


def test_a_corpus_entry_with_a_name_its_map_lacks_is_refused(house):
    bad = request(visits=["garden"], brought={"milk": "bedroom"}, trigger={"sensor": "x", "open": ["front_door"]})
    assert house.unknown_names(bad.expect) == ["garden", "milk", "front_door"]
    with pytest.raises(nl.CorpusError, match="not on the map: garden"):
        nl.check_names([bad], {HOUSE: house})
    elsewhere = nl.Request("house", HOUSE, None, "kitchen", 0, "bring me a beer", {"brought": {"beer": "kitchen"}})
    with pytest.raises(nl.CorpusError, match="'me' is kitchen, but the robot starts in bedroom"):
        nl.check_names([elsewhere], {HOUSE: house})


def test_a_corpus_entry_with_an_unknown_key_is_refused(tmp_path):
    (tmp_path / "x.yaml").write_text('map: maps/house.yaml\nme: bedroom\nrequests:\n  - {say: "go", ends: kitchen}\n')
    with pytest.raises(nl.CorpusError, match="unknown keys"):
        nl.load_corpus(tmp_path)


def test_the_beer_run_has_the_effects_of_bring_me_a_beer(beer_run, house):
    expect = {"brought": {"beer": "bedroom"}, "did": ["grab beer", "open (fridge_door|bedroom_door)"],
              "visits": ["kitchen", "fridge"], "avoids": ["living_room", "bathroom", "hallway"],
              "sequence": ["bedroom", "fridge", "bedroom"], "ends_in": "bedroom", "holds": ["beer"],
              "open": ["fridge_door"], "never_did": ["clean .*"]}
    assert nl.effect_failures(expect, beer_run, house) == []


@pytest.mark.parametrize("expect, failure", [
    ({"brought": {"beer": "living_room"}}, "beer is held in bedroom, not brought to living_room"),
    ({"brought": {"cup": "bedroom"}}, "cup is in kitchen, not brought to bedroom"),
    ({"placed": {"beer": "fridge_door"}}, "beer is in robot, not fridge_door"),
    ({"holds": ["book"]}, "the robot does not hold book"),
    ({"visits": ["hallway"]}, "never entered hallway"),
    ({"avoids": ["kitchen"]}, "entered kitchen"),
    ({"sequence": ["fridge", "hallway"]}, "did not enter fridge then hallway in this order"),
    ({"sequence": ["bedroom", "fridge", "bedroom", "fridge"]}, "in this order"),
    ({"ends_in": "kitchen"}, "ended in bedroom, not kitchen"),
    ({"did": ["grab cup"]}, "no action 'grab cup' was carried out"),
    ({"did": ["grab"]}, "no action 'grab' was carried out"),  # matched in full, not in part
    ({"never_did": ["open fridge_door"]}, "an action 'open fridge_door' was tried"),
    ({"open": ["bathroom_door", "fridge_door"], "shut": ["fridge_door"]}, "fridge_door is not closed at the end"),
])
def test_the_effect_checker_fails_a_run_that_does_not_do_what_was_asked(beer_run, house, expect, failure):
    assert any(failure in f for f in nl.effect_failures(expect, beer_run, house)), nl.effect_failures(expect, beer_run, house)


def test_entering_an_area_is_entering_its_room(beer_run, house):
    through_the_area_only = copy.deepcopy(beer_run)
    for step in through_the_area_only["trace"]["steps"]:
        step["regions_crossed"] = [r for r in step["regions_crossed"] if r != "kitchen"]
        step["actual_region"] = "fridge" if step["actual_region"] == "kitchen" else step["actual_region"]
    assert "kitchen" not in nl.entered(through_the_area_only["trace"])
    assert nl.effect_failures({"avoids": ["kitchen"]}, through_the_area_only, house) == ["entered kitchen"]
    assert nl.effect_failures({"visits": ["kitchen"]}, through_the_area_only, house) == []


def test_a_run_that_is_not_done_fails_unless_the_entry_does_not_care(beer_run, house):
    stuck = copy.deepcopy(beer_run)
    stuck["ok"], stuck["trace"]["outcome"]["task"] = False, "not-done"
    assert nl.effect_failures({"visits": ["fridge"]}, stuck, house)[0].startswith("the task is not done")
    assert nl.effect_failures({"visits": ["fridge"], "done": None}, stuck, house) == []
    assert nl.effect_failures({"visits": ["fridge"]}, {"ok": True}, house) == ["the simulation has no trace"]


def answer(simulation=None, question=None, understood=True, explanation=None) -> dict:
    return {"request": "r", "understood": understood, "question": question, "spec": None, "rules": [], "check": None,
            "simulation": simulation, "explanation": explanation}


def test_a_task_run_where_a_question_or_a_refusal_was_due_is_a_silent_wrong(beer_run, house):
    for expect in ({"question": "milk"}, {"unrealizable": True}):
        verdict = nl.judge(request(**expect), 0, answer(beer_run), "", house)
        assert (verdict.outcome, verdict.correct, verdict.silent) == ("ran", False, True)


def test_a_wrong_task_that_says_done_is_silent_and_one_that_says_not_done_is_not(beer_run, house):
    verdict = nl.judge(request(brought={"beer": "living_room"}), 0, answer(beer_run), "", house)
    assert (verdict.correct, verdict.silent) == (False, True)
    stuck = copy.deepcopy(beer_run)
    stuck["ok"] = False
    verdict = nl.judge(request(brought={"beer": "living_room"}), 1, answer(stuck), "", house)
    assert (verdict.correct, verdict.silent) == (False, False)
    assert nl.judge(request(brought={"beer": "bedroom"}), 0, answer(beer_run), "", house).correct


def test_questions_are_right_only_about_what_the_entry_names(house):
    question = {"text": "Which door do you mean?", "about": "door", "choices": ["bedroom_door", "bathroom_door"]}
    assert nl.judge(request(question="door", choices=["bathroom_door"]), 1, answer(question=question), "", house).correct
    for expect in ({"question": "window"}, {"question": "door", "choices": ["front_door"]}, {"ends_in": "kitchen"}):
        verdict = nl.judge(request(**expect), 1, answer(question=question), "", house)
        assert (verdict.outcome, verdict.correct, verdict.silent) == ("asked", False, False), expect
    assert nl.judge(request(ends_in="kitchen", accept_question="any"), 1, answer(question=question), "", house).correct


def test_refusals_are_right_only_for_impossible_requests_and_with_an_explanation(house):
    explained = answer(explanation="I cannot bring the book and stay out of the living room: ...")
    assert nl.judge(request(unrealizable=True), 1, explained, "", house).correct
    assert not nl.judge(request(unrealizable=True), 1, answer(), "", house).correct
    assert not nl.judge(request(ends_in="kitchen"), 1, explained, "", house).correct
    assert nl.judge(request(ends_in="kitchen"), 1, answer(understood=False), "", house).outcome == "not-understood"
    error = nl.judge(request(ends_in="kitchen"), 2, {"ok": False, "diagnostics": [{"message": "no such map"}]}, "", house)
    assert (error.outcome, error.correct, error.why) == ("error", False, ["exit 2: no such map"])


def test_a_condition_is_set_on_the_sensor_of_the_spec_that_names_it(beer_run, house):
    scenario, sensor = nl.trigger_scenario(str(REPO / "specs" / "patrol-busy.spec"), {"sensor": "busy|occupied"})
    assert sensor == "bathroom_occupied" and "bathroom_occupied: true" in scenario
    scenario, sensor = nl.trigger_scenario(str(REPO / "specs" / "patrol.spec"), {"sensor": "person_in_kitchen", "at": 2})
    assert "move_person: kitchen" in scenario and "at_step: 2" in scenario
    scenario, why = nl.trigger_scenario(str(REPO / "specs" / "beer.spec"), {"sensor": "bell"})
    assert scenario is None and "no sensor for the condition" in why and "has_beer" in why
    entry = request(avoids=["hallway"], trigger={"sensor": "bell", "visits": ["hallway"]})
    verdict = nl.judge(entry, 0, answer(beer_run), "", house, trigger_problem=why)
    assert (verdict.correct, verdict.silent) == (False, True) and why in verdict.why
    verdict = nl.judge(entry, 0, answer(beer_run), "", house, triggered=beer_run)
    assert verdict.why == ["with the condition: never entered hallway"]


def test_the_apartment_map_is_realizable_and_runs_a_fetch(tmp_path):
    rules = REPO / "specs" / "apartment-rules.spec"
    spec = tmp_path / "milk.spec"
    spec.write_text(f'include "{rules}"\n' + """
sensor has_milk
action grab milk, drop milk
memory milk_delivered
initially not has_milk and not milk_delivered
after the robot grabs milk, has_milk
after the robot drops milk, not has_milk
assume if has_milk and not drop milk then next has_milk
assume if not has_milk and not grab milk then next not has_milk
never grab milk unless next to milk and fridge is open
never drop milk unless has_milk and in study
always (next milk_delivered iff (milk_delivered or drop milk))
always avoid balcony
infinitely often milk_delivered
""")
    done = subprocess.run([sys.executable, "-m", "semplan", "simulate", str(spec), "--json"], cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    world = nl.World(str(REPO / "maps" / "apartment.yaml"))
    assert nl.effect_failures({"brought": {"milk": "study"}, "did": ["open fridge", "open study_door"], "avoids": ["balcony"]},
                              json.loads(done.stdout), world) == []


def corpus_entry(map_name: str, say: str) -> nl.Request:
    (found,) = [r for r in nl.load_corpus(maps=[map_name]) if r.say == say]
    return found


def test_the_harness_judges_a_sample_of_the_corpus_through_semplan_task(tmp_path):
    sample = [
        corpus_entry("house", "Bring me a beer from the fridge"),                  # a run, checked by its effects
        corpus_entry("house", "go to the garage"),                                 # a question
        corpus_entry("house", "go to the kitchen and stay out of the kitchen"),    # a refusal
        corpus_entry("house", "when the door bell rings, go to the hallway"),      # a condition, run twice
    ]
    verdicts = [nl.evaluate(r, tmp_path, 300, nl.worlds_of(sample)) for r in sample]
    assert [(v.outcome, v.correct, v.why) for v in verdicts] == [
        ("ran", True, []), ("asked", True, []), ("refused", True, []), ("ran", True, [])]
    assert any(p.suffix == ".yaml" for p in tmp_path.iterdir())  # the condition's scenario was written and run


def test_the_script_prints_its_shares_as_json(tmp_path):
    (tmp_path / "tiny.yaml").write_text(
        "map: maps/flat.yaml\nme: corridor\nrequests:\n"
        '  - {say: "go to the kitchen", ends_in: kitchen}\n'
        '  - {say: "go to the kitchen", ends_in: hallway}\n')
    done = subprocess.run([sys.executable, str(REPO / "bench" / "nl.py"), "--corpus", str(tmp_path), "--json", "--jobs", "1"],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    report = json.loads(done.stdout)
    assert done.returncode == 1  # half right misses the target
    assert report["total"]["requests"] == 2 and report["total"]["correct"] == 1 and report["total"]["silent_wrong"] == 1
    assert report["maps"]["flat"]["correct_share"] == 0.5
    assert report["verdicts"][1]["why"] == ["ended in kitchen, not hallway"]
