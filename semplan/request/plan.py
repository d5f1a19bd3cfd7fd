"""From the steps of a request to a task spec: declarations, the world's rules, and one progression chain.

Every step the person asked for is an *achievement*, a formula over one
state ("has_beer and in bedroom", "cup is in living_room", "clean kitchen").
The steps are done in the order said, which a memory per step keeps:

    always (next done_2 iff (done_2 or (done_1 and A2)))

and the task's goal is the last memory (``infinitely often done_2``), so a
controller that reaches it has done every step in order, and the simulation
settles once it has. A condition ("when the door bell rings") is remembered
the same way (``after_doorbell``) and gates the steps after it; their goal
becomes ``when after_doorbell, done_2``, which a run in which the bell never
rings keeps without doing anything. Constraints ("stay out of the bathroom",
"... if it is busy") are safety rules beside the chain. Each line of the spec
remembers the words of the request it serves, so an unrealizable core can be
reported back in those words (:mod:`semplan.request.report`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from semplan.request.grammar import FORMS, Step, parse_request
from semplan.request.knowledge import PLACEHOLDERS
from semplan.request.vocabulary import DROPPED_SUFFIXES, Thing, Vocabulary, within, words_of


@dataclass(frozen=True)
class Question:
    """What the robot must ask before it can do anything: the words, what they are about, the answers it knows."""

    text: str
    about: str
    choices: tuple[str, ...]

    def to_json(self) -> dict:
        return {"text": self.text, "about": self.about, "choices": list(self.choices)}


class NeedsAnswer(Exception):
    def __init__(self, question: Question):
        super().__init__(question.text)
        self.question = question


@dataclass
class Line:
    """A line of the generated spec and the request's words it serves (None: the house, not the request)."""

    text: str
    phrase: str | None = None
    #: a rule (shown as the progression), not a declaration, comment or blank
    rule: bool = False
    #: (what the step needs, the region it is in): for reporting an unrealizable request
    needs: tuple[tuple[str, str], ...] = ()
    #: the regions this rule keeps the robot out of
    forbids: tuple[str, ...] = ()
    number: int = 0


@dataclass
class Task:
    request: str
    lines: list[Line]
    #: what the robot will do that the person should know (a search, an object already in place)
    notes: list[str]
    me: str
    start: str | None

    @property
    def text(self) -> str:
        return "\n".join(line.text for line in self.lines) + "\n"

    @property
    def rules(self) -> list[str]:
        """The progression rules the request became (the sentences a person reads)."""
        return [line.text for line in self.lines if line.rule and line.phrase is not None]

    def line_at(self, number: int) -> Line | None:
        return next((line for line in self.lines if line.number == number), None)


@dataclass
class _Chain:
    """The step memories so far and the conditions met on the way."""

    memories: list[str] = field(default_factory=list)
    conditions: list[str] = field(default_factory=list)


class TaskBuilder:
    """Builds the spec of one request on one map (docs/tasks.md)."""

    def __init__(self, vocabulary: Vocabulary, declared: set[str], me: str, start: str | None, head: list[str]):
        self.vocab = vocabulary
        self.plan = vocabulary.floorplan
        #: the names the house's rules declare, and those this task declared since
        self.declared = set(declared)
        self.me = me
        self.start = start
        self.head = head
        self.sensors: dict[str, None] = {}
        self.actions: dict[str, None] = {}
        self.memories: dict[str, None] = {}
        self.initially: dict[str, None] = {}
        #: object -> the actions that let go of it (for the rule that keeps it held)
        self.held: dict[str, list[str]] = {}
        #: object -> the words of the step that first needed it
        self.held_for: dict[str, str] = {}
        self.world: list[Line] = []
        self.steps: list[Line] = []
        self.constraints: list[Line] = []
        self.notes: list[str] = []
        self.chain = _Chain()
        #: (memory, the action that would undo it, its step's index in the chain, words): see _open_or_close
        self.undo_guards: list[tuple[str, str, int, str]] = []
        self._names: set[str] = set()
        #: the thing "it" stands for: the last one named
        self.last: Thing | None = None
        #: the object "it" stands for where an object is meant: the map's, or the words of one only the knowledge base knows
        self.last_object: Thing | str | None = None

    # ---- names and declarations

    def _fresh(self, name: str) -> str:
        name = re.sub(r"[^a-z0-9_]", "_", name.lower())
        candidate, n = name, 2
        taken = set(self.plan.region_names) | {t.name for ts in self.vocab.entries.values() for t in ts}
        while candidate in self._names or candidate in taken or candidate in self.declared:
            candidate, n = f"{name}_{n}", n + 1
        self._names.add(candidate)
        return candidate

    def _sensor(self, name: str, initially_false: bool = True) -> str:
        """Declare the sensor ``name`` unless the rules (or this task) did; a new one reads false at the start."""
        if name not in self.declared:
            self.declared.add(name)
            self.sensors[name] = None
            if initially_false:
                self.initially[f"not {name}"] = None
        return name

    def _action(self, text: str, phrase: str | None) -> None:
        """Declare ``action <text>`` unless the rules file or this task already has it; openers get their dynamics."""
        variable = re.sub(r"\s+", "_", text)
        if variable in self.declared:
            return
        self.actions[text] = None
        self.declared.add(variable)
        verb, _, target = text.partition(" ")
        if verb in ("open", "close"):
            state = "open" if verb == "open" else "closed"
            self.world += [
                Line(f"after the robot {verb}s {target}, {target} is {state}", phrase, True),
                Line(f"never {verb} {target} unless next to {target}", phrase, True),
            ]
            if verb == "close" and any(door.name == target for door in self.plan.doors):
                # the move would start through the open door and end against the closed one
                self.world.append(Line(f"never (close {target} and the robot moves through {target})", phrase, True))
            other = ("close" if verb == "open" else "open") + "_" + target
            if other in self.declared:
                self.world.append(Line(f"never (open {target} and close {target})", phrase, True))

    # ---- resolving phrases

    def _ask(self, text: str, about: str, choices) -> NeedsAnswer:
        return NeedsAnswer(Question(text, about, tuple(dict.fromkeys(choices))))

    def _pronoun(self, phrase: str) -> Thing | None:
        if self.vocab.content_words(phrase) in (["it"], ["them"], ["there"]) and self.last is not None:
            return self.last
        return None

    def thing(self, phrase: str, kinds: tuple[str, ...], about: str, prefer: str | None = None) -> Thing:
        """The one thing of ``kinds`` the phrase names, or a question listing the candidates (or all of ``kinds``).

        ``prefer``: a kind that wins when the phrase names one of it ("put it in the fridge": the container,
        not the fridge area).
        """
        said = self._pronoun(phrase)
        if said is not None and said.kind in kinds:
            return said
        found = self.vocab.resolve(phrase, kinds)
        if prefer and len([t for t in found if t.kind == prefer]) == 1:
            found = [t for t in found if t.kind == prefer]
        if len(found) > 1 and about == "place":
            regions = {t.region for t in found}
            if len(regions) == 1:  # the fridge area, the fridge and the refrigerator: one place to go
                found = [next((t for t in found if t.kind == "region"), found[0])]
        if len(found) > 1:
            preferred = [t for t in found if t.kind == kinds[0]]
            found = preferred or found
        if len(found) == 1:
            self.last = found[0]
            return found[0]
        words = " ".join(self.vocab.content_words(phrase)) or phrase
        if found:
            raise self._ask(f"Which {words} do you mean: {_either(t.name for t in found)}?", about,
                            (t.name for t in found))
        raise self._ask(f"I do not know '{words}' on this map. Which one do you mean?", about,
                        self._choices_for(words, kinds))

    def _choices_for(self, words: str, kinds: tuple[str, ...]) -> list[str]:
        """What a phrase naming nothing may have meant: the things of ``kinds`` whose names hold every word
        said ("the office": the offices, not the milk), of the first kind when there are such; else all."""
        everything = {(key, t) for key, ts in self.vocab.entries.items() for t in ts if t.kind in kinds}
        said = set(words.split())
        holding = {t for key, t in everything if said <= set(key)}
        holding = {t for t in holding if t.kind == kinds[0]} or holding
        return sorted({t.name for t in holding} or {t.name for _, t in everything})

    def region(self, phrase: str) -> str:
        """The region a place phrase stands for ("the fridge" is the fridge area, "the sofa" the room it is in)."""
        if self._is_me(phrase):
            return self.me
        return self.thing(phrase, ("region", "container", "furniture", "object", "door"), "place").region

    def _is_me(self, phrase: str) -> bool:
        return self.vocab.content_words(phrase) in (["me"], ["here"], ["where", "i", "am"])

    def _regions(self, phrases: list[str]) -> list[str]:
        rooms = [r.name for r in self.plan.regions if r.kind == "room"]
        out: list[str] = []
        for phrase in phrases:
            words = self.vocab.content_words(phrase)
            if words in (["house"], ["flat"], ["apartment"], ["home"], ["everywhere"], ["room"], ["rooms"], ["floor"],
                         ["whole", "house"], ["whole", "flat"], ["place"], ["everything"]):
                out += [r for r in rooms if r not in out]
                continue
            region = self.region(phrase)
            if region not in out:
                out.append(region)
        return out

    # ---- objects

    def _hold(self, obj: str, phrase: str) -> None:
        """The sensor, grab action and world rules of holding ``obj`` (once per object)."""
        if obj in self.held:
            return
        self.held[obj] = []
        self.held_for[obj] = phrase
        self._sensor(f"has_{obj}")
        self._action(f"grab {obj}", phrase)

    def _object_lines(self) -> list[Line]:
        lines: list[Line] = []
        for obj, releases in self.held.items():
            phrase = self.held_for[obj]
            where = self.plan.world_object(obj).location
            container = where if where in self.plan.openables else None
            lets_go = "".join(f" and not {r}" for r in releases)
            grab_at = f" while {container} is open" if container else ""
            reach = f"next to {obj}" + (f" and {container} is open" if container else "")
            lines += [
                Line(f"# the {obj.replace('_', ' ')}: held once grabbed until put down; a grab within reach eventually succeeds"),
                Line(f"assume if has_{obj}{lets_go} then next has_{obj}", phrase, True),
                Line(f"assume if not has_{obj} and not grab {obj} then next not has_{obj}", phrase, True),
                Line(f"infinitely often, if the robot grabs {obj}{grab_at}, has_{obj}", phrase, True),
                Line(f"never grab {obj} unless {reach}", phrase, True,
                     needs=((f"the {obj.replace('_', ' ')}", self.vocab.region_of_place(where)),)),
                Line(f"if has_{obj} then never grab {obj}", phrase, True),
            ]
            if container:
                self._action(f"open {container}", phrase)
        return lines

    def _map_object(self, phrase: str) -> Thing | None:
        said = self._pronoun(phrase)
        if said is not None and said.kind == "object":
            return said
        found = self.vocab.resolve(phrase, ("object",))
        if len(found) == 1:
            self.last = found[0]
            return found[0]
        if len(found) > 1:
            raise self._ask(f"Which do you mean: {_either(t.name for t in found)}?", "object", (t.name for t in found))
        return None

    def _object_or_search(self, phrase: str, source: str | None, step: str) -> Thing | str:
        """The map's object ``phrase`` names, or (for an object only the knowledge base knows) the search for it.

        The search is a step of the chain; what is returned then is the object's words.
        """
        if self.vocab.content_words(phrase) in (["it"], ["them"]) and self.last_object is not None:
            if isinstance(self.last_object, Thing):
                return self.last_object
            phrase = self.last_object
        thing = self._map_object(phrase)
        if thing is not None:
            if source is not None and not self._is_me(source):
                place = self.region(source)
                if not within(self.plan, thing.region, place):
                    raise self._ask(
                        f"The {thing.words} is in {_the(thing.region)}, not in {_the(place)}. Shall I get it "
                        f"from {_the(thing.region)}?", "place", (thing.region, place))
            self.last = self.last_object = thing
            return thing
        known = self.vocab.known_object(phrase)
        objects = [o.name for o in self.plan.objects]
        words = " ".join(self.vocab.content_words(phrase)) or phrase
        if known is None:
            raise self._ask(f"I do not know what '{words}' is: it is not on the map and not in my knowledge base."
                            + (f" Do you mean one of these?" if objects else ""), "object", objects)
        name, usual, exact = known
        if not exact:
            raise self._ask(f"I do not know the {words}: it is not on the map. The {name} is usually in "
                            f"{_either(usual)}; is that the one?", "object", (name,))
        self.last_object = phrase
        places = [source] if source is not None else list(usual)
        looked = self._places_to_look(places)
        if not looked:
            choices = [r.name for r in self.plan.regions] + [c.name for c in self.plan.containers]
            raise self._ask(f"Where should I look for the {name}? It is not on the map, and none of the places it is "
                            f"usually in ({', '.join(usual)}) is either.", "place", choices)
        self._search(name, looked, step)
        return name

    def _places_to_look(self, phrases: list[str]) -> list[Thing]:
        found: list[Thing] = []
        for phrase in phrases:
            things = self.vocab.resolve(phrase, ("container", "furniture", "region"))
            regions = {t.region for t in things}
            if not things or len(regions) > 1 and not any(t.kind == "container" for t in things):
                continue
            best = next((t for t in things if t.kind == "container"), None) or \
                next((t for t in things if t.kind == "region"), things[0])
            if all(best.region != t.region or best.kind != t.kind for t in found):
                found.append(best)
        return found

    def _search(self, name: str, places: list[Thing], step: str) -> None:
        """Look in ``places`` in turn until the sensor ``<name>_found`` says it was found (one chain step)."""
        slug = re.sub(r"[^a-z0-9]+", "_", name)
        found = self._sensor(self._fresh(f"{slug}_found"))
        phrase = f"the {name}"
        order = ", in that order," if len(places) > 1 else ""
        self.notes.append(f"the {name} is not on the map; I will look in {_listing(_said(p) for p in places)}{order} "
                          f"and {found} says whether it was found")
        self.world += [
            Line(f"# {phrase} is not on the map: looked for where it usually is; {found} says it was seen"),
            Line(f"assume if {found} then next {found}", phrase, True),
        ]
        looks: list[str] = []
        for place in places:
            memory = self._memory(f"looked_in_{place.name}")
            if place.kind == "container":
                self._action(f"open {place.name}", phrase)
                seen = f"next to {place.name} and {place.name} is open"
            else:
                seen = f"in {place.region}"
            before = f"{looks[-1]} and " if looks else ""
            self.steps.append(Line(f"always (next {memory} iff ({memory} or ({before}{seen})))", f"look for {phrase}", True,
                                   needs=((f"the {place.words}", place.region),)))
            looks.append(memory)
        self._achieve(f"{found} or {looks[-1]}", f"look for {phrase}", step, ())

    def _memory(self, name: str) -> str:
        memory = self._fresh(name)
        self.memories[memory] = None
        self.initially[f"not {memory}"] = None
        return memory

    # ---- the chain

    def _achieve(self, formula: str, phrase: str, name: str, needs: tuple[tuple[str, str], ...]) -> str:
        memory = self._memory(f"done_{name}")
        self._achieve_together([(memory, formula, needs)], phrase)
        return memory

    def _achieve_together(self, members: list[tuple[str, str, tuple[tuple[str, str], ...]]], phrase: str) -> None:
        """One step of the chain made of (memory, formula, needs) done in any order: done when all memories are."""
        gate = [*(self.chain.memories[-1:]), *self.chain.conditions]
        for memory, formula, needs in members:
            gated = " and ".join([*gate, f"({formula})" if " or " in formula else formula])
            self.steps.append(Line(f"always (next {memory} iff ({memory} or ({gated})))", phrase, True, needs=needs))
        together = " and ".join(memory for memory, _, _ in members)
        self.chain.memories.append(f"({together})" if len(members) > 1 else together)

    def _undo_guard_lines(self) -> list[Line]:
        """``never`` undo a thing the robot opened (closed) while its step is not done, or for good after the last step."""
        lines = []
        for memory, undo, step_index, phrase in self.undo_guards:
            if re.sub(r"\s+", "_", undo) not in self.declared:
                continue
            step_done = self.chain.memories[step_index]
            if step_index == len(self.chain.memories) - 1:
                lines.append(Line(f"if {memory} then never {undo}", phrase, True))
            elif step_done != memory:
                lines.append(Line(f"if {memory} and not {step_done} then never {undo}", phrase, True))
        return lines

    def _condition(self, text: str, phrase: str) -> str:
        """The formula of a condition's words, its sensor declared; a question when nothing in the knowledge base says it."""
        words = " ".join(words_of(text))
        for condition in self.vocab.knowledge.conditions:
            for said in condition.words:
                found = _match_condition(said, words)
                if found is None:
                    continue
                values = {}
                for placeholder, value in found.items():
                    kinds = ("region",) if placeholder == "{region}" else ("door", "container")
                    thing = self.thing(value, kinds, "condition")
                    values[placeholder] = thing.name
                template = condition.sensor or condition.formula
                formula = template
                for placeholder, value in values.items():
                    formula = formula.replace(placeholder, value)
                if condition.sensor:
                    self._sensor(formula, initially_false=False)
                return formula
        examples = [c.words[0] for c in self.vocab.knowledge.conditions if not any(p in c.words[0] for p in PLACEHOLDERS)]
        raise self._ask(f"I do not know how to tell when '{text}'. Which of these do you mean?", "condition", examples)

    def _remember(self, formula: str, phrase: str) -> str:
        """A memory that turns true for good once ``formula`` held (a condition waited for)."""
        memory = self._memory("after_" + re.sub(r"[^a-z0-9]+", "_", formula).strip("_"))
        self.steps.append(Line(f"always (next {memory} iff ({memory} or {_parenthesized(formula)}))", phrase, True))
        return memory

    # ---- the steps

    def add(self, step: Step) -> None:
        if _says_it(step.condition) or _says_it(step.unless):
            self._name_first_thing(step)
        if step.unless is not None:
            self._unless(step)
        memory = None
        if step.condition is not None and step.kind != "avoid":
            formula = self._condition(step.condition, step.words)
            memory = self._remember(formula, f"{step.words} when {step.condition}")
            self.chain.conditions.append(memory)
        handler = getattr(self, f"_step_{step.kind}")
        before = len(self.chain.memories)
        handler(step)
        if memory is not None and len(self.chain.memories) == before and step.kind != "patrol":
            raise self._ask(f"What should I do when {step.condition}?", "request", ())

    def _name_first_thing(self, step: Step) -> None:
        """Let "it" in the step's condition name the first thing the step names ("... while someone is in it")."""
        for phrase in [*step.places, *step.objects, *(p for p in (step.dest, step.source) if p)]:
            try:
                self.thing(phrase, ("region", "container", "door", "furniture", "object"), "place")
                return
            except NeedsAnswer:
                continue

    def _unless(self, step: Step) -> None:
        """Not while a condition holds: no cleaning then, or (for any other step) no moving into its regions then."""
        formula = _parenthesized(self._condition(step.unless, step.words))
        phrase = f"{step.words} but not when {step.unless}"
        if step.kind == "clean":
            for region in self._regions(step.places):
                self.constraints.append(Line(f"if {formula} then never clean {region}", phrase, True))
        else:
            places = step.places or [p for p in (step.dest,) if p]
            for region in self._regions(places):
                self.constraints.append(Line(f"if {formula} then the robot never moves to {region}", phrase, True))
        self.constraints.append(Line(f"assume infinitely often not {formula}", phrase, True))

    def _step_avoid(self, step: Step) -> None:
        formula = None
        if step.condition is not None and not _says_it(step.condition):
            formula = self._condition(step.condition, step.words)  # first: "if the bathroom is busy, stay out of it"
        regions = self._regions(step.places)
        group = regions[0] if len(regions) == 1 else "any of " + ", ".join(regions)
        if step.condition is None:
            self.constraints.append(Line(f"always avoid {group}", step.words, True, forbids=tuple(regions)))
            return
        formula = formula or self._condition(step.condition, step.words)
        phrase = f"{step.words} when {step.condition}"
        cond = _parenthesized(formula)
        for region in regions:
            self.constraints += [
                Line(f"if {cond} then the robot never moves to {region}", phrase, True),
                Line(f"if {cond} and in {region} then next not in {region}", phrase, True),
            ]
        self.constraints.append(Line(f"assume infinitely often not {cond}", phrase, True))

    def _fetch_to(self, step: Step, obj_phrase: str, dest: str | None) -> None:
        """Get one object: to the person (held there), to a place (put there), or only held (``dest`` '')."""
        name = f"{step.kind}_{'_'.join(self.vocab.content_words(obj_phrase))}"
        target = self._object_or_search(obj_phrase, step.source, name)
        if isinstance(target, str):  # searched for: what can be done is come back and tell
            if dest != "":
                region = self.me if dest is None else self.region(dest)
                self._achieve(f"in {region}", step.words, f"back_{region}", ((_the(region), region),))
            return
        obj = target.name
        self._hold(obj, step.words)
        needs = ((f"the {target.words}", target.region),)
        if dest is None:
            self._achieve(f"has_{obj} and in {self.me}", step.words, name, needs + ((_the(self.me), self.me),))
        elif dest == "":
            self._achieve(f"has_{obj}", step.words, name, needs)
        else:
            self._put(obj, dest, step.words, name, needs)

    def _put(self, obj: str, dest: str, phrase: str, name: str, needs) -> None:
        place = self.thing(dest, ("container", "region", "furniture"), "place", prefer="container") \
            if not self._is_me(dest) else None
        if place is None:
            self._achieve(f"has_{obj} and in {self.me}", phrase, name, needs)
            return
        where = place.name if place.kind in ("container", "region") else place.region
        action = f"put {obj} in {where}"
        self._action(action, phrase)
        self.held[obj].append(action)
        if place.kind == "container":
            self._action(f"open {where}", phrase)
            reach = f"has_{obj} and next to {where} and {where} is open"
        else:
            reach = f"has_{obj} and in {where}"
        self.world += [
            Line(f"after the robot puts {obj} in {where}, {obj} is in {where} and not has_{obj}", phrase, True),
            Line(f"assume if {obj} is in {where} and not grab {obj} then next {obj} is in {where}", phrase, True),
            Line(f"never put {obj} in {where} unless {reach}", phrase, True),
        ]
        if self.vocab.region_of_place(self.plan.world_object(obj).location) == where or \
                self.plan.world_object(obj).location == where:
            self.notes.append(f"the {obj.replace('_', ' ')} is in {where} already")
        done = f"{obj} is in {where}" if place.kind == "container" else action
        self._achieve(done, phrase, name, needs + ((f"the {place.words}", place.region),))

    def _step_fetch_me(self, step: Step) -> None:
        for obj in step.objects:
            self._fetch_to(step, obj, None)

    def _step_fetch(self, step: Step) -> None:
        for obj in step.objects:
            self._fetch_to(step, obj, None if step.to_me or step.dest is None else step.dest)

    _step_take = _step_fetch
    _step_put = _step_fetch

    def _step_pickup(self, step: Step) -> None:
        for obj in step.objects:
            self._fetch_to(step, obj, "")

    def _step_put_away(self, step: Step) -> None:
        for phrase in step.objects:
            thing = self._map_object(phrase)
            if thing is None:
                words = " ".join(self.vocab.content_words(phrase))
                raise self._ask(f"I do not see '{words}' on this map. What should I put away?", "object",
                                [o.name for o in self.plan.objects])
            home = self._home(thing)
            if home is None:
                raise self._ask(f"Where does the {thing.words} belong?", "place",
                                [r.name for r in self.plan.regions] + [c.name for c in self.plan.containers])
            self._hold(thing.name, step.words)
            self._put(thing.name, home.name, step.words, f"put_away_{thing.name}", ((f"the {thing.words}", thing.region),))

    def _home(self, thing: Thing) -> Thing | None:
        known = self.vocab.known_object(thing.words)
        places = self._places_to_look(list(known[1])) if known else []
        return places[0] if places else None

    def _step_tidy(self, step: Step) -> None:
        regions = self._regions(step.places) if step.places else list(self.plan.region_names)
        untidy = []
        for obj in self.plan.objects:
            where = self.vocab.region_of_place(obj.location)
            if obj.location in self.plan.openables or not any(within(self.plan, where, r) for r in regions):
                continue
            thing = Thing(obj.name, "object", where)
            home = self._home(thing)
            if home is not None and not within(self.plan, where, home.region):
                untidy.append((thing, home))
        if not untidy:
            where = " and ".join(_the(r) for r in regions) if step.places else "the house"
            raise self._ask(f"Nothing in {where} is out of place that I know of. "
                            "What should I put away?", "object", [o.name for o in self.plan.objects])
        for thing, home in untidy:
            self._hold(thing.name, step.words)
            self._put(thing.name, home.name, step.words, f"tidy_{thing.name}", ((f"the {thing.words}", thing.region),))

    def _step_go(self, step: Step) -> None:
        if step.to_me or step.dest is None:
            region, what = self.me, _the(self.me)
        else:
            thing = self.thing(step.dest, ("region", "container", "furniture", "object", "door"), "place") \
                if not self._is_me(step.dest) else None
            region, what = (thing.region, f"the {thing.words}") if thing else (self.me, _the(self.me))
        self._achieve(f"in {region}", step.words, f"go_to_{region}", ((what, region),))

    _step_stay = _step_go

    def _step_check(self, step: Step) -> None:
        for phrase in step.places:
            thing = self.thing(phrase, ("container", "region", "furniture", "object", "door"), "place", prefer="container")
            if thing.kind == "container":
                self._action(f"open {thing.name}", step.words)
                formula = f"next to {thing.name} and {thing.name} is open"
            elif thing.kind in ("object", "door"):
                formula = f"next to {thing.name}"
            else:
                formula = f"in {thing.region}"
            self._achieve(formula, step.words, f"check_{thing.name}", ((f"the {thing.words}", thing.region),))

    def _step_patrol(self, step: Step) -> None:
        gate = " and ".join([*(self.chain.memories[-1:]), *self.chain.conditions])
        for region in self._regions(step.places):
            needs = ((_the(region), region),)
            if gate:
                self.steps.append(Line(f"when {gate}, go to {region}", step.words, True, needs=needs))
            else:
                self.steps.append(Line(f"visit {region}", step.words, True, needs=needs))

    def _step_clean(self, step: Step) -> None:
        for region in self._regions(step.places):
            self._action(f"clean {region}", step.words)
            self.constraints.append(Line(f"never clean {region} unless exactly in {region}", step.words, True))
            memory = self._achieve(f"clean {region}", step.words, f"clean_{region}", ((_the(region), region),))
            self.constraints.append(Line(f"if {memory} then never clean {region}", step.words, True))

    def _openables(self, step: Step) -> list[Thing]:
        things = []
        for phrase in step.objects:
            words = self.vocab.content_words(phrase)
            if words and words[-1] in ("doors", "door") and words[0] in ("all", "every", "each") or words == ["doors"]:
                things += [Thing(d.name, "door", d.joins[0]) for d in self.plan.doors]
                continue
            to_room = re.fullmatch(r"(?:the )?door (?:to|of|into|for|in) (?P<room>.+)", " ".join(words_of(phrase)))
            if to_room:
                region = self.region(to_room["room"])
                doors = [d for d in self.plan.doors if region in d.joins]
                if len(doors) != 1:
                    raise self._ask(f"Which door of {_the(region)} do you mean?", "door",
                                    [d.name for d in doors] or [d.name for d in self.plan.doors])
                things.append(Thing(doors[0].name, "door", doors[0].joins[0]))
                continue
            things.append(self.thing(phrase, ("door", "container"), "door"))
        return things

    def _step_open(self, step: Step) -> None:
        self._open_or_close(step, "open")

    def _step_close(self, step: Step) -> None:
        self._open_or_close(step, "close")

    def _open_or_close(self, step: Step, verb: str) -> None:
        """Each thing counts only once the robot itself opened (closed) it, in any order, and it stays so.

        Being open (closed) is not enough: a door closed at the start would count before the robot
        opens it to leave. A person may undo any door, so "all closed at once, for ever" cannot be
        asked; instead the robot never undoes what it did while the step's things are not all done
        (for good when the step is the task's last).
        """
        state = "open" if verb == "open" else "closed"
        undo = "close" if verb == "open" else "open"
        members = []
        for thing in self._openables(step):
            self._action(f"{verb} {thing.name}", step.words)
            memory = self._memory(f"done_{verb}_{thing.name}")
            members.append((memory, f"{verb} {thing.name} and next {thing.name} is {state}",
                            ((f"the {thing.words}", thing.region),)))
            self.undo_guards.append((memory, f"{undo} {thing.name}", len(self.chain.memories), step.words))
        self._achieve_together(members, step.words)

    # ---- the spec

    def finish(self, request: str) -> Task:
        goals: list[Line] = []
        if self.chain.memories:
            last = self.chain.memories[-1]
            gate = " and ".join(self.chain.conditions)
            text = f"when {gate}, {last}" if gate else f"infinitely often {last}"
            goals.append(Line(text, self.steps[-1].phrase if self.steps else request, True))
        elif not self.steps and not self.constraints:
            raise self._ask("What should I do?", "request", tuple(FORM_EXAMPLES))
        objects = self._object_lines()
        constraints = self.constraints + self._undo_guard_lines()
        lines = [Line(text) for text in self.head]
        declarations = [("sensor", self.sensors), ("action", self.actions), ("memory", self.memories)]
        if any(names for _, names in declarations):
            lines.append(Line(""))
            lines.append(Line("# what the request needs"))
            for keyword, names in declarations:
                if names:
                    lines.append(Line(f"{keyword} {', '.join(names)}"))
        if self.initially:
            lines.append(Line(f"initially {' and '.join(self.initially)}"))
        for title, block in (("the world", self.world + objects), ("what the robot must never do", constraints),
                             ("the request, step by step", self.steps + goals)):
            if block:
                lines += [Line(""), Line(f"# {title}")] + block
        for number, line in enumerate(lines, 1):
            line.number = number
        return Task(request, lines, self.notes, self.me, self.start)


def build_task(request: str, vocabulary: Vocabulary, declared: set[str], me: str, start: str | None,
               head: list[str]) -> Task:
    """The task spec of ``request``, or :class:`NeedsAnswer` with the question to ask back."""
    parsed = parse_request(request)
    if parsed.not_understood:
        raise NeedsAnswer(Question(
            f"I did not understand '{parsed.not_understood[0]}'. I can fetch, take, put away, go to, check, patrol, "
            "clean, open, close or stay out of things; could you say it another way?", "request",
            tuple(FORM_EXAMPLES)))
    if not parsed.steps:
        raise NeedsAnswer(Question("What should I do?", "request", tuple(FORM_EXAMPLES)))
    builder = TaskBuilder(vocabulary, declared, me, start, head)
    for step in parsed.steps:
        builder.add(step)
    return builder.finish(request)


def _match_condition(pattern: str, words: str) -> dict[str, str] | None:
    """The placeholders' words when ``words`` say ``pattern`` ("{region} is busy"), else None; articles aside."""
    parts = re.split(r"(\{region\}|\{door\})", pattern)
    regex = r"\s*".join(
        f"(?P<{part.strip('{}')}>.+?)" if part in PLACEHOLDERS else re.escape(" ".join(_unarticled(part)))
        for part in parts if part.strip()
    )
    found = re.fullmatch(regex, " ".join(_unarticled(words)))
    if found is None:
        return None
    return {"{" + k + "}": v for k, v in found.groupdict().items()}


def _unarticled(text: str) -> list[str]:
    return [w for w in words_of(text) if w not in ("the", "a", "an")]


def _said(thing: Thing) -> str:
    """How a person names ``thing``: a container fridge_door is "the fridge"."""
    for suffix in DROPPED_SUFFIXES.get(thing.kind, ()):
        if thing.name.endswith("_" + suffix):
            return "the " + thing.name[: -len(suffix) - 1].replace("_", " ")
    return "the " + thing.words


def _says_it(text: str | None) -> bool:
    return text is not None and bool({"it", "them", "there"} & set(words_of(text)))


def _parenthesized(formula: str) -> str:
    return f"({formula})" if " " in formula else formula


def _the(region: str) -> str:
    """A region as said in a sentence: "the living room", but "office 1"."""
    words = region.replace("_", " ")
    return words if words[-1:].isdigit() else f"the {words}"


def _either(names) -> str:
    names = list(names)
    return ", ".join(names[:-1]) + f" or {names[-1]}" if len(names) > 1 else "".join(names)


def _listing(names) -> str:
    names = list(names)
    return ", ".join(names[:-1]) + f", then {names[-1]}" if len(names) > 1 else "".join(names)


FORM_EXAMPLES = tuple(dict.fromkeys(form.example for form in FORMS))
