"""The words a request may use for the things of one map, and how a phrase is resolved to them.

Every name of the floorplan (``living_room``, ``fridge_door``,
``kitchen_counter``) becomes words (``living room``); a container called
``<x>_door`` is also ``<x>``, an area ``<x>_area`` also ``<x>``. Request and map
words are both read through :func:`canonical` (lower case, singular, the
knowledge base's synonyms, numbers as digits), so "the refrigerator", "fridges"
and a container ``fridge`` meet. A phrase resolves to the things whose words it
is, else to those it ends (``door`` to every door), else without its first
words ("cold beer" to ``beer``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from semplan.request.knowledge import Knowledge
from semplan.world.model import Floorplan

#: words that only say which one (articles, possessives, quantities) and are dropped from a phrase
DETERMINERS = frozenset(
    "a an the some my our your his her their this that these those any all both every each one of please also"
    .split()
)
#: words that belong to the sentence, not to a name: a phrase holding one was not split right, and no word after it
#: is taken for what it names ("the living room, but never go into the bathroom" is not the bathroom)
FUNCTION_WORDS = frozenset(
    "to into in on onto from of and or but never not no go stay keep out without through at with for then while when if "
    "unless except avoid enter leave away back".split()
)
#: "a can of beer": the measure is dropped, the object kept
MEASURES = frozenset("bottle can glass cup mug jar pack packet box carton piece slice bowl bag tin plate".split())
NUMBERS = {word: str(n) for n, word in enumerate(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen sixteen seventeen "
    "eighteen nineteen twenty".split())}
#: suffixes of a name that a person leaves out: "the fridge" for a container fridge_door or an area fridge_area
DROPPED_SUFFIXES = {"container": ("door", "lid"), "region": ("area",)}
#: words with an s that are not plurals
NOT_PLURAL = frozenset("glass glasses news bus gas lens series species chess dress mattress boss".split())


def singular(word: str) -> str:
    """``word`` in the singular, as far as a household needs it (shelves, boxes, batteries, knives)."""
    if word in NOT_PLURAL or len(word) <= 3 or not word.endswith("s") or word.endswith("ss"):
        return word
    if word.endswith("ies"):
        return word[:-3] + "y"
    if word.endswith("ves"):
        return word[:-3] + ("fe" if word[:-3].endswith("i") else "f")
    if word.endswith(("ches", "shes", "xes", "sses", "zes", "oes")):
        return word[:-2]
    return word[:-1]


def words_of(text: str) -> list[str]:
    """Lower-case words of ``text``: a name's underscores and a phrase's punctuation are spaces."""
    return re.findall(r"[a-z0-9]+", text.lower().replace("_", " "))


@dataclass(frozen=True)
class Thing:
    """A thing of the map a phrase named: its name, its kind, and the region the robot reaches it from."""

    name: str
    #: region, door, container, object or furniture
    kind: str
    #: where the robot stands to be at it (a door: the first region it joins)
    region: str

    @property
    def words(self) -> str:
        return self.name.replace("_", " ")


class Vocabulary:
    """The map's things by their canonical words, and the knowledge base's words for the same map."""

    def __init__(self, floorplan: Floorplan, knowledge: Knowledge):
        self.floorplan = floorplan
        self.knowledge = knowledge
        self._synonyms = sorted(((tuple(words_of(k)), tuple(words_of(v))) for k, v in knowledge.synonyms.items()),
                                key=lambda pair: -len(pair[0]))
        self.entries: dict[tuple[str, ...], list[Thing]] = {}
        for thing in self._things():
            self._add(thing.name, thing)
            for suffix in DROPPED_SUFFIXES.get(thing.kind, ()):
                if thing.name.endswith("_" + suffix):
                    self._add(thing.name[: -len(suffix) - 1], thing)
        self.map_words = {word for words in self.entries for word in words}
        self.known_objects = {self.canonical(words): places for words, places in knowledge.objects.items()}
        self._object_words = {self.canonical(words): words for words in knowledge.objects}

    def _things(self):
        plan = self.floorplan
        for region in plan.regions:
            yield Thing(region.name, "region", region.name)
        for door in plan.doors:
            yield Thing(door.name, "door", door.joins[0])
        for container in plan.containers:
            yield Thing(container.name, "container", container.region)
        for obj in plan.objects:
            yield Thing(obj.name, "object", self.region_of_place(obj.location))
        for obstacle in plan.obstacles:
            if obstacle.kind == "furniture":
                point = obstacle.polygon.representative_point()
                region = plan.abstraction(point.x, point.y) or _nearest_region(plan, obstacle.polygon)
                if region:
                    yield Thing(obstacle.name, "furniture", region)

    def region_of_place(self, place: str) -> str:
        """The region of a region or container name (where an object lies)."""
        for container in self.floorplan.containers:
            if container.name == place:
                return container.region
        return place

    def _add(self, name: str, thing: Thing) -> None:
        key = self.canonical(name)
        things = self.entries.setdefault(key, [])
        if thing not in things:
            things.append(thing)

    def canonical(self, text: str | list[str] | tuple[str, ...]) -> tuple[str, ...]:
        """The words of ``text`` in the singular, numbers as digits, the knowledge base's synonyms applied."""
        words = [NUMBERS.get(w, singular(w)) for w in (words_of(text) if isinstance(text, str) else text)]
        out: list[str] = []
        i = 0
        while i < len(words):
            for source, target in self._synonyms:
                span = tuple(singular(w) for w in source)
                if tuple(words[i:i + len(span)]) == span:
                    out.extend(singular(w) for w in target)
                    i += len(span)
                    break
            else:
                out.append(words[i])
                i += 1
        return tuple(out)

    def content_words(self, text: str) -> list[str]:
        """``text``'s words without determiners and measures ("a can of the beer" is "beer")."""
        words = [w for w in words_of(text) if w not in DETERMINERS]
        while len(words) > 1 and singular(words[0]) in MEASURES:
            words = words[1:]
        return words

    def resolve(self, text: str, kinds: tuple[str, ...] | None = None) -> list[Thing]:
        """The things ``text`` names, of ``kinds`` when given: exact words, else a name it ends, else without its
        first word when that is no word of the map ("cold beer")."""
        words = self.content_words(text)
        while words:
            key = self.canonical(words)
            found = self._matching(key, kinds) or self._in_region(key, kinds)
            if found or self.canonical(words[:1])[0] in self.map_words or words[0] in FUNCTION_WORDS:
                return found  # "kitchen cupboard" is no cupboard elsewhere: a word of the map is never dropped
            words = words[1:]
        return []

    def _matching(self, key: tuple[str, ...], kinds: tuple[str, ...] | None) -> list[Thing]:
        def wanted(things):
            return [t for t in things if kinds is None or t.kind in kinds]

        exact = wanted(self.entries.get(key, ()))
        if exact:
            return exact
        found: list[Thing] = []
        for words, things in self.entries.items():
            if len(words) > len(key) and words[-len(key):] == key:
                found.extend(t for t in wanted(things) if t not in found)
        return found

    def _in_region(self, key: tuple[str, ...], kinds: tuple[str, ...] | None) -> list[Thing]:
        """"kitchen cupboard": the cupboards of the kitchen (a region's words, then a thing's)."""
        for cut in range(1, len(key)):
            regions = [t for t in self.entries.get(key[:cut], ()) if t.kind == "region"]
            if len(regions) == 1:
                return [t for t in self._matching(key[cut:], kinds) if within(self.floorplan, t.region, regions[0].name)]
        return []

    def known_object(self, text: str) -> tuple[str, tuple[str, ...], bool] | None:
        """The knowledge base's object ``text`` names: its words, usual places, and whether ``text`` said just
        that ("the red umbrella" is an umbrella, but not said exactly: which one is unknown); else None."""
        words = self.content_words(text)
        exact = True
        while words:
            key = self.canonical(words)
            if key in self.known_objects:
                return self._object_words[key], self.known_objects[key], exact
            if words[0] in FUNCTION_WORDS:
                return None
            words, exact = words[1:], False
        return None


def within(floorplan: Floorplan, region: str | None, place: str) -> bool:
    """Whether ``region`` is ``place`` or nested in it (the fridge area is within the kitchen)."""
    while region is not None:
        if region == place:
            return True
        region = floorplan.region(region).parent
    return False


def _nearest_region(plan: Floorplan, polygon) -> str | None:
    """The region a piece of furniture overlaps most (it may stand against a wall, off every region)."""
    best = max(plan.regions, key=lambda r: r.polygon.intersection(polygon).area, default=None)
    return best.name if best is not None and best.polygon.intersection(polygon).area > 0 else None
