"""semplan.request without the command line: the grammar's forms, the map's words, the knowledge base, questions."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.request.grammar import FORMS, parse_request
from semplan.request.knowledge import load_knowledge, parse_knowledge
from semplan.request.plan import NeedsAnswer
from semplan.request.translate import TaskRequest, translate
from semplan.request.vocabulary import Vocabulary, singular
from semplan.world.loader import load_floorplan

REPO = Path(__file__).resolve().parents[1]
MAPS = {name: str(REPO / "maps" / f"{name}.yaml") for name in ("house", "flat", "office")}
RULES = str(REPO / "specs" / "house-rules.spec")


@pytest.fixture(autouse=True)
def no_users_knowledge(monkeypatch, tmp_path):
    """The user's own knowledge file (docs/tasks.md) is looked for in an empty folder, not in the tester's home."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture(scope="module")
def plans():
    return {name: load_floorplan(path) for name, path in MAPS.items()}


def task(plans, request: str, map_name: str = "house", rules: str | None = RULES, **options):
    return translate(TaskRequest(request, MAPS[map_name], rules if map_name == "house" else None, base=REPO, **options),
                     plans[map_name])


def question(plans, request: str, map_name: str = "house", **options):
    with pytest.raises(NeedsAnswer) as asked:
        task(plans, request, map_name, **options)
    return asked.value.question


@pytest.mark.parametrize("form", FORMS, ids=lambda f: f.example)
def test_every_form_parses_its_example(form):
    parsed = parse_request(form.example)
    assert not parsed.not_understood
    assert [step.kind for step in parsed.steps] == [form.kind]


@pytest.mark.parametrize("said, kinds", [
    ("Could you please bring me a beer from the fridge?", ["fetch_me"]),
    ("I'd like you to vacuum the living room, then close the bedroom door please", ["clean", "close"]),
    ("go to the kitchen and then come back", ["go", "go"]),
    ("take the cup to the living room. After that, go to the bedroom", ["take", "go"]),
    ("bring me the milk and stay out of the living room", ["fetch_me", "avoid"]),
    ("patrol the kitchen, the hallway and the bedroom", ["patrol"]),
    ("put away the cup", ["put_away"]),
    ("tidy up the living room", ["tidy"]),
    ("check the fridge", ["check"]),
    ("keep an eye on the lounge", ["patrol"]),
    ("never go into the bathroom", ["avoid"]),
    ("open the bedroom door", ["open"]),
])
def test_requests_split_into_steps(said, kinds):
    parsed = parse_request(said)
    assert [step.kind for step in parsed.steps] == kinds and not parsed.not_understood


def test_conditions_before_after_and_bare_are_found():
    assert parse_request("when the door bell rings, go to the hallway").steps[0].condition == "the door bell rings"
    assert parse_request("at night, close the bedroom door").steps[0].condition == "at night"
    steps = parse_request("stay out of the bathroom if it is busy and patrol the kitchen").steps
    assert [(s.kind, s.condition) for s in steps] == [("avoid", "it is busy"), ("patrol", None)]


def test_object_lists_and_the_person():
    step = parse_request("bring me the beer and the cup").steps[0]
    assert step.objects == ["the beer", "the cup"] and step.to_me
    assert parse_request("bring the cup to the lounge").steps[0].dest == "the lounge"


def test_plurals_and_synonyms_meet_the_map_words(plans):
    vocab = Vocabulary(plans["house"], load_knowledge(use_user_file=False))
    assert singular("shelves") == "shelf" and singular("boxes") == "box" and singular("glass") == "glass"
    assert {t.region for t in vocab.resolve("the refrigerator")} == {"fridge"}
    assert [t.name for t in vocab.resolve("the lounge")] == ["living_room"]
    assert [t.name for t in vocab.resolve("beers", ("object",))] == ["beer"]
    assert [t.name for t in vocab.resolve("a cold beer", ("object",))] == ["beer"]
    # a word of the map is never dropped: a kitchen cupboard is not the shoe cabinet in the hallway
    assert vocab.resolve("kitchen cupboard") == []


def test_the_knowledge_base_knows_enough_objects():
    knowledge = load_knowledge(use_user_file=False)
    assert len(knowledge.objects) >= 40
    assert knowledge.objects["beer"][0] == "fridge" and "bathroom" in knowledge.objects["towel"]


def test_a_bad_knowledge_file_is_an_error_at_its_line(tmp_path):
    with pytest.raises(SemplanError) as error:
        parse_knowledge("objects:\n  beer: fridge\n", "k.yaml")
    assert "k.yaml:2" in error.value.diagnostics[0].render()
    with pytest.raises(SemplanError):
        parse_knowledge("conditions:\n  - when: [it snows]\n", "k.yaml")


def test_a_users_knowledge_places_an_object(plans, tmp_path):
    extra = tmp_path / "mine.yaml"
    extra.write_text("objects:\n  gizmo: [bathroom]\nsynonyms:\n  den: living room\n")
    assert question(plans, "bring me the gizmo").about == "object"
    built = task(plans, "bring me the gizmo", knowledge_files=(str(extra),))
    assert "in bathroom" in built.text and "gizmo_found" in built.text
    assert "in living_room" in task(plans, "go to the den", knowledge_files=(str(extra),)).text


def test_the_beer_request_becomes_a_fetch_to_the_start_room(plans):
    built = task(plans, "bring me a beer from the fridge")
    assert 'include "specs/house-rules.spec"' in built.text and 'map "maps/house.yaml"' in built.text
    assert "never grab beer unless next to beer and fridge_door is open" in built.rules
    assert any("has_beer and in bedroom" in rule for rule in built.rules)
    assert built.me == "bedroom"


def test_me_is_where_the_person_says(plans):
    assert "has_beer and in living_room" in task(plans, "bring me a beer", me="the lounge").text


def test_an_object_only_the_knowledge_base_places_is_looked_for(plans):
    built = task(plans, "bring me the milk")
    assert "sensor milk_found" in built.text and "next to fridge_door and fridge_door is open" in built.text
    assert built.notes and "look in the fridge" in built.notes[0]


@pytest.mark.parametrize("said, about, choice", [
    ("open the door", "door", "bathroom_door"),
    ("bring me the thingamajig", "object", "cup"),
    ("go to the garage", "place", "kitchen"),
    ("bring me the book from the kitchen", "place", "living_room"),
    ("when the moon is full, go to the kitchen", "condition", "the door bell rings"),
    ("sing a song", "request", None),
])
def test_what_cannot_be_resolved_is_a_question(plans, said, about, choice):
    asked = question(plans, said)
    assert asked.about == about
    assert choice is None or choice in asked.choices


def test_without_rules_the_task_carries_the_door_rules(plans):
    built = task(plans, "go to the kitchen", rules=None)
    assert "after the robot opens each door, it is open" in built.text and "include" not in built.text


@pytest.mark.parametrize("map_name, said, expected", [
    ("flat", "go to the kitchen", "in kitchen"),
    ("flat", "stay out of the kitchen and patrol the living room and the hallway", "always avoid kitchen"),
    ("flat", "bring me the milk", "in fridge_area"),
    ("office", "bring the parcel to the reception", "parcel is in reception"),
    ("office", "get me the milk from the fridge", "fridge is open"),
    ("office", "check office three", "in office_3"),
    ("office", "close the kitchen door", "kitchen_door is closed"),
])
def test_other_maps(plans, map_name, said, expected):
    assert expected in task(plans, said, map_name).text


@pytest.mark.parametrize("said, kinds", [
    ("go to the bedroom, then the study, then the balcony", [("go", "go to the study"), ("go", "go to the balcony")]),
    ("go to the kitchen and then back to the hall", [("go", "go back to the hall")]),
    ("clean the hall, then the kitchen", [("clean", "clean the kitchen")]),
    ("go to the living room, but never go onto the balcony", [("avoid", "never go onto the balcony")]),
    ("take the cup to the bathroom without entering the living room", [("avoid", "never go into the living room")]),
    ("could you go to the kitchen, please?", []),
])
def test_steps_said_without_their_verb_or_inside_another(said, kinds):
    parsed = parse_request(said)
    assert not parsed.not_understood
    assert [(s.kind, s.words) for s in parsed.steps[1:]] == kinds


def test_a_step_not_while_a_condition_holds(plans):
    step = parse_request("vacuum the living room, but not while someone is in it").steps[0]
    assert (step.kind, step.unless) == ("clean", "someone is in it")
    built = task(plans, "vacuum the living room, but not while someone is in it")
    assert "if living_room_occupied then never clean living_room" in built.text
    assert "assume infinitely often not living_room_occupied" in built.text


def test_it_names_the_last_thing(plans):
    built = task(plans, "get the beer from the fridge and bring it to the living room")
    assert "has_beer and in living_room" in built.text
    built = task(plans, "if the bathroom is busy, stay out of it, and check the bathroom")
    assert "if bathroom_occupied then the robot never moves to bathroom" in built.text
    built = task(plans, "stay out of the bathroom if it is busy and patrol the kitchen and the bedroom")
    assert "if bathroom_occupied then the robot never moves to bathroom" in built.text


def test_places_that_are_containers_and_doors_of_rooms(plans):
    assert "cup is in fridge_door" in task(plans, "put the cup in the fridge").text
    assert "fridge_door is open" in task(plans, "look in the fridge").text
    assert "bedroom_door is open" in task(plans, "open the door to the bedroom").text
    assert "bathroom_door is open" in task(plans, "open the door of the living room").text
    assert question(plans, "open the door of corridor 1", "office").about == "door"
    # into a room: the put itself is the step, so an object in a container of that room is still taken out
    assert "(put cup in living_room)" in task(plans, "take the cup to the living room").text


def test_what_is_not_said_exactly_is_asked(plans):
    assert question(plans, "bring me the red umbrella").choices == ("umbrella",)
    assert question(plans, "put the cup in the cupboard").about == "place"
    # words of the sentence are never dropped to reach a name
    assert question(plans, "patrol the garden but never the bathroom").about in ("place", "request")


def test_a_constraint_alone_is_a_task(plans):
    assert "always avoid bathroom" in task(plans, "stay out of the bathroom").rules


def test_how_far_a_condition_reaches():
    steps = parse_request("patrol the kitchen and the bathroom, but stay out of the bathroom if it is busy").steps
    assert [(s.kind, s.condition) for s in steps] == [("patrol", None), ("avoid", "it is busy")]
    steps = parse_request("if the bathroom is busy, stay out of it, and check the bathroom").steps
    assert [(s.kind, s.condition) for s in steps] == [("avoid", "the bathroom is busy"), ("check", None)]
    steps = parse_request("when the door bell rings, go to the hallway and open the door").steps
    assert [s.condition for s in steps] == ["the door bell rings"] * 2


def test_a_second_thing_for_a_second_place():
    steps = parse_request("take the laptop to office 5 and the mug to office 6").steps
    assert [(s.objects, s.dest) for s in steps] == [(["the laptop"], "office 5"), (["the mug"], "office 6")]
    steps = parse_request("take the cup and the beer to the living room").steps
    assert [(s.objects, s.dest) for s in steps] == [(["the cup", "the beer"], "the living room")]


def test_a_place_said_with_its_room(plans):
    vocab = Vocabulary(plans["office"], load_knowledge(use_user_file=False))
    assert [t.name for t in vocab.resolve("the mail room cabinet")] == ["supply_cabinet"]
    assert vocab.resolve("the kitchen cabinet") == []


def test_an_object_taken_from_where_it_is_put(plans):
    built = task(plans, "put the cup in the kitchen")
    assert "assume if cup is in kitchen and not grab cup then next cup is in kitchen" in built.text


def test_a_condition_without_its_comma():
    steps = parse_request("when the door bell rings go to the hallway").steps
    assert [(s.kind, s.condition) for s in steps] == [("go", "the door bell rings")]


def test_what_the_rules_declare_is_not_declared_again(plans, tmp_path):
    rules = tmp_path / "rules.spec"
    rules.write_text(f'map "{MAPS["house"]}"\ninclude "{RULES}"\nsensor doorbell, has_beer\naction grab beer\n'
                     "never grab beer unless in fridge\n")
    built = task(plans, "when the door bell rings, bring me a beer", rules=str(rules))
    assert "sensor doorbell" not in built.text and "action grab beer" not in built.text
    from semplan.spec import compile_text

    spec = compile_text(built.text, str(REPO / "task.spec"), floorplan=plans["house"])
    assert {"doorbell", "has_beer", "grab_beer"} <= {v.name for v in spec.variables}


def test_a_missing_shipped_knowledge_base_is_an_error_not_a_traceback(monkeypatch, tmp_path):
    import semplan.request.knowledge as knowledge

    monkeypatch.setattr(knowledge, "SHIPPED", tmp_path / "knowledge.yaml")
    with pytest.raises(SemplanError, match="package data must hold"):
        knowledge.load_knowledge(use_user_file=False)


def test_the_users_knowledge_file_is_read_from_the_config_folder(plans, tmp_path):
    folder = tmp_path / "config" / "semplan"
    folder.mkdir(parents=True)
    (folder / "knowledge.yaml").write_text("objects:\n  gizmo: [bathroom]\n")
    assert "gizmo_found" in task(plans, "bring me the gizmo").text


def test_a_place_naming_nothing_offers_the_places_holding_its_words(plans):
    """'The office' on a floor of eleven offices names none; the question offers the offices, not the milk."""
    asked = question(plans, "go to the office", "office", rules=None)
    assert asked.about == "place"
    assert asked.choices == tuple(sorted(f"office_{n}" for n in range(1, 12)))
    # a word no name holds still offers every place
    assert "kitchen" in question(plans, "go to the attic").choices


@pytest.mark.parametrize("said", ["could you check the fridge for me", "open the bedroom door for me", "vacuum the kitchen for us"])
def test_for_me_after_any_step_is_politeness(plans, said):
    """'For me' says who wants it done, not what: every step takes it, not only a fetch."""
    assert "done_" in task(plans, said).text


def test_put_back_in_a_place(plans):
    """'Put the cup back in the fridge' names where, as 'put the cup in the fridge' does."""
    assert "(cup is in fridge_door)" in task(plans, "put the cup back in the fridge").text
    assert "(cup is in fridge_door)" in task(plans, "put the cup in the fridge").text


def test_a_door_counts_only_once_the_robot_closed_it_and_stays_closed(plans):
    """Issue 26: "close all doors" counted the bedroom door closed at the start, then the robot opened it to leave."""
    text = task(plans, "close all doors").text
    assert "(close bedroom_door and next bedroom_door is closed)" in text
    assert "infinitely often (done_close_bedroom_door and done_close_bathroom_door)" in text
    assert "if done_close_bedroom_door then never open bedroom_door" in text
    assert "never (close bedroom_door and the robot moves through bedroom_door)" in text
    assert "(done_close_bedroom_door and bathroom_door" not in text  # in any order, not the map's


def test_things_done_before_a_later_step_may_be_undone_once_all_are(plans):
    text = task(plans, "close all doors, then go to the bathroom").text
    assert "if done_close_bedroom_door and not (done_close_bedroom_door and done_close_bathroom_door) " \
           "then never open bedroom_door" in text
    assert "(done_close_bedroom_door and done_close_bathroom_door) and in bathroom" in text
