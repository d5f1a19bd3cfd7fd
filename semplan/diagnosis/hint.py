"""The environment's trick in a play-out, and an assumption that rules it out, checked by the solver.

The play (:mod:`semplan.diagnosis.playout`) records each answer of the
environment that kept a trying robot from getting closer to its goal, with the
inputs that would have let it closer. The part of the play the environment
repeats forever is its trick: an input it holds against the robot (a door it
keeps closed) or one it flips whenever the robot could use it (a towel it
moves out of the room the robot is in).

A hint is an assumption the user could add, in the spec's words: that the
robot's action on the thing works (``after the robot opens bedroom_door,
bedroom_door is open``) or works if the robot keeps trying (``infinitely
often, if the robot grabs beer, has_beer``), that the input is sometimes as
the robot needs it (``assume infinitely often bedroom_door is open``), or that
it stays so once it is (``assume if towel is in bathroom then next towel is in
bathroom``). Each sentence is appended to the spec's text and compiled, and
the solver decides the whole spec with it; only sentences that compile to
assumptions alone and make the spec realizable, and not vacuously, are
offered. A trick that needs several lines (two doors) gets them one by one:
the spec with the first is explained again.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import SemplanError
from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec, Variable
from semplan.diagnosis.playout import Play, effect_of, input_words, literal_words
from semplan.diagnosis.rules import ENV_PARTS, ROBOT_PARTS, RuleGame

#: sentences compiled and solved at most for one trick (each is one compile and one or two solver runs)
MAX_TRIED = 6
#: lines one hint may add: past the first, each is found by explaining the spec with the lines before it again
MAX_LINES = 3
#: verbs whose effect a house rule states as immediate (``after the robot opens d, d is open``); the others
#: (a grab) get the response form, which lets them fail now and then
IMMEDIATE = ("open", "close", "put")


@dataclass
class Hint:
    """What the environment does against the robot (``trick``) and the lines that stop it, if they were found."""

    trick: str | None
    #: assumptions in the spec's words that together make the spec realizable (checked); empty when none was found
    sentences: list[str] = field(default_factory=list)
    #: sentences compiled and solved to find them
    tried: int = 0

    def text(self) -> str:
        if not self.sentences and not self.tried:
            return self.trick
        if not self.sentences:
            return f"{self.trick}; none of the {self.tried} assumptions tried against it makes the spec realizable"
        if len(self.sentences) == 1:
            return (f"{self.trick}; an assumption rules this out, e.g. add the line '{self.sentences[0]}' "
                    "(checked: with it the spec is realizable)")
        lines = ", then ".join(f"'{s}'" for s in self.sentences)
        return (f"{self.trick}; assumptions rule this out, e.g. add the lines {lines} (the later ones for the tricks "
                "the environment turns to next; checked: with them all the spec is realizable)")

    def to_json(self) -> dict:
        return {"trick": self.trick, "sentences": list(self.sentences), "tried": self.tried}


def spec_words(v: Variable, value: Value) -> str:
    """One input's value as a rule writes it: ``bedroom_door is open``, ``towel is not in bathroom``, ``not alarm``."""
    if v.role == "openable":
        return f"{v.target} is {'open' if value else 'closed'}"
    if v.role == "placement" and v.target:
        thing, _, place = v.target.partition(" in ")
        return f"{thing} is {'in' if value else 'not in'} {place}"
    if v.is_bool:
        return v.name if value else f"not {v.name}"
    return f"{v.name} is {value}"


def kept_words(v: Variable, value: Value) -> str:
    """What an input is kept at: ``bedroom_door closed``, ``towel out of bathroom``, ``button false``."""
    if v.role == "placement" and v.target and not value:
        thing, _, place = v.target.partition(" in ")
        return f"{thing} out of {place}"
    if v.role in ("openable", "placement") or not v.is_bool:
        return literal_words(v, value)
    return f"{v.name} {'true' if value else 'false'}"


def third_person(verb: str) -> str:
    """``open`` -> ``opens``, ``push`` -> ``pushes``, ``carry`` -> ``carries`` (the compiler reads all of them)."""
    if verb.endswith(("s", "sh", "ch", "x", "z")):
        return verb + "es"
    if verb.endswith("y") and verb[-2:-1] not in "aeiou":
        return verb[:-1] + "ies"
    return verb + "s"


@dataclass(frozen=True)
class _Against:
    """An input the environment answered against the robot in the repeated part of the play."""

    variable: Variable
    answered: Value
    wanted: Value
    #: the input kept one value through the whole repeated part
    held: bool
    #: the robot's action on the same thing taken in the repeated part (``open bedroom_door``), else one it takes
    #: at every step of it (``grab parcel`` while ``has_parcel`` stays false), if any
    tried: Variable | None


def _against(spec: GR1Spec, play: Play) -> list[_Against]:
    found: dict[str, _Against] = {}
    repeated = list(play.repeated())
    states = play.states[repeated[0]:] if repeated else []
    actions = [a for a in spec.outputs if a.role == "action" and a.verb and any(s[a.name] for s in states)]
    always = next((a for a in actions if all(s[a.name] for s in states)), None)
    for k in repeated:
        blocked = play.blocked[k]
        if blocked is None:
            continue
        for name, wanted in blocked.wanted:
            if name in found:
                continue
            v = spec.variable(name)
            held = len({s[name] for s in states}) == 1
            tried = next((a for a in actions if effect_of(a, v) is not None), always)
            found[name] = _Against(v, play.answers[k][name], wanted, held, tried)
    return list(found.values())


def _trick(play: Play, against: list[_Against]) -> str | None:
    if not against:
        return None
    parts = []
    for a in against:
        if a.held:
            text = f"it keeps {kept_words(a.variable, a.answered)}"
            if a.tried is not None:
                text += f", even while the robot {_does(a.tried)}"
        else:
            text = (f"it answers {literal_words(a.variable, a.answered)} whenever "
                    f"{literal_words(a.variable, a.wanted)} would bring the robot closer")
        parts.append(text)
    repeated = "forever" if play.end == "loop" else "at every step shown"
    return f"the environment's trick, {repeated}: {'; '.join(parts)}"


def _does(action: Variable) -> str:
    """``opens bedroom_door``, ``puts parcel in out_tray``, ``radios`` (an action of no target)."""
    return third_person(action.verb) if action.target is None else f"{third_person(action.verb)} {action.target}"


def _sentences(spec: GR1Spec, against: list[_Against]) -> list[str]:
    """Candidate assumptions, the most specific first: the robot's action works at once, or if it keeps trying;
    the input comes now and then (alone, then all of them at once); it stays once it is so."""
    actions, responses, comes, stays = [], [], [], []
    for a in against:
        wanted = spec_words(a.variable, a.wanted)
        meant = [action for action in spec.outputs if effect_of(action, a.variable) == a.wanted]
        for action in meant:
            if action.verb in IMMEDIATE:
                actions.append(f"after the robot {_does(action)}, {wanted}")
            if action.verb in IMMEDIATE and a.variable.role == "openable":  # the house rule, for every member at once
                state = "open" if a.wanted else "closed"
                actions += [f"after the robot {third_person(action.verb)} each {kind}, it is {state}"
                            for kind in ("door", "container")]
        for action in ([a.tried] if a.tried is not None else []) + meant:
            responses.append(f"infinitely often, if the robot {_does(action)}, {wanted}")
        comes.append(f"assume infinitely often {wanted}")
        if not a.held:
            stays.append(f"assume if {wanted} then next {wanted}")
    if len(against) > 1:
        comes.append(f"assume infinitely often ({' and '.join(spec_words(a.variable, a.wanted) for a in against)})")
    return list(dict.fromkeys(actions + responses + comes + stays))


def _stuck_sentences(spec: GR1Spec, play: Play) -> list[str]:
    """For a robot left without a safe move: that the environment never gives the fatal answer."""
    last = play.states[-1]
    return [f"assume never {spec_words(v, play.answers[-1][v.name])}"
            for v in spec.inputs if play.answers[-1][v.name] != last[v.name]]


def _initial_sentences(spec: GR1Spec, play: Play) -> list[str]:
    """For a start no robot start fits: that the environment does not start so."""
    start = play.answers[0]
    return [f"initially {spec_words(v, not start[v.name] if v.is_bool else start[v.name])}"
            for v in spec.inputs if v.is_bool]


def _source_text(spec: GR1Spec, sources: Mapping[str, str] | None) -> tuple[str, str] | None:
    """(file name, text) of the spec's main file, from an editor buffer or the disk; None for slugsin."""
    spec_file = spec.metadata.get("spec_file")
    if not spec_file or spec_file.startswith("<") or Path(spec_file).suffix != ".spec":
        return None
    for name, text in (sources or {}).items():
        if Path(name).resolve() == Path(spec_file):
            return name, text
    from semplan.spec.parser import read_source

    try:
        return spec_file, read_source(spec_file)
    except SemplanError:
        return None


def extended_with(spec: GR1Spec, source: tuple[str, str], sentence: str) -> tuple[GR1Spec, str] | None:
    """The spec with ``sentence`` as the last line of its file, and that text; None unless it compiles and the
    sentence became assumptions only."""
    from semplan.spec import compile_text

    name, text = source
    body = text.rstrip("\n")
    line = body.count("\n") + 2
    extended_text = body + "\n" + sentence + "\n"
    try:
        extended = compile_text(extended_text, name, spec.metadata.get("map"))
    except SemplanError:
        return None
    added = {part for part in ENV_PARTS + ROBOT_PARTS for c in extended.part(part)
             if c.origin is not None and c.origin.line == line and Path(c.origin.file).resolve() == Path(name).resolve()}
    if not added or not added <= set(ENV_PARTS):
        return None
    return extended, extended_text


def _assumptions(spec: GR1Spec) -> int:
    return sum(len(spec.part(part)) for part in ENV_PARTS)


def verdict(spec: GR1Spec, semantics: str) -> str:
    """``realizable``, ``vacuous`` (realizable only because the robot can make the environment break its
    assumptions) or ``unrealizable``."""
    game = RuleGame(spec, semantics)
    if not game.realizable():
        return "unrealizable"
    return "vacuous" if game.realizable(goals_false=True) else "realizable"


def hint_for(spec: GR1Spec, play: Play, semantics: str = "default",
             sources: Mapping[str, str] | None = None, lines: int = MAX_LINES) -> Hint | None:
    """The trick of ``play`` and up to ``lines`` assumptions that together make ``spec`` realizable, or None.

    The candidates for the trick are tried in order; the first that makes the
    spec realizable is the hint. When none does, of those that leave it
    unrealizable the one that adds the most assumption clauses (every door
    rather than one) is kept, the spec with it is explained again,
    and the hint for the trick the environment turns to then is added
    (``explain`` with ``hint_lines`` one less). None when there is nothing to
    say: the robot's own rules keep it from its goal (no assumption helps) or
    the play shows no answer against it.
    """
    if play.end == "initial":
        trick = f"the environment may start with {input_words(spec, play.answers[0])}"
        candidates = _initial_sentences(spec, play)
    elif play.end == "stuck":
        last = play.states[-1]
        answer = [literal_words(v, play.answers[-1][v.name]) for v in spec.inputs
                  if play.answers[-1][v.name] != last[v.name]]
        trick = (f"the environment's trick: it answers {', '.join(answer) or 'as before'}, after which no move "
                 "of the robot satisfies its safety rules")
        candidates = _stuck_sentences(spec, play)
    else:
        if not play.reachable:
            return None
        against = _against(spec, play)
        trick, candidates = _trick(play, against), _sentences(spec, against)
        if trick is None:
            return None
    source = _source_text(spec, sources)
    hint = Hint(trick)
    if source is None or lines < 1:
        return hint
    steps = []  # (clauses added, sentence, spec, text) of the sentences that leave the spec unrealizable
    for sentence in candidates[:MAX_TRIED]:
        hint.tried += 1
        extended = extended_with(spec, source, sentence)
        if extended is None:
            continue
        answer = verdict(extended[0], semantics)
        if answer == "realizable":
            hint.sentences = [sentence]
            return hint
        if answer == "unrealizable":
            steps.append((_assumptions(extended[0]) - _assumptions(spec), sentence, *extended))
    if steps and lines > 1:
        from semplan.diagnosis.explain import explain

        # the sentence that assumes the most (one door, or every door at once) goes on first
        _, sentence, extended, text = max(steps, key=lambda step: step[0])
        deeper = explain(extended, semantics, sources={source[0]: text}, hint_lines=lines - 1).hint
        if deeper is not None:
            hint.tried += deeper.tried
            if deeper.sentences:
                hint.sentences = [sentence] + deeper.sentences
    return hint
