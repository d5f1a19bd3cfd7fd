"""The request grammar: the forms a household request may take, in one table (:data:`FORMS`).

A request is read in four passes, each a short list of patterns here:

1. politeness and contractions go ("could you please", "I'd like you to", "thanks");
2. it splits into steps at sequence words ("then", "and then", "after that", a full stop);
3. each step loses its condition ("when the door bell rings, ...", "... if the bathroom is busy",
   "at night, ..."), and splits at an "and" (or a comma) that starts another verb;
4. each piece is matched against :data:`FORMS`, which names the phrases it holds
   (objects, places, where from, where to).

docs/tasks.md lists the forms; a test checks that every form there parses.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

#: contractions and spellings read as their long forms first
CONTRACTIONS = (
    (r"\bi'd\b", "i would"), (r"\bi'm\b", "i am"), (r"\bdon't\b", "do not"), (r"\bdoesn't\b", "does not"),
    (r"\bcan't\b", "cannot"), (r"\bwon't\b", "will not"), (r"\bit's\b", "it is"), (r"\bthere's\b", "there is"),
    (r"\bsomeone's\b", "someone is"), (r"\blet's\b", "let us"), (r"\bdidn't\b", "did not"), (r"\bisn't\b", "is not"),
    (r"\baren't\b", "are not"), (r"\bi've\b", "i have"), (r"\byou're\b", "you are"), (r"\bwhat's\b", "what is"),
    (r"\bdo not ever\b", "never"), (r"\bdon t\b", "do not"),
)
#: ways of saying a constraint inside another step, rewritten as a step of their own ("... and never go into X")
REWRITES = (
    (r",?\s+without\s+(?:ever\s+)?(?:going|entering|passing|driving|walking|moving|setting foot)"
     r"(?:\s+(?:into|through|in|via|by|inside|onto))?\s+", " and never go into "),
    (r",?\s+(?:and\s+)?(?:but\s+)?(?:do not|never)\s+(?:go|pass|drive)\s+through\s+", " and never go into "),
    (r",?\s+avoiding\s+", " and never go into "),
)
#: a step the robot must not do while a condition holds: "vacuum the living room, but not while someone is in it"
UNLESS_AFTER = re.compile(r"^(?P<body>.+?)\s*,?\s+(?:but\s+)?(?:(?:not|never|except)\s+(?:while|when|if|whenever)|unless)\s+"
                          r"(?P<cond>.+)$")
#: politeness at the start of a request or a step, tried again after each removal
POLITE_START = re.compile(
    r"^(?:please|pls|kindly|hey|hi|hello|ok|okay|so|now|also|and|robot|hey robot|first|first of all|next|"
    r"(?:could|can|would|will) you(?: please| kindly)?(?: go and)?(?: be so kind as to)?|"
    r"(?:could|can|would|will) you be so kind as to|"
    r"i (?:would|should) like you to|i would love (?:it if you could|you to)|i want you to|i need you to|"
    r"i would appreciate it if you could|i would be grateful if you could|would you mind|"
    r"(?:do|would) you mind|it would be great if you could|you should|you must|you need to|please do|"
    r"make sure (?:you|to)|remember to|be sure to|try to|go ahead and|just|quickly|"
    r"go and|go ahead)\b[ ,]*"
)
POLITE_END = re.compile(
    r"[ ,]*\b(?:please|pls|thanks|thank you(?: very much| so much)?|thx|for me please|for me|for us|if you can|if you could|"
    r"if possible|when you can|right now|now|asap|quickly|for a moment|cheers|ok|okay)$"
)
#: where a request moves on to its next step
SEQUENCE = re.compile(
    r"\s*(?:[.;!?]+\s*(?:then\s+|after that\s*,?\s*|afterwards\s*,?\s*|and\s+)?|,?\s*and\s+then\s+|,?\s*then\s+|"
    r",?\s*(?:and\s+)?after\s+that\s*,?\s*|,?\s*(?:and\s+)?afterwards\s*,?\s*|,?\s*and\s+finally\s+|,?\s*finally\s+|"
    r",?\s*(?:and\s+)?(?:once|when)\s+(?:you\s+are|you're)\s+done\s*,?\s*|,?\s*before\s+that\s*,?\s*)"
)
#: a condition before the step ("when the door bell rings, ..."), or after it ("... if the bathroom is busy")
CONDITION_BEFORE = re.compile(r"^(?:when|whenever|if|once|as soon as|each time|every time|in case)\s+(?P<cond>.+?)\s*,\s*(?P<body>.+)$")
CONDITION_FIRST = re.compile(r"^(?:when|whenever|if|once|as soon as|each time|every time|in case)\s+(?P<rest>.+)$")
CONDITION_AFTER = re.compile(r"^(?P<body>.+?)\s*,?\s+(?:when|whenever|if|while|once|as soon as|in case|each time|every time)\s+(?P<cond>.+)$")
#: conditions said without "when": "at night, close the doors", "close the doors at night"
BARE_CONDITION = re.compile(r"^(?P<cond>at night|during the night|in the night|overnight|in the morning)\s*,?\s*(?P<body>.+)$")
BARE_CONDITION_AFTER = re.compile(r"^(?P<body>.+?)\s*,?\s+(?P<cond>at night|during the night|in the night|overnight|in the morning)$")

OBJECTS = r"(?P<objects>.+?)"
#: where a step ends: "to the bedroom", "to me", "here"; the person asking is "me" (docs/tasks.md, "Who is me")
ME = r"(?:me|here|to me|to here|for me|over here|back to me|back here|back|where i am|to where i am|my way|to my place)"


@dataclass(frozen=True)
class Form:
    """One way to say a step: its kind, its pattern over the step's words, and an example for the docs."""

    kind: str
    pattern: re.Pattern
    example: str


def _form(kind: str, pattern: str, example: str) -> Form:
    return Form(kind, re.compile(rf"^(?:{pattern})$"), example)


_FROM = r"(?:\s+(?:from|out of|off|in|inside|on|at)\s+(?:the\s+)?(?P<source>.+?))?"

#: every form a step may take, tried in this order (the first that matches wins)
FORMS: tuple[Form, ...] = (
    _form("avoid", r"(?:always\s+)?(?:stay out of|keep out of|stay away from|keep away from|avoid(?: going into| entering)?|"
                   r"never (?:ever )?(?:go|enter|drive|walk|move|set foot|come|step)(?: in| into| to| inside| onto| on| out on)?|"
                   r"do not (?:ever )?(?:go|enter|drive|walk|move|set foot|come|step)(?: in| into| to| inside| onto| on| out on)?|"
                   r"(?:you )?(?:must|may|should) not (?:go|enter)(?: in| into| to)?|no going into|keep clear of|"
                   r"stay outside(?: of)?|not (?:go|enter)(?: in| into| to)?)\s+(?P<places>.+)",
          "stay out of the living room"),
    _form("fetch_me", rf"(?:bring|fetch|get|grab|hand|pass|give|find|bring back|fetch back|go get|go and get|go fetch)\s+"
                      rf"(?:me|us)\s+{OBJECTS}{_FROM}", "bring me a beer from the fridge"),
    _form("fetch", rf"(?:bring|fetch|get|grab|pick up|collect|find|retrieve|bring back|fetch back|go get|go fetch)\s+{OBJECTS}"
                   rf"(?:\s+(?:from|out of|off)\s+(?P<source>.+?))?\s+(?:to|for|into)\s+(?P<dest>.+)",
          "get the milk from the fridge to the living room"),
    _form("fetch", rf"(?:bring|fetch|get|grab|retrieve|bring back|fetch back|go get|go fetch)\s+{OBJECTS}"
                   rf"(?:\s+(?:from|out of|off|in|on)\s+(?P<source>.+?))?(?P<me>\s+{ME})?",
          "fetch the cup from the kitchen for me"),
    _form("take", rf"(?:take|carry|move|deliver|bring|transport|return|bring back)\s+{OBJECTS}"
                  rf"(?:\s+(?:from|out of|off)\s+(?P<source>.+?))?\s+(?:to|into|in|back to|over to)\s+(?P<dest>.+)",
          "take the cup to the living room"),
    _form("pickup", rf"(?:pick up|collect|find|take)\s+{OBJECTS}(?:\s+(?:from|out of|off|in|on)\s+(?P<source>.+?))?",
          "pick up the book"),
    _form("put_away", rf"(?:put|place|tidy|clear|store|stow)\s+away\s+{OBJECTS}", "put away the cup"),
    _form("put_away", rf"(?:put|place|store|stow|tidy)\s+{OBJECTS}\s+(?:away|back|back where (?:it|they) belongs?|"
                      rf"where (?:it|they) belongs?|back in (?:its|their) place)", "put the book back"),
    _form("put", rf"(?:put|place|leave|drop|store|stow|set|lay|stick)\s+{OBJECTS}\s+(?:down\s+|back\s+)?(?:in|into|on|onto|inside|in the middle of)\s+"
                 rf"(?P<dest>.+)", "put the cup in the living room"),
    _form("tidy", r"(?:tidy up|tidy|clean up|clear up|declutter|straighten up|pick up|put things away|put everything away)"
                  r"(?:\s+(?:in\s+)?(?P<places>.+))?", "tidy up the living room"),
    _form("clean", r"(?:clean|vacuum|hoover|sweep|mop|dust|wipe|scrub|wash)(?:\s+the floor(?:s)? (?:of|in))?(?:\s+in)?\s+(?P<places>.+)",
          "vacuum the kitchen"),
    _form("patrol", r"(?:patrol|keep an eye on|guard|watch|watch over|monitor|keep watch (?:over|on)|do (?:the |your )?rounds (?:of|in|through)|"
                    r"make (?:the )?rounds (?:of|in|through)|keep checking|patrol between|go round|go around|circle|"
                    r"keep visiting|check on .+? regularly)\s+(?P<places>.+?)(?:\s+(?:regularly|all the time|constantly|continuously|"
                    r"round the clock|for me|all night))?", "patrol the kitchen and the hallway"),
    _form("check", r"(?:check|check on|check in|check inside|look in|look into|look inside|look at|look around|look round|inspect|"
                   r"see what is in|see what is inside|peek in|peek into|peek inside|have a look (?:in|at|into|inside|around)|"
                   r"take a look (?:in|at|into|inside|around)|go and check|go check|check out|examine|search|look through)\s+(?P<places>.+)",
          "check the fridge"),
    _form("open", r"(?:open|open up|unlock)\s+(?P<things>.+)", "open the bedroom door"),
    _form("close", r"(?:close|shut|close up)\s+(?P<things>.+)", "close the fridge"),
    _form("go", rf"(?:come|come back|come over|come here|return|get back|go back|head back)(?P<me>\s*{ME}?)",
          "come back to me"),
    _form("go", r"(?:go|move|drive|head|come|return|walk|get|run|roll|navigate|proceed|travel|hurry|rush|make your way|"
                r"go back|come back|head back|get back|go over|go straight|go directly|get yourself|take yourself)"
                r"(?:\s+(?:over|back|straight|right|directly|out))?\s+(?:to|into|in|inside|onto|on|towards|toward|over to|up to|down to|"
                r"into the middle of)\s+(?P<dest>.+)", "go to the kitchen"),
    _form("go", r"(?:visit|enter|reach|drive into|go into)\s+(?P<dest>.+)", "visit the bathroom"),
    _form("stay", rf"(?:stay|wait|remain|stop)(?P<me>\s+(?:here|with me|by me|next to me|where i am))",
          "wait here"),
    _form("stay", r"(?:stay|wait|remain|park|stand|sit|rest|stop)\s+(?:in|at|inside|by|next to|beside)\s+(?P<dest>.+?)"
                  r"(?:\s+(?:for now|for a while|until further notice))?", "wait in the hallway"),
)


@dataclass
class Step:
    """One piece of a request: its form, the phrases it holds, its words as said, and the condition it waits for."""

    kind: str
    words: str
    objects: list[str] = field(default_factory=list)
    places: list[str] = field(default_factory=list)
    source: str | None = None
    dest: str | None = None
    to_me: bool = False
    condition: str | None = None
    #: a condition while which the step's action must not happen ("but not while someone is in it")
    unless: str | None = None


@dataclass
class Parsed:
    request: str
    steps: list[Step]
    #: the pieces no form matched, as said
    not_understood: list[str]


def normalize(request: str) -> str:
    """Lower case, one space between words, apostrophes straight, contractions spelt out."""
    text = request.lower().replace("\u2019", "'").replace("\u2018", "'")
    text = re.sub(r"[\"()\[\]{}:*_]", " ", text)
    text = re.sub(r"\s+", " ", text).strip()
    for pattern, long_form in CONTRACTIONS:
        text = re.sub(pattern, long_form, text)
    for pattern, rewritten in REWRITES:
        text = re.sub(pattern, rewritten, text)
    return text


def unpolite(text: str) -> str:
    """``text`` without the politeness around it."""
    text = text.strip(" ,.!?;")
    while True:
        shorter = POLITE_END.sub("", POLITE_START.sub("", text, count=1), count=1).strip(" ,.!?;")
        if shorter == text or not shorter:
            return text if not shorter else shorter
        text = shorter


def split_list(text: str) -> list[str]:
    """The items of "the kitchen, the hallway and the bedroom" (also "or", "as well as", "plus")."""
    parts = re.split(r"\s*,\s*(?:and\s+|or\s+)?|\s+(?:and|or|as well as|plus|&)\s+", text)
    return [p.strip() for p in parts if p.strip()]


def parse_request(request: str) -> Parsed:
    """The steps of ``request`` in the order said, and the pieces that match no form."""
    text = normalize(request)
    steps: list[Step] = []
    missed: list[str] = []
    for chunk in SEQUENCE.split(text):
        _read_chunk(unpolite(chunk), steps, missed)
    return Parsed(request, steps, missed)


def _read_chunk(chunk: str, steps: list[Step], missed: list[str]) -> None:
    """The steps of one chunk between sequence words.

    A condition said first holds for the steps up to the first comma ("if the bathroom is busy, stay out of
    it, and check the bathroom" checks the bathroom anyway); said after a step, it is that step's and ends at
    the next verb.
    """
    if not chunk:
        return
    unless = UNLESS_AFTER.match(chunk)
    if unless and match_any(unpolite(unless["body"])) and not match_any(unpolite(unless["cond"])):
        chunk, unless = unpolite(unless["body"]), unless["cond"].strip(" ,")
    else:
        unless = None
    condition, body, rest, after = _condition(chunk)
    pieces = _pieces(body)
    for number, (piece, separator) in enumerate(pieces):
        step = match_step(piece) or _elliptic(piece, steps)
        if step is None:
            missed.append(piece)
            continue
        if after:
            held = number == len(pieces) - 1
        else:
            held = "," not in "".join(sep for _, sep in pieces[1:number + 1])
        step.condition, step.unless = (condition if held else None), (unless if number == len(pieces) - 1 else None)
        steps.append(step)
    _read_chunk(rest, steps, missed)


def _elliptic(piece: str, steps: list[Step]) -> Step | None:
    """A step said without its verb, which is the last step's: "go to the kitchen, then (go to) the hallway"."""
    if not steps:
        return None
    last = steps[-1]
    verb = last.words.split()[0]
    for said in (f"{verb} {piece}", f"{verb} to {piece}"):
        step = match_step(said)
        if step is not None and step.kind == last.kind:
            return step
    return None


def _condition(chunk: str) -> tuple[str | None, str, str, bool]:
    """(the condition, the steps it is for, what follows it, whether it was said after them) of a chunk."""
    for pattern in (CONDITION_BEFORE, BARE_CONDITION, CONDITION_AFTER, BARE_CONDITION_AFTER):
        found = pattern.match(chunk)
        if found and match_any(unpolite(found["body"])):
            condition, rest = found["cond"].strip(" ,"), ""
            if pattern is CONDITION_AFTER:
                condition, rest = _condition_end(condition)
            return condition, unpolite(found["body"]), rest, pattern in (CONDITION_AFTER, BARE_CONDITION_AFTER)
    found = CONDITION_FIRST.match(chunk)
    if found:  # "when the door bell rings go to the hallway": the condition ends where a step begins
        words = found["rest"].split()
        for cut in range(1, len(words)):
            body = " ".join(words[cut:])
            if match_any(body):
                return " ".join(words[:cut]), body, "", False
    return None, chunk, "", False


def _condition_end(text: str) -> tuple[str, str]:
    """A condition said after its step, and the steps that follow it ("if it is busy and patrol the kitchen")."""
    parts = re.split(r"(\s*,\s*(?:and\s+)?|\s+and\s+(?:also\s+)?)", text)
    for k in range(2, len(parts), 2):
        if match_any(unpolite(parts[k])):
            return "".join(parts[:k - 1]).strip(" ,"), unpolite("".join(parts[k:]))
    return text, ""


def _pieces(body: str) -> list[tuple[str, str]]:
    """``body`` split at an "and" or a comma that starts another step ("go to the kitchen and open the fridge"),
    each piece with the separator before it.

    A piece without a verb is a step of its own when it and the piece before both say where to
    ("take the laptop to office 5 and the mug to office 6"), else it is part of the piece before ("the beer
    and the cup").
    """
    parts = re.split(r"(\s*,\s*(?:and\s+|but\s+)?|\s+and\s+(?:also\s+)?|\s+but\s+|\s+while\s+you\s+are\s+at\s+it\s*,?\s*)", body)
    pieces = [[parts[0], ""]]
    for separator, part in zip(parts[1::2], parts[2::2]):
        candidate = unpolite(part)
        before = match_step(unpolite(pieces[-1][0]))
        if candidate and before is not None and (match_any(candidate) or _with_destination(candidate, before)):
            pieces.append([candidate, separator])
        else:
            pieces[-1][0] += separator + part
    return [(unpolite(p), sep) for p, sep in pieces if unpolite(p)]


def _with_destination(piece: str, before: Step) -> bool:
    """Whether ``piece`` is the step before said again for another thing and another place."""
    again = _elliptic(piece, [before])
    return before.dest is not None and again is not None and again.dest is not None


def match_any(text: str) -> bool:
    return any(form.pattern.match(text) for form in FORMS)


def match_step(text: str) -> Step | None:
    """The step ``text`` says, by the first form of :data:`FORMS` it matches."""
    for form in FORMS:
        found = form.pattern.match(text)
        if found is None:
            continue
        groups = {k: (v.strip() if v else v) for k, v in found.groupdict().items()}
        objects = groups.get("objects") or groups.get("things")
        step = Step(form.kind, text)
        if objects:
            step.objects = split_list(objects)
        if groups.get("places"):
            step.places = split_list(groups["places"])
        step.source = groups.get("source") or None
        dest = groups.get("dest")
        if dest is not None and re.fullmatch(ME, dest):
            step.to_me = True
        else:
            step.dest = dest
        if "me" in groups and (groups["me"] or "").strip():
            step.to_me = True
        if form.kind in ("fetch_me", "fetch", "go") and step.dest is None:
            step.to_me = True
        return step
    return None
