"""LTLMoP's structured English, read as LTLMoP reads it, into formulas semplan can write.

LTLMoP (VerifiableRobotics/LTLMoP, ``parseEnglishToLTL``) does not parse its
sentences with a grammar: it rewrites each line with regular expressions into
a JTLV formula string, and the meaning of a sentence is whatever that string
says. So does this module, step for step, so that an imported project keeps
LTLMoP's verdicts, quirks included (a bare condition reads the current state,
"you are not sensing a or b and ..." negates the whole body up to the next
phrase, a set/reset event reads robot propositions in the current state and
sensors in the next). The string is then parsed with JTLV's precedence into a
small tree (:class:`Node`) whose atoms know whether they read the current or
the next state; :mod:`semplan.importers.ltlmop` writes the tree in semplan's
language. Nothing here is LTLMoP's code: the rules were learnt from its
behaviour and written anew.

Names in the strings carry LTLMoP's prefixes: ``e.x`` a sensor, ``s.x`` a
robot proposition or a region piece.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from semplan.errors import Diagnostic, SemplanError, SourceSpan

#: a formula tree: ("var", name, reads_next), ("not", a), ("and", a, b, ...), ("or", a, b, ...),
#: ("imp", a, b), ("iff", a, b), ("const", bool), ("stay",) -- the robot stays in its region
Node = tuple

#: the phrases of a condition, in the order LTLMoP tries them: the past ones read the current state, the
#: present ones the next (outside goals), "start of"/"end of" an edge
_PAST = [
    "the robot was in", "the robot was not in", "you were in", "you were not in", "it was in", "it was not in",
    "was in", "was not in", "were in", "were not in",
    "the robot sensed", "the robot did not sense", "you sensed", "you did not sense", "it sensed", "it did not sense",
    "you were sensing", "you were not sensing", "sensed", "did not sense",
    "the robot activated", "the robot did not activate", "you activated", "you did not activate", "it activated",
    "it did not activate", "activated", "did not activate", "you were activating", "you were not activating",
]
_PRESENT = [
    "the robot is in", "the robot is not in", "you are in", "you are not in", "it is in", "it is not in",
    "is in", "is not in", "are in", "are not in",
    "the robot is sensing", "the robot is not sensing", "you are sensing", "you are not sensing", "it is sensing",
    "it is not sensing", "are sensing", "are not sensing", "is sensing", "is not sensing",
    "the robot is activating", "the robot is not activating", "you are activating", "you are not activating",
    "it is activating", "it is not activating", "are activating", "are not activating", "is activating",
    "is not activating",
]
_RISE = ["start of", "beginning of"]
_FALL = ["end of"]
#: LTLMoP tells a phrase from a body by a substring test on these joined lists, case and all
_PAST_TEXT, _PRESENT_TEXT = "|".join(_PAST), "|".join(_PRESENT)
_RISE_TEXT, _FALL_TEXT = "|".join(_RISE), "|".join(_FALL)
_PHRASE = re.compile("(" + "|".join(_PAST + _PRESENT + _RISE + _FALL) + ")", re.IGNORECASE)

_ENV_INIT = re.compile(r"^(environment|env) starts with", re.IGNORECASE)
_SYS_INIT = re.compile(r"^(robot |you |)starts?", re.IGNORECASE)
_IF_THEN = re.compile(r"if (?P<cond>.+) then (?P<req>.+)", re.IGNORECASE)
_UNLESS = re.compile(r"(?P<req>.+) unless (?P<cond>.+)", re.IGNORECASE)
_IFF = re.compile(r"(?P<req>.+) if and only if (?P<cond>.+)", re.IGNORECASE)
_LIVENESS = re.compile(r"^\s*(go to|visit|infinitely often do|infinitely often sense|infinitely often)", re.IGNORECASE)
_SAFETY = re.compile(r"^\s*(always|always do |do|always sense|sense)", re.IGNORECASE)
_STAY = re.compile(r"(stay there|stay)", re.IGNORECASE)
_AT_LEAST_ONCE = re.compile(r"(at least once)", re.IGNORECASE)
_AFTER_EACH_TIME = re.compile(r"after each time (?P<cond>.+),(?P<req>.+)", re.IGNORECASE)
_EVENT = re.compile(r"(?P<prop>[\w\.]+) is set on (?P<set>.+) and reset on (?P<reset>.+)", re.IGNORECASE)
_TOGGLE = re.compile(r"(?P<prop>[\w\.]+) is toggled (when|on) (?P<event>.+)", re.IGNORECASE)
_GROUP = re.compile(r"group (?P<name>[\w]+) (is|are) (?P<members>.+)", re.IGNORECASE)
_QUANTIFIER = re.compile(r"\b(?P<quantifier>all|any)\s+(?P<group>\w+)", re.IGNORECASE)
_TOKEN = re.compile(r"[\w\.]+")
PLACEHOLDER = "QUANTIFIER_PLACEHOLDER"
STAY = "STAY_THERE"


def logic_ops(text: str) -> str:
    """and/or/implies/iff/not as JTLV's operators."""
    for word, op in (("and", " & "), ("or", " | "), ("implies", " -> "), ("iff", " <-> "), ("not", " ! ")):
        text = re.sub(rf"\b{word}\b", op, text, flags=re.IGNORECASE)
    return text


def _next_of(prop: str, text: str) -> str:
    """Every occurrence of ``prop`` (a whole token) read in the next state, none twice."""
    return re.sub(rf"(?<![\w.])(next\({re.escape(prop)}\)|{re.escape(prop)})(?![\w.])", f"next({prop})", text)


@dataclass
class Formula:
    """One conjunct LTLMoP makes of a sentence: its part of the GR(1) formula and its text."""

    part: str  # EnvInit, SysInit, EnvTrans, SysTrans, EnvGoals, SysGoals
    text: str
    #: for SysInit: "region" (where the robot starts) or "props" (the robot's propositions)
    role: str = ""
    #: the sentence said "with false" (every proposition of its owner off)
    all_false: bool = False
    #: for a set/reset event: the memory, its set event and its reset event (None: reset on false), whose
    #: formulas ``text`` is the conjunction of
    event: tuple[str, str, str | None] | None = None
    #: for a toggle: the memory and its event, whose four formulas ``text`` is the conjunction of
    toggle: tuple[str, str] | None = None


class Untranslatable(Exception):
    """A sentence LTLMoP would refuse (or this importer cannot write); ``word`` is the text at fault, if known."""

    def __init__(self, message: str, word: str | None = None, hint: str | None = None):
        super().__init__(message)
        self.word, self.hint = word, hint


@dataclass
class Vocabulary:
    """The propositions of a project, with LTLMoP's prefixes."""

    sensors: list[str]
    robot_props: list[str]  # actions and customs
    regions: list[str]  # the region pieces
    groups: dict[str, list[str]] = field(default_factory=dict)

    @property
    def robot_all(self) -> list[str]:
        return self.regions + self.robot_props


def _known(tokens: list[str], allowed: list[str], what: str) -> None:
    for token in tokens:
        if token not in allowed:
            raise Untranslatable(f"'{_bare(token)}' is not {what}", _bare(token),
                                 "LTLMoP reads only the sensors, actions, customs and regions of the project here")


def _bare(token: str) -> str:
    return token[2:] if token[:2] in ("e.", "s.") else token


class SentenceReader:
    """Turns the lines of a Spec section into LTLMoP's formulas, one line at a time (groups carry over)."""

    def __init__(self, vocabulary: Vocabulary):
        self.vocab = vocabulary

    # -- one sentence ------------------------------------------------------------------------

    def read(self, line: str) -> list[Formula]:
        """The formulas of one line whose names already carry their prefixes; [] for a group definition."""
        vocab = self.vocab
        grouping = _GROUP.search(line)
        if not (grouping or _AFTER_EACH_TIME.search(line)):
            line = line.replace(",", " ")
        quantifier, quant_group = None, None
        found = _QUANTIFIER.search(line)
        if found:
            quant_group = found.group("group")
            if quant_group not in vocab.groups:
                raise Untranslatable(f"no group '{quant_group}' is defined before this line", quant_group,
                                     "define it first: 'Group NAME is a, b, c'")
            quantifier = found.group("quantifier").upper()
            line = _QUANTIFIER.sub(PLACEHOLDER, line)
        members = vocab.groups.get(quant_group, [])
        either = "(" + " | ".join(members) + ")" if members else "FALSE"
        both = "(" + " & ".join(members) + ")" if members else "FALSE"
        robot_all = vocab.robot_all + ([PLACEHOLDER] if quantifier else [])

        if grouping:
            names = [logic_ops(m) for m in re.split(r"\s*,\s*", grouping.group("members"))]
            names = [n for n in names if n != "empty"]
            vocab.groups[grouping.group("name")] = names
            if grouping.group("name").endswith("s"):
                vocab.groups[grouping.group("name")[:-1]] = names
            return []
        if _ENV_INIT.search(line):
            rest = _ENV_INIT.sub("", line)
            if not vocab.sensors:
                return []
            return [self._init("EnvInit", rest, vocab.sensors, "")]
        if _SYS_INIT.search(line):
            return self._sys_init(_SYS_INIT.sub("", line), quantifier, either, both)
        conditional = _IF_THEN.search(line) or _UNLESS.search(line) or _IFF.search(line)
        if conditional:
            kind = "IfThen" if _IF_THEN.search(line) else "Unless" if _UNLESS.search(line) else "IFF"
            return self._conditional(conditional.group("cond"), conditional.group("req"), kind, quantifier,
                                     members, either, both, robot_all)
        if _AFTER_EACH_TIME.search(line):
            raise Untranslatable("'after each time' sentences are not imported yet", "after each time",
                                 "write the memory it makes by hand: 'X is set on C and reset on R' and a goal")
        event = _EVENT.search(line)
        if event:
            prop, set_on, reset_on = self._event(event.group("prop"), event.group("set"), event.group("reset"), robot_all)
            set_on, reset_on = (self._quantified(t, quantifier, either, both) for t in (set_on, reset_on))
            rules = [f"((({set_on}) & !({reset_on})) -> next({prop}))", f"(({reset_on}) -> !next({prop}))",
                     f"((({prop}) & !({reset_on})) -> next({prop}))", f"((!({prop}) & !({set_on})) -> !next({prop}))"]
            return [Formula("SysTrans", "(" + " & ".join(rules) + ")",
                            event=(prop, set_on, None if reset_on == "FALSE" else reset_on))]
        toggle = _TOGGLE.search(line)
        if toggle:
            prop, event = self._toggle(toggle.group("prop"), toggle.group("event"), robot_all)
            event = self._quantified(event, quantifier, either, both)
            rules = [f"((({prop}) & ({event})) -> !next({prop}))", f"((!({prop}) & ({event})) -> next({prop}))",
                     f"((({prop}) & !({event})) -> next({prop}))", f"((!({prop}) & !({event})) -> !next({prop}))"]
            return [Formula("SysTrans", "(" + " & ".join(rules) + ")", toggle=(prop, event))]
        if _LIVENESS.search(line) and _STAY.search(line):
            goal = self._liveness(_LIVENESS.sub("", line).replace(" and stay there", ""), robot_all)
            if goal.part != "SysGoals":
                raise Untranslatable("'stay there' goes with a goal of the robot", "stay there")
            return [goal, Formula("SysTrans", f"({goal.text} -> {STAY})")]
        if _LIVENESS.search(line):
            goal = self._liveness(_LIVENESS.sub("", line), robot_all)
            if quantifier == "ANY":
                return [Formula(goal.part, goal.text.replace(PLACEHOLDER, either))]
            if quantifier == "ALL":
                return [Formula(goal.part, goal.text.replace(PLACEHOLDER, m)) for m in members]
            return [goal]
        if _SAFETY.search(line):
            rule = self._safety(_SAFETY.sub("", line), robot_all)
            if quantifier == "ANY":
                raise Untranslatable("LTLMoP takes no 'any' group in a safety rule", "any")
            if quantifier == "ALL":
                return [Formula(rule.part, rule.text.replace(f"next({PLACEHOLDER})", _nextify(m)).replace(PLACEHOLDER, m))
                        for m in members]
            return [rule]
        raise Untranslatable("this sentence is in no form LTLMoP knows", None,
                             "LTLMoP's forms: starts with, if/then, unless, if and only if, visit, always/do, "
                             "infinitely often, is set on/reset on, is toggled on, group")

    @staticmethod
    def _quantified(text: str, quantifier: str | None, either: str, both: str) -> str:
        if quantifier is None:
            return text
        group = either if quantifier == "ANY" else both
        return text.replace(f"next({PLACEHOLDER})", _nextify(group)).replace(PLACEHOLDER, group)

    # -- initial conditions ---------------------------------------------------------------

    @staticmethod
    def _init(part: str, sentence: str, allowed: list[str], role: str) -> Formula:
        if re.search("false", sentence, re.IGNORECASE):
            return Formula(part, " & ".join(f"!{p}" for p in allowed) or "TRUE", role, all_false=True)
        if re.search("true", sentence, re.IGNORECASE):
            return Formula(part, " & ".join(allowed) or "TRUE", role)
        text = logic_ops(sentence)
        _known(_TOKEN.findall(text), allowed, "one of the names this initial condition may use")
        return Formula(part, f"({text})", role)

    def _sys_init(self, rest: str, quantifier: str | None, either: str, both: str) -> list[Formula]:
        region_part, prop_part = "", ""
        both_parts = re.search("in (.+) with (.+)", rest)
        if both_parts:
            region_part, prop_part = both_parts.group(1), both_parts.group(2)
        elif " in " in rest:
            region_part = rest.replace(" in ", " ")
        elif " with " in rest:
            prop_part = rest.replace(" with ", " ")
        found = []
        if region_part:
            start = self._init("SysInit", region_part, self.vocab.regions + [PLACEHOLDER], "region")
            group = either if quantifier == "ANY" else both
            found.append(Formula("SysInit", start.text.replace(PLACEHOLDER, group), "region", start.all_false))
        if prop_part and self.vocab.robot_props:
            found.append(self._init("SysInit", prop_part, self.vocab.robot_props, "props"))
        return found

    # -- safety and goals ------------------------------------------------------------------

    def _safety(self, sentence: str, robot_all: list[str]) -> Formula:
        """An invariant: every name read in the next state; its owner is the first name's."""
        text = logic_ops(sentence)
        part = ""
        for token in _TOKEN.findall(text):
            _known([token], self.vocab.sensors + robot_all, "a sensor, action, custom or region")
            owner = "EnvTrans" if token in self.vocab.sensors else "SysTrans"
            if part and part != owner:
                raise Untranslatable("LTLMoP takes a safety rule about sensors or about the robot, not both",
                                     _bare(token), "split the sentence, or make it a condition: 'if ... then ...'")
            part = owner
            text = _next_of(token, text)
        return Formula(part or "SysTrans", f"({text})")

    def _liveness(self, sentence: str, robot_all: list[str]) -> Formula:
        """A goal, read in the current state; the first name says whose it is."""
        text = logic_ops(sentence)
        part = ""
        for token in _TOKEN.findall(text):
            _known([token], self.vocab.sensors + robot_all, "a sensor, action, custom or region")
            part = part or ("EnvGoals" if token in self.vocab.sensors else "SysGoals")
        return Formula(part or "SysGoals", f"({text})")

    def _conditional(self, cond: str, req: str, kind: str, quantifier: str | None, members: list[str],
                     either: str, both: str, robot_all: list[str]) -> list[Formula]:
        if PLACEHOLDER in cond:
            group = either if quantifier == "ANY" else both
            cond = cond.replace(f"next({PLACEHOLDER})", _nextify(group)).replace(PLACEHOLDER, group)
            quantifier = None
        found: list[Formula] = []
        if _LIVENESS.search(req):
            req = _LIVENESS.sub(" ", req)
            if _STAY.search(req):
                goal = self._liveness(req.replace(" and stay there", ""), robot_all)
                if goal.part != "SysGoals":
                    raise Untranslatable("'stay there' goes with a goal of the robot", "stay there")
                if kind == "IFF":
                    raise Untranslatable("LTLMoP takes no 'if and only if' with 'stay there'", "stay there")
                region = goal.text.replace(PLACEHOLDER, either if quantifier == "ANY" else both)
                condition = self._condition(cond, robot_all, "SysGoals")
                found.append(Formula("SysTrans", _combine(kind, condition, f"({region} -> {STAY})")))
            elif _AT_LEAST_ONCE.search(req):
                raise Untranslatable("'at least once' is not imported yet", "at least once",
                                     "write the memory by hand: 'X is set on C and reset on false' and a goal on X")
            else:
                goal = self._liveness(req, robot_all)
            requirement = goal
        elif _SAFETY.search(req):
            requirement = self._safety(_SAFETY.sub(" ", req), robot_all)
        elif _STAY.search(req):
            requirement = Formula("SysTrans", f"({STAY})")
        else:
            raise Untranslatable("LTLMoP cannot tell what this sentence requires", req.strip(),
                                 "start the requirement with do, always, visit, go to, infinitely often or stay there")
        if quantifier == "ANY":
            if "Trans" in requirement.part:
                raise Untranslatable("LTLMoP takes no 'any' group in a safety rule", "any")
            requirement = Formula(requirement.part, requirement.text.replace(PLACEHOLDER, either))
            targets = [requirement]
        elif quantifier == "ALL":
            targets = [Formula(requirement.part,
                               requirement.text.replace(f"next({PLACEHOLDER})", _nextify(m)).replace(PLACEHOLDER, m))
                       for m in members]
        else:
            targets = [requirement]
        for target in targets:
            condition = self._condition(cond, robot_all, target.part)
            found.append(Formula(target.part, _combine(kind, condition, target.text)))
        return found

    def _condition(self, condition: str, robot_all: list[str], part: str) -> str:
        """The condition of a conditional: each phrase says how the body after it reads (LTLMoP's parseCond)."""
        in_goal = part in ("EnvGoals", "SysGoals")
        negate, reads_next, edge = False, False, None
        text = ""
        for piece in _PHRASE.split(condition):
            if piece == "":
                continue
            if piece in _PRESENT_TEXT and not in_goal:
                reads_next, negate, edge = True, "not" in piece, None
            elif piece in _PAST_TEXT or piece in _PRESENT_TEXT:
                reads_next, negate, edge = False, "not" in piece, None
            elif piece in _RISE_TEXT:
                reads_next, negate, edge = False, False, "rise"
            elif piece in _FALL_TEXT:
                reads_next, negate, edge = False, False, "fall"
            else:
                body = ("!(" if negate else "(") + piece
                split = re.split(r" (or|and)\s*$", body)
                body = split[0] + " ) " + split[1] + " " if len(split) == 3 else split[0] + " ) "
                body = logic_ops(body)
                tokens = _TOKEN.findall(body)
                _known(tokens, self.vocab.sensors + robot_all, "a sensor, action, custom or region")
                if edge is not None:
                    if len(tokens) != 1:
                        raise Untranslatable("'start of' and 'end of' take one proposition", piece.strip())
                    if in_goal:
                        raise Untranslatable("LTLMoP takes no 'start of' or 'end of' in a goal", piece.strip())
                    prop = tokens[0]
                    if prop in robot_all and part == "EnvTrans":
                        raise Untranslatable(f"'{_bare(prop)}' is the robot's: no edge of it in an assumption", _bare(prop))
                    edge_text = f"!({prop}) & next({prop})" if edge == "rise" else f"({prop}) & !next({prop})"
                    body = re.sub(rf"(?<![\w.]){re.escape(prop)}(?![\w.])", edge_text, body)
                elif reads_next:
                    for prop in dict.fromkeys(tokens):
                        if prop in robot_all and part == "EnvTrans":
                            continue  # LTLMoP warns and reads the robot's current state
                        body = _next_of(prop, body)
                text += body
        return f"({text})"

    # -- memories -------------------------------------------------------------------------------

    def _event(self, prop: str, set_on: str, reset_on: str, robot_all: list[str]) -> tuple[str, str, str]:
        """``prop is set on S and reset on R``: sensors in S and R read the next state, the robot's the current."""
        set_on, reset_on = logic_ops(set_on), logic_ops(reset_on)

        def timed(text: str) -> str:
            for token in dict.fromkeys(_TOKEN.findall(text)):
                _known([token], self.vocab.sensors + robot_all, "a sensor, action, custom or region")
                if token not in robot_all:
                    text = _next_of(token, text)
            return text

        set_on = timed(set_on)
        reset_on = "FALSE" if reset_on.strip().upper() == "FALSE" else timed(reset_on)
        self._memory(prop)
        return prop, set_on, reset_on

    def _toggle(self, prop: str, event: str, robot_all: list[str]) -> tuple[str, str]:
        event = self._condition(event, robot_all, "SysTrans")
        self._memory(prop)
        return prop, event

    def _memory(self, prop: str) -> None:
        if prop in self.vocab.sensors:
            raise Untranslatable(f"'{_bare(prop)}' is a sensor: only the robot's propositions are set and reset", _bare(prop))
        if prop not in self.vocab.robot_all:
            raise Untranslatable(f"'{_bare(prop)}' is not an action or custom proposition", _bare(prop),
                                 "declare it under Customs")


def _nextify(text: str) -> str:
    inner = re.fullmatch(r"\s*\((.*)\)\s*", text)
    if inner:
        return f"( {_nextify(inner.group(1))} )"
    parts = re.fullmatch(r"(.*) (or|and|\||&) (.*)", text)
    if parts:
        return f"{_nextify(parts.group(1))} {parts.group(2)} {_nextify(parts.group(3))}"
    return f" next({text}) "


def _combine(kind: str, condition: str, requirement: str) -> str:
    if kind == "IfThen":
        return f"({condition} -> {requirement})"
    if kind == "Unless":
        return f"({requirement} | {condition})"
    return f"({condition} <-> {requirement})"


# -- JTLV's formula strings as trees ---------------------------------------------------------

_LEX = re.compile(r"\s*(\[\]<>|\[\]|<->|->|!|&|\||\(|\)|=|[A-Za-z_][\w.$]*)")


def parse_jtlv(text: str) -> Node:
    """A formula string (``!``, ``&``, ``|``, ``->``, ``<->``, ``next(...)``, TRUE/FALSE) as a tree.

    Precedence is SMV's, which JTLV reads: ``!`` binds tightest, then ``&``, ``|``, ``<->``, and ``->``
    loosest (to the right). Temporal prefixes (``[]``, ``[]<>``) must have been taken off.
    """
    tokens, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        match = _LEX.match(text, pos)
        if not match:
            raise Untranslatable(f"cannot read the formula at '{text[pos:pos + 20].strip()}'", text[pos:].strip()[:20] or None)
        tokens.append(match.group(1))
        pos = match.end()
    reader = _Parser(tokens)
    node = reader.implication(False)
    if reader.pos != len(tokens):
        raise Untranslatable(f"unexpected '{tokens[reader.pos]}' in a formula", tokens[reader.pos])
    return node


class _Parser:
    def __init__(self, tokens: list[str]):
        self.tokens, self.pos = tokens, 0

    def peek(self) -> str | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def take(self, expected: str | None = None) -> str:
        token = self.peek()
        if token is None or (expected is not None and token != expected):
            raise Untranslatable(f"expected '{expected}' in a formula" if expected else "the formula ends too soon", token)
        self.pos += 1
        return token

    def implication(self, nxt: bool) -> Node:
        left = self.equivalence(nxt)
        if self.peek() == "->":
            self.take()
            return ("imp", left, self.implication(nxt))
        return left

    def equivalence(self, nxt: bool) -> Node:
        left = self.disjunction(nxt)
        while self.peek() in ("<->", "="):  # '=' between booleans, as LTLMoP's LTL files write it
            self.take()
            left = ("iff", left, self.disjunction(nxt))
        return left

    def disjunction(self, nxt: bool) -> Node:
        items = [self.conjunction(nxt)]
        while self.peek() == "|":
            self.take()
            items.append(self.conjunction(nxt))
        return items[0] if len(items) == 1 else ("or", *items)

    def conjunction(self, nxt: bool) -> Node:
        items = [self.unary(nxt)]
        while self.peek() == "&":
            self.take()
            items.append(self.unary(nxt))
        return items[0] if len(items) == 1 else ("and", *items)

    def unary(self, nxt: bool) -> Node:
        token = self.take()
        if token == "!":
            return ("not", self.unary(nxt))
        if token == "(":
            inner = self.implication(nxt)
            self.take(")")
            return inner
        if token == "next":
            if nxt:
                raise Untranslatable("next inside next", "next")
            self.take("(")
            inner = self.implication(True)
            self.take(")")
            return inner
        if token in ("TRUE", "FALSE"):
            return ("const", token == "TRUE")
        if token == STAY:
            return ("stay",)
        if token in ("[]", "[]<>", "->", "<->", "&", "|", ")", "="):
            raise Untranslatable(f"unexpected '{token}' in a formula", token)
        return ("var", token, nxt)


def error_at(path: str, line: int, source_line: str, failure: Untranslatable) -> SemplanError:
    """The failure as a diagnostic at the offending word of the original line (or under the whole sentence)."""
    stripped = source_line.lstrip()
    start, width = len(source_line) - len(stripped) + 1, len(stripped.rstrip())
    if failure.word:
        found = re.search(rf"(?<![\w.]){re.escape(failure.word.strip())}(?![\w.])", source_line, re.IGNORECASE)
        if found:
            start, width = found.start() + 1, found.end() - found.start()
    span = SourceSpan(path, line, start, line, start + max(width, 1))
    return SemplanError(Diagnostic(f"cannot import this sentence: {failure}", span, hint=failure.hint))
