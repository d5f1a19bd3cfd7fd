"""Text to :class:`SpecAST`: Lark's LALR(1) parser fed by a contextual lexer.

The tree is built while parsing (Lark calls the transformer from the parser),
so there is no intermediate parse tree, and the lexer scans with one regular
expression; together they keep large specs fast (bench/compile.py). Syntax
errors become :class:`SemplanError` with the span of the offending token and
the words the grammar would have accepted there.
"""

from __future__ import annotations

import contextlib
import difflib
import functools
import gc
import os
import re
import threading
from dataclasses import replace
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import Lexer, PatternStr

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.gr1 import MAX_INT_DOMAIN_VALUES
from semplan.spec import ast

#: ``semplan/grammars`` links to the top-level ``grammars/`` folder, so the grammar
#: is readable on its own in the repository and still ships inside the package.
GRAMMAR_PATH = Path(__file__).parents[1] / "grammars" / "semplan.lark"

#: how the error messages name the terminals that are not keywords
TERMINAL_WORDS = {
    "NAME": "a name",
    "SIGNED_INT": "a number",
    "DECIMAL": "a number",
    "STRING": 'a quoted file name ("...")',
    "COMPARE": "a comparison (= != < <= > >=)",
    "_NL": "the end of the line",
    "$END": "the end of the file",
}


#: digits of a number in a spec: more than any domain bound needs, and far below Python's 4,300
MAX_INT_DIGITS = 18

#: token types that carry content; every other token is a keyword or punctuation
CONTENT_TOKENS = frozenset({"NAME", "SIGNED_INT", "DECIMAL", "STRING", "COMPARE"})


def _start_of(item) -> tuple[int, int]:
    if isinstance(item, Token):
        return item.line, item.column
    if isinstance(item, tuple):
        return _start_of(item[0])
    return item.span.line, item.span.col


def _end_of(item) -> tuple[int, int]:
    if isinstance(item, Token):
        return item.end_line, item.end_column
    if isinstance(item, tuple):
        return _end_of(item[-1])
    return item.span.end_line, item.span.end_col


def _content(children: list) -> list:
    """The children without keyword and punctuation tokens."""
    return [c for c in children if not isinstance(c, Token) or c.type in CONTENT_TOKENS]


class _Builder(Transformer):
    """Parser callbacks that build the AST; ``file`` and ``lines`` are set per parse.

    The grammar keeps all tokens (``keep_all_tokens``) so that a node's span
    starts at its first keyword; each callback drops them with ``_content``.
    """

    file = "<string>"
    lines: list[str] = []
    #: the file line of ``lines[0]`` (the language server parses pieces of a buffer)
    first_line = 1

    def _span(self, children: list) -> SourceSpan:
        line, col = _start_of(children[0])
        end_line, end_col = _end_of(children[-1])
        return SourceSpan(self.file, line, col, end_line, end_col)

    def _name(self, token: Token) -> ast.Name:
        return ast.Name(
            str(token), SourceSpan(self.file, token.line, token.column, token.end_line, token.end_column)
        )

    def _verb(self, name: ast.Name) -> ast.Name:
        """A verb in lower case: verbs are words of the language, as its keywords are (`Action Close each door`)."""
        return replace(name, text=name.text.lower())

    def _rule_span(self, children: list) -> tuple[SourceSpan, str]:
        """The span and text of a rule: from its first word to the end of its line.

        A newline ends every rule, so the rest of the line, without a comment and
        the optional full stop, is the rule as written (closing parentheses included).
        """
        line, col = _start_of(children[0])
        text = self.lines[line - self.first_line][col - 1:].split("#", 1)[0].rstrip().removesuffix(".").rstrip()
        return SourceSpan(self.file, line, col, line, col + len(text)), text

    def _rule(self, children: list, form: str, *parts: ast.Formula) -> ast.Rule:
        span, text = self._rule_span(children)
        return ast.Rule(form, parts, span, text)

    # ---- file and declarations

    def start(self, children):
        return [c for c in children if not isinstance(c, Token)]

    def map_decl(self, children):
        return ast.MapDecl(str(children[1])[1:-1], self._span(children))

    def include_decl(self, children):
        return ast.IncludeDecl(str(children[1])[1:-1], self._span(children))

    def timing_decl(self, children):
        return ast.TimingDecl(self._name(children[-1]), self._span(children))

    def name_list(self, children):
        return tuple(self._name(t) for t in children if t.type == "NAME")

    region_list = paren_list = name_list

    def sensor_decl(self, children):
        return ast.NamesDecl("sensor", children[-1], self._span(children))

    def memory_decl(self, children):
        return ast.NamesDecl("memory", children[-1], self._span(children))

    def regions_decl(self, children):
        return ast.NamesDecl("region", children[-1], self._span(children))

    def action_item(self, children):
        target = self._name(children[1]) if len(children) > 1 else None
        return ast.ActionItem(self._verb(self._name(children[0])), target, self._span(children))

    def put_item(self, children):
        verb, target, place = (self._name(t) for t in children if isinstance(t, Token) and t.type == "NAME")
        return ast.ActionItem(self._verb(verb), target, self._span(children), place=place)

    def each_action_item(self, children):
        return ast.ActionItem(self._verb(self._name(children[0])), None, self._span(children), member=children[-1])

    def action_decl(self, children):
        return ast.ActionDecl(tuple(c for c in children if isinstance(c, ast.ActionItem)), self._span(children))

    def _variable(self, children, owner):
        content = _content(children)
        domain = content[1] if len(content) > 1 else None
        return ast.VariableDecl(owner, self._name(content[0]), domain, self._span(children))

    def robot_variable(self, children):
        return self._variable(children, "sys")

    def environment_variable(self, children):
        return self._variable(children, "env")

    def _error(self, message: str, span: SourceSpan, hint: str) -> SemplanError:
        """An error at ``span``, quoting the text being parsed (its lines start at ``first_line``)."""
        text = "\n" * (self.first_line - 1) + "\n".join(self.lines)
        return SemplanError(Diagnostic(message, span, hint=hint, source_text=text))

    def _integer(self, token: Token) -> int:
        """A number as written; one of more than :data:`MAX_INT_DIGITS` digits is an error at it."""
        digits = len(token.lstrip("-"))
        if digits > MAX_INT_DIGITS:
            raise self._error(f"a number of {digits:,} digits: at most {MAX_INT_DIGITS} are read", self._name(token).span,
                              f"an integer variable takes whole numbers of at most {MAX_INT_DIGITS} digits")
        return int(token)

    def int_domain(self, children):
        low, high = (self._integer(token) for token in _content(children))
        span = self._span(children)
        if high - low + 1 > MAX_INT_DOMAIN_VALUES:
            raise self._error(f"the range {low}..{high} has {high - low + 1:,} values; an integer variable takes at most "
                              f"{MAX_INT_DOMAIN_VALUES:,}", span,
                              "its values are listed one by one: use a smaller range, or sensors for the conditions "
                              "the number stands for (such as 'battery_low')")
        return ast.IntRange(low, high, span)

    def enum_domain(self, children):
        return children[-1]

    def door_decl(self, children):
        name, a, b = (self._name(t) for t in _content(children))
        return ast.DoorDecl(name, (a, b), self._span(children))

    def container_decl(self, children):
        name, region = _content(children)
        return ast.ContainerDecl(self._name(name), self._name(region), self._span(children))

    def object_decl(self, children):
        name, location = _content(children)
        return ast.ObjectDecl(self._name(name), self._name(location), self._span(children))

    def group_decl(self, children):
        return ast.GroupDecl(self._name(children[1]), children[-1], self._span(children))

    def connects_decl(self, children):
        return ast.ConnectsDecl(self._name(children[0]), children[-1], self._span(children))

    # ---- rules

    def start_rule(self, children):
        return self._start(children, "sys")

    def env_start_rule(self, children):
        return self._start(children, "env")

    def _start(self, children, owner: str) -> ast.StartRule:
        span, text = self._rule_span(children)
        words = {str(c).lower() for c in children if isinstance(c, Token)}
        group = next((c for c in children if isinstance(c, ast.Group)), None)
        return ast.StartRule(owner, group, span, text, anywhere="anywhere" in words, with_false="false" in words)

    def _rule_of(form):
        def build(self, children):
            return self._rule(children, form, *_content(children))

        return build

    initially_rule, always_rule, never_rule = _rule_of("initially"), _rule_of("always"), _rule_of("never")
    do_rule, if_rule, after_rule = _rule_of("do"), _rule_of("if"), _rule_of("after")
    often_rule, response_rule, when_rule = _rule_of("often"), _rule_of("response"), _rule_of("when")
    eventually_rule, persistence_rule = _rule_of("eventually"), _rule_of("persistence")
    del _rule_of

    def set_rule(self, children):
        memory, *events = _content(children)
        return self._rule(children, "set", ast.Ref(self._name(memory)), *events)

    def toggle_rule(self, children):
        memory, event = _content(children)
        return self._rule(children, "toggle", ast.Ref(self._name(memory)), event)

    def ltl_rule(self, children):
        string = children[-1]
        return self._rule(children, "ltl", ast.LtlText(str(string)[1:-1], self._name(string).span))

    def avoid_rule(self, children):
        group = children[-1]
        return self._rule(children, "avoid", ast.InRegion(group, group.span))

    def visit_rule(self, children):
        group = next(c for c in children if isinstance(c, ast.Group))
        stay = (ast.Stay(self._span(children[-2:])),) if children[-1] is not group else ()
        return self._rule(children, "visit", ast.InRegion(group, group.span), *stay)

    def stay_there(self, children):
        return ast.Stay(self._span(children))

    def patrol_rule(self, children):
        span = self._span(children)
        group = ast.Group("each_of", children[-1], span)
        return self._rule(children, "patrol", ast.InRegion(group, span))

    def assume_rule(self, children):
        inner = children[-1]
        span, text = self._rule_span(children)
        if not isinstance(inner, ast.Rule):
            inner = ast.Rule("always", (inner,), span)
        return replace(inner, span=span, text=text, assumed=True)

    def consequent(self, children):
        return children[-1]

    def never_then(self, children):
        return ast.Unary("not", children[-1], self._span(children))

    def always_then(self, children):
        return ast.Unary("always", children[-1], self._span(children))

    def avoid_then(self, children):
        group = children[-1]
        return ast.Unary("not", ast.InRegion(group, group.span), self._span(children))

    def visit_goal(self, children):
        return ast.InRegion(children[-1], self._span(children))

    # ---- formulas

    def unary(self, children):
        """A parenthesized formula."""
        return children[1]

    def _binary(op):
        def build(self, children):
            return ast.Binary(op, children[0], children[-1], self._span(children))

        return build

    until_op, iff_op, implies_op = _binary("until"), _binary("iff"), _binary("implies")

    def _nary(op):
        def build(self, children):
            return ast.Nary(op, tuple(_content(children)), self._span(children))

        return build

    or_expr, and_expr = _nary("or"), _nary("and")

    def _unary(op):
        def build(self, children):
            return ast.Unary(op, children[-1], self._span(children))

        return build

    not_op, next_op, was_op = _unary("not"), _unary("next"), _unary("was")
    rising_edge, falling_edge = _unary("rising"), _unary("falling")
    eventually_op, persistence_op = _unary("eventually"), _unary("persistence")
    del _binary, _nary, _unary

    def true_lit(self, children):
        return ast.BoolLit(True, self._span(children))

    def false_lit(self, children):
        return ast.BoolLit(False, self._span(children))

    def ref(self, children):
        return ast.Ref(self._name(children[0]))

    def action_ref(self, children):
        words = [self._thing(c) for c in children if not isinstance(c, Token) or c.type == "NAME"]
        target = words[1] if len(words) > 1 else None
        place = words[2] if len(words) > 2 else None
        return ast.ActionRef(self._verb(words[0]), target, self._span(children), place)

    def _thing(self, item) -> ast.Thing:
        return item if isinstance(item, ast.Member) else self._name(item)

    def is_open(self, children):
        return self._open_state(children, True)

    def is_closed(self, children):
        return self._open_state(children, False)

    def _open_state(self, children, is_open: bool) -> ast.OpenState:
        negated = any(str(token).lower() == "not" for token in children[1:-1])
        return ast.OpenState(self._thing(children[0]), is_open, self._span(children), self._name(children[-1]), negated)

    def is_in(self, children):
        return ast.IsIn(self._thing(children[0]), self._name(children[-1]), False, self._span(children))

    def is_not_in(self, children):
        return ast.IsIn(self._thing(children[0]), self._name(children[-1]), True, self._span(children))

    def next_to(self, children):
        return ast.NextTo(self._thing(children[-1]), self._span(children))

    def exactly_in(self, children):
        return ast.InRegion(children[-1], self._span(children), exact=True)

    def moves_through(self, children):
        return ast.MovesThrough(self._thing(children[-1]), self._span(children))

    # ---- groups of doors, containers and objects

    def _member(kind):
        def build(self, children):
            what = str(children[1]).lower()
            within = self._name(children[-1]) if len(children) > 2 else None
            return ast.Member(kind, what, self._span(children), within=within)

        return build

    member_each, member_any = _member("each"), _member("any")
    del _member

    def member_all(self, children):
        what = str(children[1]).lower().removesuffix("s")  # all doors: the door group
        within = self._name(children[-1]) if len(children) > 2 else None
        return ast.Member("all", what, self._span(children), within=within)

    def member_its(self, children):
        return ast.Member("its", None, self._span(children), attribute=self._name(children[-1]))

    def value(self, children):
        token = children[0]
        if token.type == "SIGNED_INT":
            return ast.Number(self._integer(token), self._name(token).span)
        return self._name(token)

    def is_value(self, children):
        return ast.Comparison(self._name(children[0]), "==", children[-1], self._span(children))

    def is_not_value(self, children):
        return ast.Comparison(self._name(children[0]), "!=", children[-1], self._span(children))

    def compare(self, children):
        name, op, value = children
        return ast.Comparison(self._name(name), "==" if op == "=" else str(op), value, self._span(children))

    def in_region(self, children):
        return ast.InRegion(children[-1], self._span(children))

    def not_in_region(self, children):
        span = self._span(children)
        return ast.Unary("not", ast.InRegion(children[-1], span), span)

    def was_in_region(self, children):
        span = self._span(children)
        return ast.Unary("was", ast.InRegion(children[-1], span), span)

    def was_not_in_region(self, children):
        span = self._span(children)
        return ast.Unary("was", ast.Unary("not", ast.InRegion(children[-1], span), span), span)

    def did_action(self, children):
        """``the robot did grab beer``: the action in the previous step."""
        span = self._span(children)
        words = [self._thing(c) for c in children[3:] if not isinstance(c, Token) or c.type == "NAME"]
        target = words[1] if len(words) > 1 else None
        return ast.Unary("was", ast.ActionRef(self._verb(words[0]), target, span), span)

    def moves_between(self, children):
        origin, destination = _content(children)
        return ast.Moves(origin, destination, self._span(children))

    def moves_to(self, children):
        return ast.Moves(None, children[-1], self._span(children))

    def moves_from(self, children):
        return ast.Moves(children[-1], None, self._span(children))

    # ---- region groups

    def group_name(self, children):
        return ast.Group("name", (self._name(children[0]),), self._span(children))

    def _group_of(kind):
        def build(self, children):
            lists = [c for c in children if isinstance(c, tuple)]
            names = lists[0] if lists else tuple(self._name(t) for t in children if t.type == "NAME")  # any corners
            return ast.Group(kind, names, self._span(children))

        return build

    group_any_room, group_any_region, group_any_of = _group_of("any_room"), _group_of("any_region"), _group_of("any_of")
    group_each_room, group_each_of = _group_of("each_room"), _group_of("each_of")
    del _group_of

    def locative_group(self, children):
        return children[0]

    def group_between(self, children):
        return ast.Group("between", tuple(self._name(t) for t in _content(children)), self._span(children))

    def group_within(self, children):
        distance, region = _content(children)
        return ast.Group("within", (self._name(region),), self._span(children), distance=float(distance))

    def group_near(self, children):
        return ast.Group("near", (self._name(children[-1]),), self._span(children))

    def group_its(self, children):
        return ast.Group("its", (self._name(children[-1]),), self._span(children))


class _SpecLexer(Lexer):
    """A contextual lexer for the spec grammar that scans with one regular expression.

    Lark's contextual lexer tries the terminals of the parser's current state
    one by one; this one matches a whole word and then asks the parse table
    whether the current state accepts it as a keyword, which is the same rule
    (a keyword only where the grammar can take it, a name everywhere else)
    at a fraction of the cost. It is what lets 10,000 rules parse in about a
    second. The token types are the grammar's own terminal names.
    """

    __future_interface__ = 2

    SCANNER = re.compile(
        r"(?P<space>[ \t]+)|(?P<comment>#[^\n]*)|(?P<newline>(?:\r?\n[\t ]*)+)"
        r"|(?P<word>[A-Za-z_][A-Za-z0-9_]*)|(?P<decimal>[0-9]+\.[0-9]+)|(?P<number>-?[0-9]+)|(?P<string>\"[^\"\n]*\")"
        r"|(?P<compare>==|!=|<=|>=|=|<|>)|(?P<punctuation>\.\.|[.,:()])"
    )
    FIXED_TYPES = {"newline": "_NL", "number": "SIGNED_INT", "decimal": "DECIMAL", "string": "STRING",
                   "compare": "COMPARE"}
    #: the file line the text starts at; set per parse, under _PARSE_LOCK, like the builder's file
    first_line = 1

    def __init__(self, conf):
        self.keywords: dict[str, str] = {}
        self.punctuation: dict[str, str] = {}
        for terminal in conf.terminals:
            if isinstance(terminal.pattern, PatternStr):
                value = terminal.pattern.value
                table = self.keywords if value.isalpha() else self.punctuation
                table[value.lower() if value.isalpha() else value] = terminal.name

    def lex(self, lexer_state, parser_state):
        source = lexer_state.text
        text = getattr(source, "text", source)
        states = parser_state.parse_conf.states
        keywords, punctuation, fixed = self.keywords, self.punctuation, self.FIXED_TYPES
        scan = self.SCANNER.match
        pos, end = 0, len(text)
        line, line_start = self.first_line, 0
        while pos < end:
            match = scan(text, pos)
            if match is None:
                raise UnexpectedCharacters(text, pos, line, pos - line_start + 1, state=parser_state)
            kind, value, stop = match.lastgroup, match.group(), match.end()
            if kind == "space" or kind == "comment":
                pos = stop
                continue
            column = pos - line_start + 1
            if kind == "word":
                keyword = keywords.get(value.lower())
                kind_name = keyword if keyword is not None and keyword in states[parser_state.position] else "NAME"
            elif kind == "punctuation":
                kind_name = punctuation[value]
            else:
                kind_name = fixed[kind]
            if kind == "newline":
                end_line = line + value.count("\n")
                line_start = pos + value.rfind("\n") + 1
                token = Token(kind_name, value, pos, line, column, end_line, stop - line_start + 1, stop)
                line = end_line
            else:
                token = Token(kind_name, value, pos, line, column, line, column + len(value), stop)
            pos = stop
            yield token


def grammar_cache(purpose: str) -> str | bool:
    """Where Lark keeps the analysed grammar for ``purpose`` between runs, or False for no cache.

    Building the LALR tables takes ~0.2 s, most of a ``check syntax``; the cache
    (keyed by a hash of the grammar and the options, so an edited grammar is
    rebuilt) makes it ~0.01 s. It lives in the user's own cache folder, never a
    shared one, because Lark reads it with pickle.
    """
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg if os.path.isabs(xdg) else os.path.expanduser("~/.cache")) / "semplan"  # XDG: relative is unset
    if not base.is_absolute():  # no home folder: no cache rather than one in the working folder
        return False
    try:
        base.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError:
        return False
    if not os.access(base, os.W_OK) or base.stat().st_uid != os.getuid():
        return False
    return str(base / f"grammar-{purpose}.lark-cache")


@functools.lru_cache(maxsize=1)
def _parser() -> tuple[Lark, _Builder]:
    builder = _Builder()
    lark = Lark(
        GRAMMAR_PATH.read_text(encoding="utf-8"),
        parser="lalr",
        lexer=_SpecLexer,
        transformer=builder,
        keep_all_tokens=True,
        maybe_placeholders=False,
        cache=grammar_cache("parser"),
    )
    return lark, builder


@contextlib.contextmanager
def gc_paused():
    """Pause the cyclic garbage collector while building trees.

    Syntax trees and formulas are acyclic, so reference counting frees them;
    the collector's passes over the growing heap made a 10,000-rule spec take
    half again as long (measured with bench/compile.py).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


#: the builder holds the file being parsed, so one parse at a time (the language server has threads)
_PARSE_LOCK = threading.Lock()


def parse_text(text: str, filename: str = "<string>", first_line: int = 1) -> ast.SpecAST:
    """Parse one file's text (includes are not followed; see the compiler); ``first_line``
    numbers the text's first line, for a piece cut from a larger buffer."""
    lark, builder = _parser()
    text = text.removeprefix("\ufeff")  # the byte order mark some Windows editors write
    source = text if text.endswith("\n") else text + "\n"
    try:
        with _PARSE_LOCK, gc_paused():
            builder.file, builder.lines = filename, source.splitlines()
            builder.first_line = _SpecLexer.first_line = first_line
            statements = lark.parse(source)
    except UnexpectedInput as exc:
        raise SemplanError(_syntax_diagnostic(exc, lark, filename, text)) from None
    return ast.SpecAST(filename, statements, text)


def parse_file(path: str) -> ast.SpecAST:
    """Parse a ``.spec`` file; an unreadable file is a SemplanError."""
    return parse_text(read_source(path), path)


def read_source(path: str, span: SourceSpan | None = None) -> str:
    return read_user_file(path, span)


def _describe_terminal(name: str, lark: Lark) -> str:
    if name in TERMINAL_WORDS:
        return TERMINAL_WORDS[name]
    try:
        pattern = lark.get_terminal(name).pattern
    except KeyError:
        return name.lower()
    if isinstance(pattern, PatternStr):
        return f"'{pattern.value}'"
    return name.lower()


#: the words a statement can start with, for "did you mean" on a misspelt one
STATEMENT_KEYWORDS = (
    "map include timing group sensor sensors memory action actions robot environment regions region door container object "
    "the initially always never avoid do if after assume ltl infinitely visit go patrol when eventually"
).split()


def _unknown_first_word(exc: UnexpectedInput, expected: set[str]) -> Token | None:
    """The name a line starts with, when the parser choked right after it (so it is no keyword)."""
    if expected != {"CONNECTS", "IS"} or not isinstance(exc, UnexpectedToken) or exc.state is None:
        return None
    previous = exc.state.value_stack[-1] if exc.state.value_stack else None
    return previous if isinstance(previous, Token) and previous.type == "NAME" else None


#: LTLMoP's "set on A and reset on B", which reads 'and reset' as part of the event; semplan takes a comma
RESET_AFTER_AND = re.compile(r"\band\s+reset\s+on\b", re.IGNORECASE)
RESET_HINT = "the reset follows a comma, as 'and' belongs to the event: 'm is set on A, reset on B'"

#: the plural member groups of 'all' (docs/language.md)
PLURAL_KINDS = ("doors", "containers", "objects")


def _all_hint(exc: UnexpectedInput, expected: set[str], word: str) -> str | None:
    """Advice for the slips around 'all': a singular kind, 'is' for 'are', 'all' where only one member fits."""
    if expected and expected <= {kind.upper() for kind in PLURAL_KINDS}:
        return f"'all' takes the plural: 'all {word.removesuffix('s')}s ... are ...'"
    if word == "is" and "ARE" in expected:
        return "after 'all doors' (containers, objects) write 'are': 'all doors are closed'"
    previous = exc.state.value_stack[-1] if isinstance(exc, UnexpectedToken) and exc.state and exc.state.value_stack else None
    if str(previous).lower() != "all" or word not in PLURAL_KINDS + ("rooms", "regions"):
        return None
    one = word.removesuffix("s")
    if word in PLURAL_KINDS:
        where = f"'all {word}' fits in 'all {word} are ...' and after an action verb in a rule"
    else:
        where = "regions have no 'all': the robot is in one region at a time"
    return f"{where}; here write 'each {one}' (one per member) or 'any {one}'"


def _syntax_diagnostic(exc: UnexpectedInput, lark: Lark, filename: str, text: str) -> Diagnostic:
    line, col = max(exc.line, 1), max(exc.column, 1)
    token = exc.token if isinstance(exc, UnexpectedToken) else None
    if token is not None and token.type in ("_NL", "$END"):
        found, end_col = "end of line", None
    elif token is not None:
        found, end_col = f"'{token}'", col + len(str(token))
    elif isinstance(exc, UnexpectedCharacters) and exc.pos_in_stream < len(text):
        char = text[exc.pos_in_stream]
        found, end_col = (f"character '{char}'" if char.isprintable() else f"character U+{ord(char):04X}"), col + 1
    else:
        found, end_col = "end of file", None
    expected = set(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ())
    hint = None
    first_word = _unknown_first_word(exc, expected)
    if first_word is not None:
        # a line that starts with a name can only be "a connects to b" or "m is set on ...": most likely a misspelt
    # keyword
        close = difflib.get_close_matches(first_word.value.lower(), STATEMENT_KEYWORDS, n=1)
        message = f"'{first_word}' does not start a rule or declaration"
        hint = f"did you mean '{close[0]}'?" if close else "rules start with a keyword such as always, never, if, visit"
        span = SourceSpan(filename, first_word.line, first_word.column, first_word.line, first_word.end_column)
        return Diagnostic(f"syntax error: {message}", span, hint=hint, source_text=text)
    if "INCLUDE" in expected:
        message = f"unexpected {found}: expected the start of a rule or declaration"
        hint = "rules start with a keyword such as always, never, if, after, assume, visit, when, sensor, action"
    else:
        # descriptions of names and numbers first, then the keywords in alphabetical order
        described = [TERMINAL_WORDS[t] for t in sorted(expected) if t in TERMINAL_WORDS]
        keywords = sorted({_describe_terminal(t, lark) for t in expected if t not in TERMINAL_WORDS})
        words = described + keywords
        shown = ", ".join(words[:12]) + (", ..." if len(words) > 12 else "")
        message = f"unexpected {found}; expected {shown}" if words else f"unexpected {found}"
    if expected >= {"DOOR", "CONTAINER", "OBJECT"} and token is not None and str(token).lower() in ("room", "region"):
        group = f"{exc.state.value_stack[-1]} {token}" if exc.state and exc.state.value_stack else f"each {token}"
        hint = (f"'each'/'any' here groups doors, containers or objects; a group of regions goes after 'in': "
                f"write 'in {group}'")
    elif token is not None and (advice := _all_hint(exc, expected, str(token).lower())):
        hint = advice
    elif RESET_AFTER_AND.search(text.splitlines()[line - 1] if line <= len(text.splitlines()) else ""):
        hint = RESET_HINT
    elif expected in ({"OF"}, {"THERE"}) and isinstance(exc, UnexpectedToken) and exc.state and exc.state.value_stack:
        word = str(exc.state.value_stack[-1])
        hint = (f"'{word}' is a word of the language here ('{word} {'of P' if 'OF' in expected else 'there'}'); "
                f"a variable of that name needs another one")
    elif "STRING" in expected:
        hint = 'file names are written in double quotes: include "house-rules.spec"'
    elif isinstance(exc, UnexpectedCharacters) and found.startswith("character") and text[exc.pos_in_stream].isalpha():
        hint = "names are written with the letters a-z and A-Z, digits and '_'"
    span = SourceSpan(filename, line, col, line if end_col else None, end_col)
    return Diagnostic(f"syntax error: {message}", span, hint=hint, source_text=text)
