"""The syntax tree of a ``.spec`` file, every node with the span of its text.

The parser builds it; the compiler, a formatter and the language server read
it. It records what the user wrote, not yet what it means: names are not
resolved and ``each``/``any`` groups are not expanded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semplan.errors import SourceSpan


@dataclass(frozen=True)
class Name:
    text: str
    span: SourceSpan


# ---- formulas -----------------------------------------------------------


@dataclass(frozen=True)
class Member:
    """Doors, containers or objects of the map taken one at a time.

    ``kind`` is each (one clause per member), any (the disjunction over the
    members), all (their conjunction: ``all doors are closed``) or its (an
    attribute of the member of the rule's each-group: ``its container``,
    ``its region``). ``what`` is door, container or object
    (None for its); ``within`` restricts the group to a region or container
    (``each object in kitchen``); ``attribute`` is the word after ``its``.
    """

    kind: str
    what: str | None
    span: SourceSpan
    within: Name | None = None
    attribute: Name | None = None

    @property
    def is_each(self) -> bool:
        return self.kind == "each"


#: where a door, container or object is named: a name (maybe the placeholder "it") or a member group
Thing = Name | Member


@dataclass(frozen=True)
class Group:
    """A set of regions: ``kind`` is name, any_room, any_region, any_of, each_room, each_of, its, or a locative
    from the map's geometry: between (two names), within (``distance`` metres of a name) or near.

    A name in ``names`` may be a named group (``group corners is a, b``), which stands for its regions.
    """

    kind: str
    names: tuple[Name, ...]
    span: SourceSpan
    distance: float | None = None

    @property
    def is_each(self) -> bool:
        return self.kind.startswith("each")


@dataclass(frozen=True)
class BoolLit:
    value: bool
    span: SourceSpan


@dataclass(frozen=True)
class Ref:
    """A bare name: a boolean variable (sensor, memory, one-word action, user variable)."""

    name: Name

    @property
    def span(self) -> SourceSpan:
        return self.name.span


@dataclass(frozen=True)
class ActionRef:
    """``grab beer`` / ``the robot grabs beer``: the verb as written (maybe inflected).

    ``place`` is where a two-place action puts its target: ``put towel in laundry_basket``.
    """

    verb: Name
    target: Thing | None
    span: SourceSpan
    place: Name | None = None


@dataclass(frozen=True)
class OpenState:
    """``fridge_door is open`` / ``is closed`` / ``is not open`` / ``is not closed``.

    ``state`` is the word as written and ``negated`` whether ``not``
    came before it, so that ``mode is open`` on an enumeration with a value
    ``open`` can still be read as a comparison.
    """

    thing: Thing
    is_open: bool
    span: SourceSpan
    state: Name | None = None
    negated: bool = False


@dataclass(frozen=True)
class IsIn:
    """``towel is in laundry_basket`` (``negated``: ``is not in``): where an object lies."""

    thing: Thing
    place: Name
    negated: bool
    span: SourceSpan


@dataclass(frozen=True)
class NextTo:
    """``next to fridge_door``: in a region from which the robot can reach the thing."""

    thing: Thing
    span: SourceSpan


@dataclass(frozen=True)
class MovesThrough:
    """``moves through bedroom_door``: from one side of the door to the other, either way."""

    door: Thing
    span: SourceSpan


@dataclass(frozen=True)
class Number:
    value: int
    span: SourceSpan


@dataclass(frozen=True)
class Comparison:
    """``mode is idle``, ``battery >= 3``; ``op`` is one of ``== != < <= > >=``."""

    var: Name
    op: str
    value: Name | Number
    span: SourceSpan


@dataclass(frozen=True)
class InRegion:
    """``in R``: the robot is in a region of R or in an area nested in one; ``exact``: not in the nested ones."""

    group: Group
    span: SourceSpan
    exact: bool = False


@dataclass(frozen=True)
class Moves:
    """``moves from A to B`` (either end may be missing, not both)."""

    origin: Group | None
    destination: Group | None
    span: SourceSpan


@dataclass(frozen=True)
class Unary:
    """``op`` is not, next, was (the previous step: ``was``, ``did``, ``previously``), rising (``start of``),
    falling (``end of``), always, eventually or persistence (eventually always)."""

    op: str
    arg: "Formula"
    span: SourceSpan


@dataclass(frozen=True)
class Stay:
    """``stay there``: the robot is in the next step where it is now."""

    span: SourceSpan


@dataclass(frozen=True)
class LtlText:
    """The formula of an ``ltl "..."`` rule as written; ``span`` is the quoted string's."""

    text: str
    span: SourceSpan


@dataclass(frozen=True)
class Nary:
    """``op`` is and, or."""

    op: str
    args: tuple["Formula", ...]
    span: SourceSpan


@dataclass(frozen=True)
class Binary:
    """``op`` is implies, iff or until."""

    op: str
    left: "Formula"
    right: "Formula"
    span: SourceSpan


Formula = (
    BoolLit | Ref | ActionRef | OpenState | IsIn | NextTo | Comparison | InRegion | Moves | MovesThrough | Stay | Unary
    | Nary | Binary
)


# ---- statements ---------------------------------------------------------


@dataclass(frozen=True)
class MapDecl:
    path: str
    span: SourceSpan


@dataclass(frozen=True)
class IncludeDecl:
    path: str
    span: SourceSpan


@dataclass(frozen=True)
class TimingDecl:
    """``timing: ltlmop``: how the present tense of the rules in this file reads (docs/language.md, "Timing")."""

    timing: Name
    span: SourceSpan


@dataclass(frozen=True)
class NamesDecl:
    """``sensor a, b`` / ``memory m`` / ``regions r1, r2``; ``kind`` is sensor, memory or region."""

    kind: str
    names: tuple[Name, ...]
    span: SourceSpan


@dataclass(frozen=True)
class ActionItem:
    """``grab beer``; ``put towel in laundry_basket`` (``place``); ``open each door`` (``member``)."""

    verb: Name
    target: Name | None
    span: SourceSpan
    place: Name | None = None
    member: Member | None = None


@dataclass(frozen=True)
class ActionDecl:
    items: tuple[ActionItem, ...]
    span: SourceSpan


@dataclass(frozen=True)
class IntRange:
    low: int
    high: int
    span: SourceSpan


@dataclass(frozen=True)
class VariableDecl:
    """``robot variable mode: idle, busy`` (owner sys) / ``environment variable b: 0..5`` (env)."""

    owner: str
    name: Name
    #: None for a boolean, an IntRange, or the enumeration's value names
    domain: IntRange | tuple[Name, ...] | None
    span: SourceSpan


@dataclass(frozen=True)
class DoorDecl:
    name: Name
    between: tuple[Name, Name]
    span: SourceSpan


@dataclass(frozen=True)
class ContainerDecl:
    name: Name
    region: Name
    span: SourceSpan


@dataclass(frozen=True)
class ObjectDecl:
    name: Name
    location: Name
    span: SourceSpan


@dataclass(frozen=True)
class ConnectsDecl:
    """``hallway connects to kitchen, bedroom``: open passages between declared regions."""

    region: Name
    neighbours: tuple[Name, ...]
    span: SourceSpan


@dataclass(frozen=True)
class GroupDecl:
    """``group corners is a, b, c``: a name for a set of regions, usable wherever a region group goes."""

    name: Name
    members: tuple[Name, ...]
    span: SourceSpan


@dataclass(frozen=True)
class StartRule:
    """``the robot starts in R [with false]`` / ``starts anywhere`` / ``the environment starts with false``.

    ``owner`` is sys or env; ``group`` the regions the robot may start in (None: none given, or ``anywhere``);
    ``with_false``: every action and memory (env: every sensor) is off in the first state.
    """

    owner: str
    group: Group | None
    span: SourceSpan
    text: str = ""
    anywhere: bool = False
    with_false: bool = False


@dataclass(frozen=True)
class Rule:
    """A rule with a meaning in GR(1).

    ``form`` says which sentence was used and fixes the meaning of ``parts``
    (docs/language.md): always (P), never (X[, C unless]), avoid (group in an
    InRegion), do (P), if (C, P), after (A, P), often (P), response (C, P),
    visit (InRegion[, Stay]: ``visit R and stay there``), patrol (InRegion with an each-group), when (C, P),
    initially (P), eventually (P), persistence (P), set (memory Ref, set event[, reset event]),
    toggle (memory Ref, event), ltl (LtlText).
    ``assumed`` is set by a leading ``assume``.
    """

    form: str
    parts: tuple[Formula, ...]
    span: SourceSpan
    text: str = ""
    assumed: bool = False


Statement = (
    MapDecl | IncludeDecl | TimingDecl | NamesDecl | ActionDecl | VariableDecl | DoorDecl | ContainerDecl | ObjectDecl
    | ConnectsDecl | GroupDecl | StartRule | Rule
)


@dataclass
class SpecAST:
    file: str
    statements: list[Statement]
    text: str = field(default="", repr=False)
