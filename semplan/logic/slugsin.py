"""Reading and writing slugs' ``slugsin`` format.

A slugsin file has the sections ``[INPUT] [OUTPUT]`` (one boolean variable a
line) and ``[ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS]
[SYS_LIVENESS]`` (one formula a line, in prefix notation). Lines whose first
non-blank character is ``#`` are comments. Operators: ``!`` (not), ``&``,
``|``, ``^`` (xor), the constants ``1`` and ``0``, ``x'`` for the next value of
``x``, and memory buffers: ``$ n e0 ... e(n-1)`` evaluates ``e0`` .. ``e(n-1)``
in order, each may recall an earlier one of the same buffer with ``? i``, and
the buffer's value is the last one. Buffers make formulas DAGs; the reader
keeps the sharing (a recalled element is the same node object) and parses with
an explicit stack, since lines run to thousands of tokens.

Lines without buffers, which is what the big files are made of (flat
disjunctions of thousands of cubes), take a shorter way: each is checked as a
whole (its set of tokens, the running count of operands still needed) and
kept as its text in a :class:`PrefixClause`, whose tree is built only when
something walks it; the solver builds its BDD from the tokens (encoding.py).
A line that fails that check, and every line with a buffer, is read token by
token as above, so each error is reported where it is.

As in slugs, variables must be declared before use, and a part may only
mention what the GR(1) game lets it see: the initial environment condition
only unprimed inputs, the initial system condition no primed variable, the
environment's safety assumptions no primed output (liveness may mention all).
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass
from itertools import accumulate, repeat
from pathlib import Path

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.expr import FALSE, TRUE, And, Const, Expr, Iff, Implies, Not, Or, Var, Xor, children, walk
from semplan.logic.gr1 import Clause, GR1Spec, Variable

#: slugsin section -> GR1Spec part
FORMULA_SECTIONS = {
    "[ENV_INIT]": "env_init",
    "[SYS_INIT]": "sys_init",
    "[ENV_TRANS]": "env_safety",
    "[SYS_TRANS]": "sys_safety",
    "[ENV_LIVENESS]": "env_liveness",
    "[SYS_LIVENESS]": "sys_liveness",
}
DECLARATION_SECTIONS = {"[INPUT]": "env", "[OUTPUT]": "sys"}
PART_SECTIONS = {part: section for section, part in FORMULA_SECTIONS.items()}

#: what each part may mention: (owner, primed) pairs, as slugs checks them
VISIBLE = {
    "env_init": {("env", False)},
    "sys_init": {("env", False), ("sys", False)},
    "env_safety": {("env", False), ("sys", False), ("env", True)},
    "sys_safety": {("env", False), ("sys", False), ("env", True), ("sys", True)},
    "env_liveness": {("env", False), ("sys", False), ("env", True), ("sys", True)},
    "sys_liveness": {("env", False), ("sys", False), ("env", True), ("sys", True)},
}

OPERATOR_TOKENS = {"!", "&", "|", "^", "$", "?", "0", "1"}
ARITY = {"!": 1, "&": 2, "|": 2, "^": 2}
#: the tokens of a line without buffers that are not variables
PLAIN_OPERATORS = frozenset({"!", "&", "|", "^", "0", "1"})
#: how many more operands a formula needs after each token of a line without buffers (a leaf completes one)
_NEED = {"&": 1, "|": 1, "^": 1, "!": 0}
_TOKEN = re.compile(r"\S+")
_NUMBER = re.compile(r"[0-9]+")
_COUNTED = re.compile(r"([$?])([0-9]+)")


def valid_name(name: str) -> bool:
    """A name slugs can both declare and mention: one token, not an operator, no prime."""
    return (
        bool(name)
        and _TOKEN.fullmatch(name) is not None
        and name not in OPERATOR_TOKENS
        and name[0] not in "$?#["
        and "'" not in name
    )


# ---------------------------------------------------------------------------------------
# reading


class PrefixClause(Clause):
    """A clause read from a slugsin line without ``$`` buffers: the line itself; its formula is built when asked.

    The big slugsin files are of this kind (flat disjunctions of thousands of
    cubes), and the solver needs no formula tree for them: the encoding builds
    the BDD from ``line`` (encoding.py), bit-blasting leaves the clause as it
    is, and the static order reads ``names``, the variables in order of first
    appearance, which the reader took from the tokens as it checked them.
    ``formula`` is the tree the reader built before (the same nodes), for
    whoever walks one (diagnosis, the verifiers).
    """

    line: str
    #: the variables the line mentions (without primes) in left-to-right order of first appearance
    names: tuple[str, ...]

    def __init__(self, line: str, names: tuple[str, ...], origin: SourceSpan | None = None, text: str = ""):
        for attribute, value in (("line", line), ("names", names), ("origin", origin), ("text", text)):
            object.__setattr__(self, attribute, value)

    @property
    def formula(self) -> Expr:  # type: ignore[override]
        built = self.__dict__.get("_formula")
        if built is None:
            built = prefix_expr(self.line)
            object.__setattr__(self, "_formula", built)
        return built


def prefix_expr(line: str) -> Expr:
    """The formula of a checked slugsin line without buffers, right to left on a stack (as the reader builds it)."""
    leaves: dict[str, Expr] = {"1": TRUE, "0": FALSE}
    stack: list[Expr] = []
    for token in reversed(line.split()):
        if token == "!":
            stack[-1] = Not(stack[-1])
        elif token in _NEED:
            left = stack.pop()
            right = stack[-1]
            stack[-1] = Xor(left, right) if token == "^" else (And if token == "&" else Or)((left, right))
        else:
            leaf = leaves.get(token)
            if leaf is None:
                leaf = leaves[token] = Var(token[:-1], True) if token.endswith("'") else Var(token)
            stack.append(leaf)
    return stack[0]


@dataclass
class _Declaration:
    variable: Variable
    line: int


def read_slugsin(path: str) -> GR1Spec:
    text = read_user_file(path)
    return parse_slugsin(text, path)


def parse_slugsin(text: str, filename: str = "<slugsin>") -> GR1Spec:
    """The GR(1) spec a slugsin text describes; all variables are boolean."""
    reader = _Reader(text, filename)
    return reader.spec()


class _Reader:
    MAX_ERRORS = 20

    def __init__(self, text: str, filename: str):
        self.text = text
        self.filename = filename
        self.lines = text.splitlines()
        self.errors: list[Diagnostic] = []
        self.declarations: dict[str, _Declaration] = {}
        self.leaves: dict[tuple[str, bool], Var] = {}

    def span(self, line: int, col: int, width: int = 1) -> SourceSpan:
        return SourceSpan(self.filename, line, col, line, col + width)

    def error(self, message: str, line: int, col: int, width: int = 1, hint: str | None = None) -> None:
        self.errors.append(Diagnostic(message, self.span(line, col, width), hint=hint, source_text=self.text))

    def content_lines(self):
        """(line number, column of the first character, stripped text) of non-blank, non-comment lines."""
        for number, raw in enumerate(self.lines, 1):
            stripped = raw.strip()
            if stripped and not stripped.startswith("#"):
                yield number, len(raw) - len(raw.lstrip()) + 1, stripped

    def spec(self) -> GR1Spec:
        sections = self.sectioned()
        if self.errors:  # formulas in a mis-sectioned file would only add follow-on errors
            raise SemplanError(self.errors[: self.MAX_ERRORS])
        variables: list[Variable] = []
        for number, col, name, owner in sections["decl"]:
            if not valid_name(name):
                self.error(f"{name!r} is not a usable slugsin variable name", number, col, len(name),
                           hint="a name is one token without a prime, not an operator and not starting with $ ? # [")
            elif name in self.declarations:
                first = self.declarations[name].line
                self.error(f"variable {name} is declared twice (first at line {first})", number, col, len(name))
            else:
                v = Variable(name, owner, origin=self.span(number, col, len(name)))
                self.declarations[name] = _Declaration(v, number)
                variables.append(v)
        self.last_declaration = max((d.line for d in self.declarations.values()), default=0)
        parts: dict[str, list[Clause]] = {part: [] for part in FORMULA_SECTIONS.values()}
        plain_tokens = self.plain_tokens()
        for number, col, stripped, part in sections["formula"]:
            text = stripped if len(stripped) <= 80 else stripped[:77] + "..."
            origin = self.span(number, col, len(stripped))
            names = self.checked_names(number, part, plain_tokens)
            if names is not None:
                parts[part].append(PrefixClause(self.lines[number - 1], names, origin, text))
                continue
            formula = self.formula(number, part)
            if formula is not None:
                parts[part].append(Clause(formula, origin, text))
            if len(self.errors) >= self.MAX_ERRORS:
                break
        if self.errors:
            raise SemplanError(self.errors[: self.MAX_ERRORS])
        return GR1Spec(
            variables=tuple(variables),
            name=Path(self.filename).stem,
            metadata={"source": self.filename, "format": "slugsin"},
            **{part: tuple(clauses) for part, clauses in parts.items()},
        )

    def sectioned(self) -> dict[str, list]:
        """Sort content lines into declarations and formulas; report bad section headers."""
        sections: dict[str, list] = {"decl": [], "formula": []}
        current: str | None = None
        for number, col, stripped in self.content_lines():
            if stripped.startswith("["):
                if stripped in DECLARATION_SECTIONS or stripped in FORMULA_SECTIONS:
                    current = stripped
                else:
                    self.error(
                        f"section {stripped}: slugs-only extension not supported",
                        number, col, len(stripped),
                        hint="semplan reads the sections " + " ".join([*DECLARATION_SECTIONS, *FORMULA_SECTIONS]),
                    )
                    # the lines of an unsupported section are not read (the header is the error)
                    current = "skip"
                continue
            if current == "skip":
                continue
            if current is None:
                self.error("line outside any section", number, col, len(stripped),
                           hint="start the file with a section header such as [INPUT]")
            elif current in DECLARATION_SECTIONS:
                sections["decl"].append((number, col, stripped, DECLARATION_SECTIONS[current]))
            else:
                sections["formula"].append((number, col, stripped, FORMULA_SECTIONS[current]))
        return sections

    def plain_tokens(self) -> dict[str, frozenset[str]]:
        """Per part, the tokens a line without buffers may consist of: operators and the visible variables."""
        allowed: dict[str, set[str]] = {part: set(PLAIN_OPERATORS) for part in VISIBLE}
        for name, declaration in self.declarations.items():
            for part, visible in VISIBLE.items():
                for primed, token in ((False, name), (True, name + "'")):
                    if (declaration.variable.owner, primed) in visible:
                        allowed[part].add(token)
        return {part: frozenset(tokens) for part, tokens in allowed.items()}

    def checked_names(self, number: int, part: str, plain_tokens: dict[str, frozenset[str]]) -> tuple[str, ...] | None:
        """The variables of a well-formed line without buffers, in order of first appearance; None for any other line.

        A check of whole lines at C speed (a set of tokens, the running count
        of operands still needed), with no tree built. None also for lines
        above a declaration and for any line with an error: ``formula`` reads
        those, token by token, and reports their errors where they are.
        """
        raw = self.lines[number - 1]
        if "$" in raw or "?" in raw or number < self.last_declaration:
            return None
        tokens = raw.split()
        if not plain_tokens[part].issuperset(tokens):
            return None
        need = list(accumulate(map(_NEED.get, tokens, repeat(-1)), initial=1))
        if need[-1] != 0 or need.index(0) != len(tokens):  # complete at the last token, not before
            return None
        return tuple(dict.fromkeys(token[:-1] if token.endswith("'") else token
                                   for token in dict.fromkeys(tokens) if token not in PLAIN_OPERATORS))

    def leaf(self, token: str, number: int, col: int, part: str) -> Expr | None:
        primed = token.endswith("'")
        name = token[:-1] if primed else token
        declaration = self.declarations.get(name)
        if declaration is None or declaration.line > number:
            if token.startswith("#"):
                self.error("'#' starts a comment only at the beginning of a line", number, col, len(token))
            elif declaration is None:
                self.error(f"undeclared variable {name}", number, col, len(token),
                           hint="declare it under [INPUT] or [OUTPUT]")
            else:
                self.error(f"variable {name} is used before its declaration (line {declaration.line})",
                           number, col, len(token), hint="slugs needs [INPUT] and [OUTPUT] before the formulas")
            return None
        owner = declaration.variable.owner
        if (owner, primed) not in VISIBLE[part]:
            kind = {"env": "input", "sys": "output"}[owner]
            state = "next" if primed else "current"
            self.error(f"{PART_SECTIONS[part]} may not mention the {state} value of {kind} {name}",
                       number, col, len(token))
            return None
        key = (name, primed)
        if key not in self.leaves:
            self.leaves[key] = Var(name, primed)
        return self.leaves[key]

    def formula(self, number: int, part: str) -> Expr | None:
        """Parse one prefix formula line with an explicit stack; None after reporting an error."""
        raw = self.lines[number - 1]
        tokens = [(m.group(), m.start() + 1) for m in _TOKEN.finditer(raw)]
        # open operators: [token, col, operands so far, operands needed]; for "$" the operands
        # double as the buffer that "?" recalls from
        open_ops: list[list] = []
        position = 0
        while True:
            if position >= len(tokens):
                token, col = open_ops[-1][0], open_ops[-1][1]
                have, need = len(open_ops[-1][2]), open_ops[-1][3]
                self.error(f"formula ends early: '{token}' at column {col} has {have} of its {need} operands",
                           number, len(raw.rstrip()) + 1)
                return None
            token, col = tokens[position]
            position += 1
            counted = _COUNTED.fullmatch(token)
            if token in ("$", "?") or counted:
                if counted:
                    token, count_text, count_col = counted.group(1), counted.group(2), col + 1
                elif position < len(tokens) and _NUMBER.fullmatch(tokens[position][0]):
                    count_text, count_col = tokens[position]
                    position += 1
                else:
                    what = "the number of buffer elements" if token == "$" else "the index of a buffer element"
                    self.error(f"'{token}' must be followed by {what}", number, col)
                    return None
                if len(count_text.lstrip("0")) > len(str(len(tokens))):  # also keeps int() below Python's 4,300 digits
                    self.error(f"'{token}' is followed by a number larger than the line has tokens",
                               number, count_col, len(count_text))
                    return None
                count = int(count_text)
                if token == "$":
                    if count < 1:
                        self.error("a memory buffer needs at least one element", number, count_col, len(count_text))
                        return None
                    open_ops.append(["$", col, [], count])
                    continue
                buffer = next((op[2] for op in reversed(open_ops) if op[0] == "$"), None)
                if buffer is None:
                    self.error("'?' recalls a memory buffer element, but no '$' buffer is open here", number, col)
                    return None
                if count >= len(buffer):
                    complete = f"elements 0..{len(buffer) - 1} are" if buffer else "no element is"
                    self.error(f"'? {count}' recalls buffer element {count}, but only {complete} complete here",
                               number, col, count_col + len(count_text) - col)
                    return None
                value = buffer[count]
            elif token in ARITY:
                open_ops.append([token, col, [], ARITY[token]])
                continue
            elif token in ("1", "0"):
                value = TRUE if token == "1" else FALSE
            else:
                value = self.leaf(token, number, col, part)
                if value is None:
                    return None
            # the operand completes operators from the innermost outwards
            while open_ops:
                op = open_ops[-1]
                op[2].append(value)
                if len(op[2]) < op[3]:
                    break
                open_ops.pop()
                args = op[2]
                if op[0] == "!":
                    value = Not(args[0])
                elif op[0] == "&":
                    value = And((args[0], args[1]))
                elif op[0] == "|":
                    value = Or((args[0], args[1]))
                elif op[0] == "^":
                    value = Xor(args[0], args[1])
                else:  # "$": the value of a buffer is its last element
                    value = args[-1]
            if not open_ops:
                break
        if position < len(tokens):
            stray, col = tokens[position]
            self.error(f"stray text after a complete formula: '{stray}'", number, col, len(stray),
                       hint="one formula a line; the formula before this token is already complete")
            return None
        return value


# ---------------------------------------------------------------------------------------
# writing


def write_slugsin(spec: GR1Spec) -> str:
    """The spec as slugsin text slugs accepts: finite domains bit-blasted, shared nodes in ``$`` buffers."""
    from semplan.logic.bitblast import bitblast

    blasted, _ = bitblast(spec)
    owners = {v.name: v.owner for v in blasted.variables}
    for v in blasted.variables:
        if not valid_name(v.name):
            raise SemplanError(Diagnostic(f"variable name {v.name!r} cannot be written in slugsin", v.origin))
    for part, allowed in VISIBLE.items():
        for clause in blasted.part(part):
            for node in walk(clause.formula):
                if isinstance(node, Var) and (owners[node.name], node.primed) not in allowed:
                    kind = {"env": "input", "sys": "output"}[owners[node.name]]
                    state = "next" if node.primed else "current"
                    about = f" ({clause.text})" if clause.text else ""
                    raise SemplanError(Diagnostic(
                        f"{part} may not mention the {state} value of {kind} {node.name} in slugsin{about}",
                        clause.origin,
                    ))
    out: list[str] = []
    if spec.name:
        out.append(f"# {one_line(spec.name)}: written by semplan")
    for section, owner in DECLARATION_SECTIONS.items():
        out.append(section)
        out.extend(v.name for v in blasted.variables if v.owner == owner)
        out.append("")
    for section, part in FORMULA_SECTIONS.items():
        out.append(section)
        for clause in blasted.part(part):
            where = f"{clause.origin}: " if clause.origin else ""
            if where or clause.text:
                out.append(f"# {where}{one_line(clause.text)}".rstrip())
            out.append(prefix_formula(clause.formula))
        out.append("")
    return "\n".join(out)


def one_line(text: str) -> str:
    return " ".join(text.split())


def prefix_formula(root: Expr) -> str:
    """``root`` in slugs' prefix notation; nodes used more than once go into one ``$`` buffer."""
    uses: Counter[int] = Counter()
    for node in walk(root):
        for child in children(node):
            uses[id(child)] += 1
    shared = [n for n in _post_order(root) if uses[id(n)] > 1 and children(n)]
    if not shared:
        return " ".join(_tokens(root, {}))
    index = {id(n): i for i, n in enumerate(shared)}
    tokens = ["$", str(len(shared) + 1)]
    for n in shared:
        tokens.extend(_tokens(n, index))
    tokens.extend(_tokens(root, index))
    return " ".join(tokens)


def _post_order(root: Expr) -> list[Expr]:
    """Distinct nodes, children before parents (iteratively)."""
    order: list[Expr] = []
    done: set[int] = set()
    stack: list[tuple[Expr, bool]] = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in done:
            continue
        if expanded:
            done.add(id(node))
            order.append(node)
            continue
        stack.append((node, True))
        stack.extend((c, False) for c in reversed(children(node)) if id(c) not in done)
    return order


def _tokens(node: Expr, recall: dict[int, int]) -> list[str]:
    """Prefix tokens of one buffer element: nodes in ``recall`` (other than ``node``) become ``? i``."""
    tokens: list[str] = []
    pending: list[Expr] = [node]
    while pending:
        item = pending.pop()
        if item is not node and id(item) in recall:
            tokens.extend(("?", str(recall[id(item)])))
            continue
        if isinstance(item, Const):
            tokens.append("1" if item.value else "0")
        elif isinstance(item, Var):
            tokens.append(item.name + ("'" if item.primed else ""))
        elif isinstance(item, Not):
            tokens.append("!")
            pending.append(item.arg)
        elif isinstance(item, (And, Or)):
            if not item.args:
                tokens.append("1" if isinstance(item, And) else "0")
                continue
            tokens.extend(["&" if isinstance(item, And) else "|"] * (len(item.args) - 1))
            pending.extend(reversed(item.args))
        elif isinstance(item, Implies):
            tokens.extend(("|", "!"))
            pending.extend((item.right, item.left))
        elif isinstance(item, Iff):
            tokens.extend(("!", "^"))
            pending.extend((item.right, item.left))
        elif isinstance(item, Xor):
            tokens.append("^")
            pending.extend((item.right, item.left))
        else:
            raise TypeError(f"cannot write {type(item).__name__} in slugsin (bit-blast first)")
    return tokens
