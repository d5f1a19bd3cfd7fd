"""From the syntax tree to a :class:`GR1Spec`: names, types, the GR(1) form.

The compiler works in three passes over the statements of the spec and of
everything it includes: the world (map or declarations), the declarations
(variables), then the rules. Each rule becomes one or more clauses; a rule that
is not GR(1) is rejected with the reason and a way to say it that is. Errors are
collected per statement so one run reports every broken rule.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path

from semplan.errors import Diagnostic, SemplanError, SourceSpan, unquoted_outside
from semplan.logic.expr import (
    FALSE,
    TRUE,
    Compare,
    Expr,
    Iff,
    Implies,
    Not,
    Var,
    conj,
    disj,
    evaluate,
    prime,
    transform,
    variables_of,
)
from semplan.logic.gr1 import PARTS, BoolDomain, Clause, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.spec import ast, ltl
from semplan.spec.parser import RESET_HINT, STATEMENT_KEYWORDS, gc_paused, parse_text, read_source
from semplan.spec.relevance import always_satisfiable, reachable_regions
from semplan.spec.world import World, world_from_floorplan
from semplan.world.loader import load_floorplan, load_named_floorplan
from semplan.world.model import Floorplan

LOCATION = "location"
#: the pronoun that names the member of a rule's each-group ("after the robot opens each door, it is open")
PLACEHOLDER = "it"
#: verbs whose action puts its target somewhere: "put towel in laundry_basket"
PLACE_VERBS = ("put",)
#: deeper formulas are refused rather than risking Python's recursion limit
MAX_NESTING = 200
#: a run stops collecting after this many errors
MAX_ERRORS = 50

#: how the present tense reads (docs/language.md, "Timing"): semplan's own, and LTLMoP's (present = next state)
TIMINGS = ("semplan", "ltlmop")
#: the rules that are safety clauses; under LTLMoP's timing they bind the next state only
SAFETY_FORMS = ("always", "never", "do", "avoid", "if")
#: the words of the previous-step form
PAST_WORDS = ("was", "did", "previously")

WORLD_DECLS = (ast.DoorDecl, ast.ContainerDecl, ast.ObjectDecl, ast.ConnectsDecl)


def _did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _base_dir(file: str) -> Path:
    """Where paths written in ``file`` are relative to: its directory, or the working one for text."""
    return Path.cwd() if file.startswith("<") else Path(file).parent


#: how many files deep includes may nest; far beyond any real spec, well within Python's stack
MAX_INCLUDE_DEPTH = 64


#: what the files named in a spec must be called: nothing else (`.env`, a key file) is read as one
SPEC_SUFFIXES, MAP_SUFFIXES = (".spec",), (".yaml", ".yml")


def map_line_problem(written: str, target: Path) -> str | None:
    """Why the file a map line names (``target``, written ``written``) may not be read as a floorplan, else None.

    The rule of a spec's `map` line, which a robot file's `map:` follows too.
    """
    return _not_a_file(written, target) or _not_named_as(target, MAP_SUFFIXES, "a floorplan")


def _not_named_as(target: Path, suffixes: tuple[str, ...], kind: str) -> str | None:
    if target.suffix.lower() in suffixes:
        return None
    return f"expected {kind}, a {' or '.join(suffixes)} file"


def _not_a_file(written: str, target: Path) -> str | None:
    """Why a quoted file name cannot be read although ``target`` exists or nothing was named, else None."""
    if not written.strip():
        return "the file name is empty"
    if any(len(os.fsencode(part)) > 255 for part in target.parts):
        return "a part of the file name is longer than 255 bytes"
    try:
        if target.is_dir():
            return f"{target} is a directory, not a file"
    except OSError as exc:  # a folder on the way that may not be read
        return exc.strerror or str(exc)
    return None


def _verb_forms(verb: str) -> list[str]:
    """The verb as written and its base forms: grabs -> grab, closes -> close, carries -> carry."""
    forms = [verb]
    if verb.endswith("ies"):
        forms.append(verb[:-3] + "y")
    if verb.endswith("es"):
        forms.append(verb[:-2])
    if verb.endswith("s"):
        forms.append(verb[:-1])
    return forms


class _UnboundAction(SemplanError):
    """A rule about an action on a group member that has no such action; the member is left out of the rule."""

    def __init__(self, error: SemplanError):
        super().__init__(error.diagnostics)


# ---- sources and includes ------------------------------------------------


class _Sources:
    """The statements of a spec with its includes spliced in, and the text of every file."""

    def __init__(self, text: str, filename: str):
        self.texts: dict[str, str] = {filename: text}
        self.includes: list[str] = []
        self.statements: list[ast.Statement] = []
        main = parse_text(text, filename)
        root = self._key(filename)
        self._seen = {root} if root else set()
        #: files outside this folder that fail to parse are not quoted (an `include "/etc/shadow"`)
        self.folder = root.parent if root else Path.cwd().resolve()
        self._splice(main, [root] if root else [])

    def unquoted(self, exc: SemplanError, file: Path, written: str, span: SourceSpan | None, kind: str) -> SemplanError:
        """``exc`` (``file`` failed to parse as ``kind``) without ``file``'s text, when it lies outside :attr:`folder`.

        Only the position of the first problem is kept; the including line is
        what the caret shows. ``semplan --show-outside-files`` keeps the original.
        """
        return unquoted_outside(exc, file, self.folder, written, span, kind, self.texts.get(span.file) if span else None)

    @staticmethod
    def _key(filename: str) -> Path | None:
        return None if filename.startswith("<") else Path(filename).resolve()

    def _splice(self, spec: ast.SpecAST, stack: list[Path]) -> None:
        base = _base_dir(spec.file)
        for statement in spec.statements:
            if not isinstance(statement, ast.IncludeDecl):
                self.statements.append(statement)
                continue
            target = base / statement.path
            problem = _not_a_file(statement.path, target) or _not_named_as(target, SPEC_SUFFIXES, "a semplan spec")
            if problem:
                raise self.error(f"cannot include '{statement.path}': {problem}", statement.span)
            if not target.is_file():
                nearby = [p.name for p in target.parent.glob("*.spec")] if target.parent.is_dir() else []
                raise self.error(
                    f"cannot include '{statement.path}': no such file {target}",
                    statement.span,
                    _did_you_mean(target.name, nearby) or "include paths are relative to the including file",
                )
            key = target.resolve()
            if len(stack) >= MAX_INCLUDE_DEPTH:
                raise self.error(
                    f"cannot include '{statement.path}': includes are nested more than {MAX_INCLUDE_DEPTH} files deep",
                    statement.span, "include the shared files from one spec instead of through a chain",
                )
            if key in stack:
                chain = " -> ".join(p.name for p in stack[stack.index(key):] + [key])
                raise self.error(
                    f"include cycle: {chain}", statement.span, "a file must not include itself, directly or not"
                )
            if key in self._seen:
                continue  # already spliced in through another include
            self._seen.add(key)
            self.includes.append(str(key))
            text = read_source(str(target), statement.span)
            self.texts[str(target)] = text
            try:
                included = parse_text(text, str(target))
            except SemplanError as exc:
                raise self.unquoted(exc, target, statement.path, statement.span, "a semplan spec") from None
            self._splice(included, stack + [key])

    def error(self, message: str, span: SourceSpan | None, hint: str | None = None) -> SemplanError:
        text = self.texts.get(span.file) if span else None
        return SemplanError(Diagnostic(message, span, hint=hint, source_text=text))


# ---- the compiler --------------------------------------------------------


class _Compiler:
    def __init__(self, sources: _Sources, map_path: str | None, floorplan: Floorplan | None):
        self.sources = sources
        self.diagnostics: list[Diagnostic] = []
        self.parts: dict[str, list[Clause]] = {p: [] for p in PARTS}
        self.variables: dict[str, Variable] = {}
        #: every name in the spec's one namespace -> (what it is, where it was defined)
        self.declared: dict[str, tuple[str, SourceSpan | None]] = {}
        #: (verb, target) -> action variable
        self.actions: dict[tuple[str, str | None], str] = {}
        self.world = self._world(map_path, floorplan)
        # per-rule state: where each leaf was written, and the region bound to an each-group
        self._leaf_spans: dict[tuple[str, bool], SourceSpan] = {}
        self._leaves: set[tuple[str, bool]] = set()
        self._binding: dict[int, str] = {}
        #: the member the placeholder 'it' names while a rule is compiled for one member of its each-group
        self._member: str | None = None
        #: why the rule being compiled is a transition clause whose present tense reads the next state ("it says
        #: 'was'", or a safety rule under LTLMoP's timing); 'was' then reads the current state. Empty: it is not
        self._transition = ""
        #: a goal under LTLMoP's timing: every tense reads the current state, as LTLMoP's liveness does
        self._tenseless = False
        #: named groups of regions (``group corners is a, b``), in declaration order
        self.groups: dict[str, list[str]] = {}
        #: file -> its timing line, for the files that have one
        self._timings: dict[str, ast.TimingDecl] = {}
        self._start_rule: ast.StartRule | None = None
        #: set by _world_clauses: a user rule kept the robot out of a region the map lets it reach
        self._pruned_by_rules = False
        self._start_region: str | None = None
        #: the regions the start rule allows (none: anywhere)
        self._start_regions: list[str] = []
        #: owner -> its 'starts with false' rule
        self._false_starts: dict[str, ast.StartRule] = {}
        #: the initial conditions about the robot's location alone, checked against the map's start
        self._location_inits: list[tuple[Expr, SourceSpan]] = []
        #: the doors, containers and placements an `initially` rule sets: only those lose the map's initial state
        self._initially_set: set[str] = set()
        #: the inputs left out because no clause reads them: name, role and why
        self.left_out: list[dict] = []
        #: who the rules bind, for check syntax and the language server (see binding_notes)
        self.notes: list[dict] = []
        #: rule span -> the rule, its consequence and the inputs it reads, for a rule that became an assumption
        #: because its consequence reads only the environment (an each-rule gathers the inputs of every member)
        self._assumed_by_effect: dict[SourceSpan, tuple[ast.Rule, ast.Formula, list[str]]] = {}

    # ---- error helpers

    def error(self, message: str, span: SourceSpan | None, hint: str | None = None) -> SemplanError:
        return self.sources.error(message, span, hint)

    def _collect(self, items, handle) -> None:
        for item in items:
            if len(self.diagnostics) >= MAX_ERRORS:
                return
            try:
                handle(item)
            except SemplanError as exc:
                self.diagnostics.extend(exc.diagnostics)

    # ---- the world

    def _world(self, map_path: str | None, floorplan: Floorplan | None) -> World:
        map_decls = [s for s in self.sources.statements if isinstance(s, ast.MapDecl)]
        first_map = self._map_file(map_decls[0]) if map_decls else None
        for later in map_decls[1:]:
            later_map = self._map_file(later)
            if later_map.resolve() != first_map.resolve():
                same_text = later.path == map_decls[0].path
                raise self.error(
                    f"a second map '{later.path}'"
                    + (f" ({later_map.resolve()})" if same_text else "")
                    + f"; the spec already uses '{map_decls[0].path}'"
                    + (f" ({first_map.resolve()})" if same_text else ""),
                    later.span,
                    "a spec and the files it includes share one map; map paths are relative to the file they are in",
                )
        if floorplan is not None:
            world = world_from_floorplan(floorplan, str(Path(floorplan.path).resolve()) if floorplan.path else None)
        elif map_path is not None:
            world = self._load_map(self._existing_map(Path(), map_path, None))
        elif map_decls:
            first = map_decls[0]
            target = self._existing_map(_base_dir(first.span.file), first.path, first.span)
            floorplan = load_named_floorplan(target, self.sources.folder, first.path, first.span,
                                             self.sources.texts.get(first.span.file))
            world = world_from_floorplan(floorplan, str(target.resolve()))
        else:
            return self._declared_world()
        for statement in self.sources.statements:
            if isinstance(statement, WORLD_DECLS) or (
                isinstance(statement, ast.NamesDecl) and statement.kind == "region"
            ):
                self.diagnostics.append(
                    Diagnostic(
                        "the world comes from the map; this declaration would redefine it",
                        statement.span,
                        hint="remove this line, or remove the map to describe the world in the spec",
                        source_text=self.sources.texts.get(statement.span.file),
                    )
                )
        return world

    @staticmethod
    def _map_file(decl: ast.MapDecl) -> Path:
        return _base_dir(decl.span.file) / decl.path

    def _existing_map(self, base: Path, written: str, span: SourceSpan | None) -> Path:
        target = base / written
        # a map line in a spec is held to the naming rule, --map is not
        problem = map_line_problem(written, target) if span is not None else _not_a_file(written, target)
        if problem:
            raise self.error(f"cannot use the map '{written}': {problem}", span)
        if not target.is_file():
            raise self.error(f"map file not found: {target}", span)
        return target

    @staticmethod
    def _load_map(path: Path) -> World:
        return world_from_floorplan(load_floorplan(str(path)), str(path.resolve()))

    def _declared_world(self) -> World:
        world = World()
        statements = self.sources.statements

        def region_decl(s):
            if isinstance(s, ast.NamesDecl) and s.kind == "region":
                for name in s.names:
                    self._declare(name.text, "a region", name.span)
                    world.regions.append(name.text)
                    world.rooms.append(name.text)
                    world.origins[name.text] = name.span

        self._collect(statements, region_decl)

        def region(name: ast.Name) -> str:
            if name.text not in world.regions:
                raise self.error(
                    f"unknown region '{name.text}'",
                    name.span,
                    _did_you_mean(name.text, world.regions) or "declare it: regions " + name.text,
                )
            return name.text

        def world_decl(s):
            if isinstance(s, ast.DoorDecl):
                a, b = (region(n) for n in s.between)
                if a == b:
                    raise self.error(
                        f"door '{s.name.text}' must join two different regions, not {a} and {a}",
                        s.between[1].span,
                        "a door leads from one region into another; an area inside a room needs no door",
                    )
                self._declare(s.name.text, "a door", s.name.span)
                world.openables[s.name.text] = True
                world.openable_kind[s.name.text] = "door"
                world.door_joins[s.name.text] = (a, b)
                world.origins[s.name.text] = s.span
                world.add_connection(a, b, s.name.text)
            elif isinstance(s, ast.ContainerDecl):
                region(s.region)
                self._declare(s.name.text, "a container", s.name.span)
                world.openables[s.name.text] = False
                world.openable_kind[s.name.text] = "container"
                world.container_region[s.name.text] = s.region.text
                world.origins[s.name.text] = s.span
            elif isinstance(s, ast.ConnectsDecl):
                a = region(s.region)
                for other in s.neighbours:
                    if region(other) == a:
                        raise self.error(
                            f"'{a}' cannot connect to itself", other.span, "list the regions it leads to"
                        )
                    world.add_connection(a, other.text, None)

        self._collect(statements, world_decl)

        def object_decl(s):
            if isinstance(s, ast.ObjectDecl):
                where = s.location.text
                if where not in world.regions and world.openable_kind.get(where) != "container":
                    raise self.error(
                        f"'{where}' is neither a region nor a container",
                        s.location.span,
                        _did_you_mean(where, world.regions + list(world.openable_kind)),
                    )
                self._declare(s.name.text, "an object", s.name.span)
                world.objects[s.name.text] = where
                world.origins[s.name.text] = s.span

        self._collect(statements, object_decl)
        return world

    # ---- declarations

    def _declare(self, name: str, what: str, span: SourceSpan | None) -> None:
        if name in self.declared:
            first_what, first_span = self.declared[name]
            where = f" at {first_span}" if first_span else ""
            diagnostics = [
                Diagnostic(
                    f"'{name}' is already declared as {first_what}{where}",
                    span,
                    hint="every name (region, door, object, variable) must be unique",
                    source_text=self.sources.texts.get(span.file) if span else None,
                )
            ]
            if first_span:
                diagnostics.append(
                    Diagnostic(
                        "first declared here", first_span, "note", source_text=self.sources.texts.get(first_span.file)
                    )
                )
            raise SemplanError(diagnostics)
        self.declared[name] = (what, span)

    def _add_variable(self, variable: Variable, what: str) -> None:
        self._declare(variable.name, what, variable.origin)
        self.variables[variable.name] = variable

    def _world_variables(self) -> None:
        world = self.world
        if world.map_path is not None:
            for name in world.names():
                kind = world.kind_of(name)
                self.declared.setdefault(name, (f"{'an' if kind == 'object' else 'a'} {kind}", world.origins.get(name)))
        if world.regions:
            self._add_variable(
                Variable(LOCATION, "sys", EnumDomain(tuple(world.regions)), "location"), "the robot's location"
            )
        for name, kind in world.openable_kind.items():
            self._add_variable(
                Variable(f"{name}_open", "env", role="openable", target=name, origin=world.origins.get(name)),
                f"the open state of {kind} {name}",
            )

    def _declaration(self, statement) -> None:
        if isinstance(statement, ast.TimingDecl):
            self._timing_decl(statement)
        elif isinstance(statement, ast.GroupDecl):
            self._guard_reserved(statement.name)
            members = self._listed_regions(statement.members)
            self._declare(statement.name.text, "a group of regions", statement.name.span)
            self.groups[statement.name.text] = members
        elif isinstance(statement, ast.NamesDecl) and statement.kind != "region":
            role, owner = ("sensor", "env") if statement.kind == "sensor" else ("memory", "sys")
            for name in statement.names:
                self._guard_reserved(name)
                self._add_variable(Variable(name.text, owner, role=role, origin=name.span), f"a {role}")
        elif isinstance(statement, ast.ActionDecl):
            for item in statement.items:
                self._action_decl(item)
        elif isinstance(statement, ast.VariableDecl):
            self._guard_reserved(statement.name)
            domain = self._domain(statement)
            self._add_variable(
                Variable(statement.name.text, statement.owner, domain, "variable", origin=statement.name.span),
                "a robot variable" if statement.owner == "sys" else "an environment variable",
            )

    def _timing_decl(self, decl: ast.TimingDecl) -> None:
        if decl.timing.text not in TIMINGS:
            raise self.error(f"unknown timing '{decl.timing.text}'; the timings are {', '.join(TIMINGS)}",
                             decl.timing.span, _did_you_mean(decl.timing.text, TIMINGS))
        first = self._timings.setdefault(decl.span.file, decl)
        if first is not decl:
            raise self.error(f"the timing of this file is already given at {first.span}", decl.span,
                             "a file has one timing line")

    def _timing_of(self, rule: ast.Rule) -> str:
        decl = self._timings.get(rule.span.file)
        return decl.timing.text if decl else "semplan"

    def _guard_reserved(self, name: ast.Name) -> None:
        if name.text == LOCATION:
            raise self.error(
                f"'{LOCATION}' is reserved for the robot's region", name.span, "choose another name"
            )
        if name.text == PLACEHOLDER:
            raise self.error(
                f"'{PLACEHOLDER}' is reserved: it names the member of an 'each' group", name.span, "choose another name"
            )

    def _domain(self, decl: ast.VariableDecl):
        if decl.domain is None:
            return BoolDomain()
        if isinstance(decl.domain, ast.IntRange):
            if decl.domain.low > decl.domain.high:
                raise self.error(
                    f"empty range {decl.domain.low}..{decl.domain.high}",
                    decl.domain.span,
                    f"write the smaller bound first: {decl.domain.high}..{decl.domain.low}",
                )
            return IntDomain(decl.domain.low, decl.domain.high)
        values: list[str] = []
        for value in decl.domain:
            if value.text in values:
                raise self.error(f"'{value.text}' is listed twice", value.span)
            values.append(value.text)
        if len(values) < 2:
            raise self.error(
                f"'{decl.name.text}' needs at least two values", decl.span, "a variable with one value is a constant"
            )
        return EnumDomain(tuple(values))

    def _action_decl(self, item: ast.ActionItem) -> None:
        verb = item.verb.text
        if item.member is not None:
            member = item.member
            if member.kind != "each":
                what = member.what or "door"
                raise self.error(
                    f"an action is declared for every member of a group: write 'action {verb} each {what}'",
                    member.span,
                )
            for name in self._members_of(member):
                self._declare_action(verb, name, None, item.span)
            return
        target = item.target.text if item.target else None
        known = self.world.names()
        if target is not None and known and target not in known:
            raise self.error(
                f"unknown target '{target}' for action '{verb}'",
                item.target.span,
                _did_you_mean(target, known) or "an action acts on a region, door, container or object of the world",
            )
        if verb in PLACE_VERBS and item.place is None:
            example = next(iter(self.world.container_region), None) or next(iter(self.world.regions), "laundry_basket")
            raise self.error(
                f"'{verb}' needs the place it puts {target or 'its object'} in",
                item.span,
                f"write 'action {verb} {target or 'towel'} in {example}' (a container or region)",
            )
        place = None
        if item.place is not None:
            if verb not in PLACE_VERBS:
                raise self.error(
                    f"only {', '.join(PLACE_VERBS)} takes a place ('in {item.place.text}')",
                    item.place.span,
                    f"declare 'action {verb} {target}' without the place",
                )
            place = self._place(item.place)
            if known and self.world.kind_of(target) != "object":
                raise self.error(f"'{target}' is a {self.world.kind_of(target)}; only objects can be put somewhere",
                                 item.target.span)
        self._declare_action(verb, target, place, item.span)

    def _declare_action(self, verb: str, target: str | None, place: str | None, span: SourceSpan) -> None:
        """Action variable ``verb_target`` (``put_towel_in_basket`` with a place, whose ``target`` is 'towel in basket')."""
        key = f"{target} in {place}" if place else target
        name = f"{verb}_{target}_in_{place}" if place else f"{verb}_{target}" if target else verb
        self._add_variable(Variable(name, "sys", role="action", verb=verb, target=key, origin=span), "an action")
        self.actions[(verb, key)] = name

    def _place(self, name: ast.Name) -> str:
        """A place something can be put or lie in: a region or a container."""
        name = self._it(name)
        kind = self.world.kind_of(name.text)
        if self.world.names() and kind not in ("region", "container"):
            if kind is None:
                raise self._unknown(name, "region or container", self.world.regions + list(self.world.container_region))
            raise self.error(f"'{name.text}' is a {kind}; things are put in regions and containers", name.span)
        return name.text

    # ---- formulas

    def _record(self, name: str, primed: bool, span: SourceSpan) -> None:
        self._leaf_spans.setdefault((name, primed), span)
        self._leaves.add((name, primed))

    def formula(self, node: ast.Formula, primed: bool = False, depth: int = 0) -> Expr:
        """The GR(1) formula of ``node``; ``primed`` when it is read in the next state."""
        if depth > MAX_NESTING:
            raise self.error("formula nested too deeply", node.span, "split it into several rules")
        deeper = depth + 1
        if isinstance(node, ast.Nary):
            parts = [self.formula(a, primed, deeper) for a in node.args]
            return conj(parts) if node.op == "and" else disj(parts)
        if isinstance(node, ast.Unary):
            return self._unary(node, primed, deeper)
        if isinstance(node, ast.Binary):
            if node.op == "until":
                raise self.error(
                    "'until' is not GR(1)",
                    node.span,
                    "keep a memory proposition: set it with 'if ... then next m' and use it in the rules",
                )
            left, right = self.formula(node.left, primed, deeper), self.formula(node.right, primed, deeper)
            return Implies(left, right) if node.op == "implies" else Iff(left, right)
        if isinstance(node, ast.Ref):
            return self._bool_ref(node.name, primed)
        if isinstance(node, ast.ActionRef):
            return self._action_ref(node, primed)
        if isinstance(node, ast.OpenState):
            return self._open_state(node, primed)
        if isinstance(node, ast.Comparison):
            return self._comparison(node, primed)
        if isinstance(node, ast.InRegion):
            return self._in(node.group, primed, node.span, node.exact)
        if isinstance(node, ast.Moves):
            return self._moves(node, primed)
        if isinstance(node, ast.IsIn):
            return self._is_in(node, primed)
        if isinstance(node, ast.NextTo):
            return self._next_to(node, primed)
        if isinstance(node, ast.MovesThrough):
            return self._moves_through(node, primed)
        if isinstance(node, ast.Stay):
            return self._stay(node, primed)
        return TRUE if node.value else FALSE

    def _unary(self, node: ast.Unary, primed: bool, depth: int) -> Expr:
        if node.op == "not":
            return Not(self.formula(node.arg, primed, depth))
        if node.op == "was":
            return self._was(node, primed, depth)
        if node.op in ("rising", "falling"):
            return self._edge(node, primed, depth)
        if node.op == "next":
            if self._transition:
                raise self.error(
                    f"in this rule the present tense already reads the next state ({self._transition}), "
                    "so 'next' would look two steps ahead",
                    node.span,
                    "drop the 'next'; write 'was' (or 'did') for what holds in the step before",
                )
            if primed:
                raise self.error(
                    "'next' inside 'next' looks two steps ahead; GR(1) rules look one step ahead only",
                    node.span,
                    "introduce a memory proposition for the intermediate step",
                )
            return self.formula(node.arg, True, depth)
        if node.op == "always":
            raise self.error(
                "'always' inside a rule is not GR(1): a rule already holds at every step",
                node.span,
                "drop the inner 'always', or say 'if C then next P' for a consequence one step later",
            )
        if node.op == "persistence":
            raise self.error(
                "'eventually always' (persistence) is not GR(1)",
                node.span,
                "GR(1) goals recur: write 'infinitely often P', or 'always P' if it must hold throughout",
            )
        raise self.error(
            "'eventually' inside a rule is not GR(1)",
            node.span,
            "for a goal write 'infinitely often P', 'visit R' or 'when C, P' as its own rule",
        )

    def _was(self, node: ast.Unary, primed: bool, depth: int) -> Expr:
        """The previous step: the current state of a transition clause whose present is the next state."""
        if self._tenseless:
            return self.formula(node.arg, primed, depth)
        if not self._transition:
            raise self.error("'was' has no step before it here", node.span,
                             "an initial condition describes the first state; 'after A, P' reads A in the step before")
        if not primed:
            raise self.error("'was' inside 'was' looks two steps back; GR(1) rules see one step", node.span,
                             "keep a memory proposition for the earlier step")
        return self.formula(node.arg, False, depth)

    def _check_move(self, node, primed: bool, what: str = "a move") -> None:
        """A move (a stay, an edge) spans this step and the next: it is read where the present tense is."""
        if primed == bool(self._transition):
            return
        if primed:
            raise self.error(
                f"'next' before {what} looks two steps ahead; {what} already spans this step and the next",
                node.span,
                "drop the 'next'",
            )
        raise self.error(f"'was' before {what} looks two steps back; {what} already spans the step before and this one",
                         node.span, "drop the 'was'")

    def _edge(self, node: ast.Unary, primed: bool, depth: int) -> Expr:
        """``start of X``: ``¬X ∧ X'``; ``end of X``: ``X ∧ ¬X'``."""
        self._check_move(node, primed, f"'{'start' if node.op == 'rising' else 'end'} of'")
        now, then = self.formula(node.arg, False, depth), self.formula(node.arg, True, depth)
        return conj([Not(now), then]) if node.op == "rising" else conj([now, Not(then)])

    def _stay(self, node: ast.Stay, primed: bool) -> Expr:
        """``stay there``: for every region r, ``loc = r → loc' = r``."""
        self._check_move(node, primed, "'stay there'")
        if LOCATION not in self.variables:
            raise self.error("'stay there' needs regions", node.span, "add a map line or declare the regions")
        self._record(LOCATION, False, node.span)
        self._record(LOCATION, True, node.span)
        return conj(Implies(Compare(LOCATION, "==", r), Compare(LOCATION, "==", r, True)) for r in self.world.regions)

    def _kind_hint(self, name: str) -> str | None:
        kind = self.world.kind_of(name)
        if kind in ("door", "container"):
            return f"'{name}' is a {kind}; say whether it is open: '{name} is open'"
        if kind == "region":
            return f"'{name}' is a region; to say the robot is there, write 'in {name}'"
        if kind == "object":
            holding = f"has_{name}"
            if holding in self.variables:
                return f"'{name}' is an object; did you mean '{holding}'?"
            return f"'{name}' is an object; declare a sensor such as 'sensor {holding}'"
        return None

    def _unknown(self, name: ast.Name, what: str, choices: Iterable[str]) -> SemplanError:
        return self.error(f"unknown {what} '{name.text}'", name.span, _did_you_mean(name.text, choices))

    def _bool_ref(self, name: ast.Name, primed: bool) -> Expr:
        name = self._it(name)
        variable = self.variables.get(name.text)
        if variable is not None and variable.is_bool:
            self._record(name.text, primed, name.span)
            return Var(name.text, primed)
        if variable is not None:
            raise self.error(
                f"'{name.text}' is not a boolean: it takes {self._domain_text(variable)}",
                name.span,
                f"compare it, e.g. '{name.text} is {self._example_value(variable)}'",
            )
        hint = self._kind_hint(name.text)
        if hint:
            raise self.error(f"'{name.text}' is not a proposition", name.span, hint)
        if any(verb == name.text for verb, target in self.actions if target):
            targets = [t for v, t in self.actions if v == name.text and t]
            raise self.error(
                f"'{name.text}' is an action verb without its target", name.span, f"write '{name.text} {targets[0]}'"
            )
        booleans = [n for n, v in self.variables.items() if v.is_bool]
        raise self._unknown(name, "name", booleans)

    @staticmethod
    def _domain_text(variable: Variable) -> str:
        if isinstance(variable.domain, EnumDomain):
            return "the values " + ", ".join(variable.domain.values)
        if isinstance(variable.domain, IntDomain):
            return f"the numbers {variable.domain.low}..{variable.domain.high}"
        return "the values true and false"

    @staticmethod
    def _example_value(variable: Variable) -> str:
        if isinstance(variable.domain, EnumDomain):
            return variable.domain.values[0]
        return str(variable.domain.low)

    def _action_ref(self, node: ast.ActionRef, primed: bool) -> Expr:
        place = self._it(node.place).text if node.place is not None else None
        if isinstance(node.target, ast.Member) or (node.target is not None and node.target.text == PLACEHOLDER):
            return self._member_actions(node, place, primed)
        target = node.target.text if node.target else None
        name = self._action_name(node.verb.text, target, place)
        if name is not None:
            self._record(name, primed, node.span)
            return Var(name, primed)
        phrase = " ".join(w for w in (node.verb.text, target, place and f"in {place}") if w)
        verb = node.verb.text.lower()
        if target in ("open", "closed") and node.verb.text in self.world.openables:
            hint = f"write '{node.verb.text} is {target}'"
        elif verb in ("each", "any", "near", "between", "within"):
            hint = f"'{phrase}' is a group of regions; to say the robot is there, write 'in {phrase}'"
        elif verb in ("visit", "go"):
            hint = (f"'{node.verb.text}' starts a rule of its own and cannot stand inside a formula; "
                    f"a goal under a condition is written 'when <condition>, {phrase}'")
        elif verb in STATEMENT_KEYWORDS:
            hint = f"'{node.verb.text}' starts a rule of its own and cannot stand inside a formula"
        elif verb == "reset" and target == "on":
            hint = RESET_HINT
        else:
            phrases = [f"{v} {t}" if t else v for v, t in self.actions]
            hint = _did_you_mean(phrase, phrases) or "declare it: action " + phrase
        raise self.error(f"no action '{phrase}' is declared", node.span, hint)

    def _action_name(self, verb: str, target: str | None, place: str | None) -> str | None:
        """The declared action variable for a verb as written (maybe inflected), or None."""
        key = f"{target} in {place}" if place else target
        for form in _verb_forms(verb):
            name = self.actions.get((form, key))
            if name is not None:
                return name
        return None

    def _member_actions(self, node: ast.ActionRef, place: str | None, primed: bool) -> Expr:
        """An action on the members of a group: the member's action, or (for 'any', 'all') the disjunction
        (conjunction) of theirs; 'all' needs the action for every member."""
        found = []
        members = self._thing_names(node.target)
        every = _is_all(node.target)
        for member in members:
            name = self._action_name(node.verb.text, member.text, place)
            if name is not None:
                self._record(name, primed, node.span)
                found.append(Var(name, primed))
            elif every:
                verb = _verb_forms(node.verb.text)[-1]
                raise self.error(
                    f"no action '{verb} {member.text}' is declared, and 'all {node.target.what}s' needs it for "
                    f"every member", node.target.span, f"declare it, e.g. 'action {verb} each {node.target.what}'",
                )
        if not found:
            grouped = isinstance(node.target, ast.Member) and node.target.what is not None
            what = node.target.what if grouped else self.world.kind_of(members[0].text) or "member"
            phrase = " ".join(w for w in (node.verb.text, f"<{what}>", place and f"in {place}") if w)
            subject = f"any {what}" if grouped else f"'{members[0].text}'"
            raise _UnboundAction(self.error(
                f"no action '{phrase}' is declared for {subject}",
                node.span,
                f"declare it, e.g. 'action {_verb_forms(node.verb.text)[-1]} each {what}'",
            ))
        return _over_members(node.target, found)

    def _open_state(self, node: ast.OpenState, primed: bool) -> Expr:
        if isinstance(node.thing, ast.Member):
            states = [self._open_state(replace(node, thing=name), primed) for name in self._thing_names(node.thing)]
            return _over_members(node.thing, states)
        thing = self._it(node.thing).text
        variable = self.variables.get(thing)
        if thing not in self.world.openables and variable is not None and isinstance(variable.domain, EnumDomain):
            # 'open' and 'closed' are also fine enumeration values: mode is open, mode is not closed
            op = "!=" if node.negated else "=="
            return self._comparison(ast.Comparison(node.thing, op, node.state, node.span), primed)
        if thing not in self.world.openables:
            word = "open" if node.is_open else "closed"
            hint = _did_you_mean(thing, self.world.openables)
            if hint is None and thing in self.world.regions:
                hint = f"'{thing}' is a region; only doors and containers are {word}"
            raise self.error(f"'{thing}' is not a door or container, so it cannot be {word}", node.thing.span, hint)
        name = f"{thing}_open"
        self._record(name, primed, node.span)
        return Var(name, primed) if node.is_open else Not(Var(name, primed))

    def _is_in(self, node: ast.IsIn, primed: bool) -> Expr:
        place = self._place(node.place)
        found = []
        for thing in self._thing_names(node.thing):
            kind = self.world.kind_of(thing.text)
            if kind != "object":
                if kind is None:
                    raise self._unknown(thing, "object", self.world.objects)
                raise self.error(
                    f"'{thing.text}' is a {kind}; only objects lie in a place",
                    thing.span,
                    f"to say the robot is there, write 'in {thing.text}'" if kind == "region" else None,
                )
            name = self._placement(thing.text, place, node.span)
            self._record(name, primed, node.span)
            found.append(Var(name, primed))
        # 'any object is not in P' and 'all objects are not in P' both say that none is
        return Not(disj(found)) if node.negated else _over_members(node.thing, found)

    def _placement(self, obj: str, place: str, span: SourceSpan) -> str:
        """The input that says whether ``obj`` lies in ``place`` (the simulated world computes it); made on first use."""
        name = f"{obj}_in_{place}"
        existing = self.variables.get(name)
        if existing is None:
            self._add_variable(
                Variable(name, "env", role="placement", target=f"{obj} in {place}", origin=span),
                f"whether {obj} is in {place}",
            )
        elif existing.role != "placement":
            raise self.error(f"'{name}' is declared as {self.declared[name][0]}, so '{obj} is in {place}' cannot use it",
                             span, f"rename the {existing.role}")
        return name

    def _next_to(self, node: ast.NextTo, primed: bool) -> Expr:
        regions: list[str] = []
        for thing in self._thing_names(node.thing):
            kind = self.world.kind_of(thing.text)
            if kind == "region":
                raise self.error(f"'{thing.text}' is a region; to say the robot is there, write 'in {thing.text}'",
                                 thing.span)
            if kind is None:
                raise self._unknown(thing, "door, container or object", sorted(self.world.names()))
            regions.extend(self.world.reach(thing.text))
        self._record(LOCATION, primed, node.span)
        return disj(Compare(LOCATION, "==", r, primed) for r in dict.fromkeys(regions))

    def _moves_through(self, node: ast.MovesThrough, primed: bool) -> Expr:
        self._check_move(node, primed)
        passages = []
        for door in self._thing_names(node.door):
            kind = self.world.kind_of(door.text)
            if kind != "door":
                if kind is None:
                    raise self._unknown(door, "door", self.world.door_joins)
                raise self.error(f"'{door.text}' is a {kind}, not a door; the robot moves through doors", door.span)
            a, b = self.world.door_joins[door.text]
            passages += [(a, b), (b, a)]
        self._record(LOCATION, False, node.span)
        self._record(LOCATION, True, node.span)
        return disj(
            conj([Compare(LOCATION, "==", here), Compare(LOCATION, "==", there, True)]) for here, there in passages
        )

    # ---- groups of doors, containers and objects, and the placeholder

    def _it(self, name: ast.Name) -> ast.Name:
        """The name itself, or for the placeholder 'it' the member the rule is being compiled for."""
        if name.text != PLACEHOLDER:
            return name
        if self._member is None:
            raise self.error(
                f"'{PLACEHOLDER}' stands for the member of an 'each' group, and this rule has none",
                name.span,
                "write the name, or quantify the rule: after the robot opens each door, it is open",
            )
        return ast.Name(self._member, name.span)

    def _its(self, attribute: ast.Name, span: SourceSpan) -> str:
        """``its container`` (an object's container) or ``its region`` (where the member is)."""
        member = self._it(ast.Name(PLACEHOLDER, span)).text
        word = attribute.text
        if word == "container":
            place = self.world.objects.get(member)
            if place not in self.world.container_region:
                raise self.error(
                    f"'{member}' is in no container, so 'its container' names nothing",
                    span,
                    "restrict the group to objects in containers, e.g. 'each object in fridge_door'",
                )
            return place
        if word == "region":
            region = self.world.region_of(member)
            if region is None:
                raise self.error(f"'{member}' is a {self.world.kind_of(member)}; it has no one region", span,
                                 "a door joins two regions: say 'next to it'")
            return region
        raise self.error(f"'its {word}': 'its' names the member's container or region", attribute.span,
                         _did_you_mean(word, ("container", "region")))

    def _thing_names(self, thing: ast.Thing) -> list[ast.Name]:
        """The door, container or object names a thing stands for in the rule being compiled."""
        if isinstance(thing, ast.Name):
            return [self._it(thing)]
        if thing.kind == "its":
            return [ast.Name(self._its(thing.attribute, thing.span), thing.span)]
        if thing.is_each:
            return [ast.Name(self._binding[id(thing)], thing.span)]
        return [ast.Name(m, thing.span) for m in self._members_of(thing)]

    def _members_of(self, member: ast.Member) -> list[str]:
        """The members of ``each door``, ``any object in kitchen`` ..., in map order; none is an error."""
        members = self.world.members(member.what)
        where = ""
        if member.within is not None:
            place = self._place(member.within)
            members = [m for m in members if self.world.lies_in(m, place)]
            where = f" in {place}"
        if not members:
            raise self.error(f"there is no {member.what}{where}", member.span,
                             "the groups range over the doors, containers and objects of the map")
        return members

    def _comparison(self, node: ast.Comparison, primed: bool) -> Expr:
        name = node.var.text
        variable = self.variables.get(name)
        if variable is None:
            hint = self._kind_hint(name)
            if hint:
                raise self.error(f"'{name}' has no value to compare", node.var.span, hint)
            raise self._unknown(node.var, "variable", [n for n, v in self.variables.items() if not v.is_bool])
        value_text = node.value.text if isinstance(node.value, ast.Name) else str(node.value.value)
        if variable.is_bool:
            raise self.error(
                f"'{name}' is a boolean; it cannot be compared with '{value_text}'",
                node.span,
                f"use '{name}' or 'not {name}'",
            )
        domain = variable.domain
        other = self.variables.get(value_text) if isinstance(node.value, ast.Name) else None
        if other is not None and value_text not in _values(variable):
            return self._same_value(node, variable, other, primed)
        if isinstance(domain, EnumDomain):
            if not isinstance(node.value, ast.Name) or node.value.text not in domain.values:
                raise self.error(
                    f"'{value_text}' is not a value of '{name}', which takes {self._domain_text(variable)}",
                    node.value.span,
                    _did_you_mean(value_text, domain.values),
                )
            value: int | str = node.value.text
        else:
            if not isinstance(node.value, ast.Number) or not domain.low <= node.value.value <= domain.high:
                raise self.error(
                    f"'{value_text}' is not a value of '{name}', which takes {self._domain_text(variable)}",
                    node.value.span,
                )
            value = node.value.value
        self._record(name, primed, node.span)
        return Compare(name, node.op, value, primed)

    def _same_value(self, node: ast.Comparison, variable: Variable, other: Variable, primed: bool) -> Expr:
        """``location = target_location``: two variables over the same values agree (``!=``: they differ)."""
        if node.op not in ("==", "!="):
            raise self.error(f"two variables are compared with = or != only, not {node.op}", node.span,
                             f"compare each with a value, e.g. '{variable.name} {node.op} {self._example_value(variable)}'")
        if other.is_bool or set(_values(other)) != set(_values(variable)):  # the order the values are listed in is no matter
            raise self.error(
                f"'{variable.name}' takes {self._domain_text(variable)} but '{other.name}' takes "
                f"{self._domain_text(other)}; two variables can be equal only over the same values",
                node.value.span, f"declare '{other.name}' with the values of '{variable.name}'")
        self._record(variable.name, primed, node.span)
        self._record(other.name, primed, node.span)
        same = disj(conj([Compare(variable.name, "==", v, primed), Compare(other.name, "==", v, primed)])
                    for v in _values(variable))
        return same if node.op == "==" else Not(same)

    def _regions_of(self, group: ast.Group) -> list[str]:
        world = self.world
        if group.is_each:
            return [self._binding[id(group)]]
        if group.kind == "name":
            return self._listed_regions(group.names)
        if group.kind == "its":
            return [self._region(ast.Name(self._its(group.names[0], group.span), group.span))]
        if group.kind in ("between", "within", "near"):
            return self._locative(group)
        if group.kind in ("any_room", "any_region"):
            regions = world.rooms if group.kind == "any_room" else world.regions
            if not regions:
                raise self.error("there are no regions of that kind", group.span, "give a map or declare regions")
            return list(regions)
        return self._listed_regions(group.names)

    def _locative(self, group: ast.Group) -> list[str]:
        """The regions ``between A and B``, ``within D of R`` or ``near R`` on the map's polygons."""
        places = [self._region(name) for name in group.names]
        if not self.world.shapes:
            raise self.error(f"'{group.kind}' is found from the map's geometry, and this spec has no map",
                             group.span, "add a map line, or list the regions: any of (a, b)")
        if group.kind == "between":
            regions = self.world.between(*places)
        elif group.kind == "within":
            regions = self.world.within(group.distance, places[0])
        else:
            regions = self.world.near(places[0])
        if group.distance is not None and group.distance < 0:
            raise self.error("a distance is at least 0 metres", group.span)
        if not regions:
            raise self.error(f"no region of the map is {self._written(group.span)}", group.span,
                             "docs/language.md, 'Locatives', says how these regions are found")
        return regions

    def _listed_regions(self, names: Iterable[ast.Name]) -> list[str]:
        """The regions of a written list; a region listed twice is a slip (patrol a, b, a makes no third goal)."""
        regions: list[str] = []
        for name in names:
            for region in self.groups.get(name.text) or [self._region(name)]:
                if region in regions:
                    raise self.error(f"'{region}' is listed twice", name.span, "list each region once")
                regions.append(region)
        return regions

    def _region(self, name: ast.Name) -> str:
        name = self._it(name)
        if name.text in self.world.regions:
            return name.text
        kind = self.world.kind_of(name.text)
        if kind is not None:
            raise self.error(f"'{name.text}' is a {kind}, not a region", name.span)
        if not self.world.regions:
            raise self.error(
                f"unknown region '{name.text}': the spec has no regions",
                name.span,
                "add a map line or declare the regions: regions kitchen, bedroom",
            )
        if name.text in ("rooms", "regions"):
            one = name.text.removesuffix("s")
            raise self.error(f"unknown region '{name.text}'", name.span,
                             f"for every {one} write 'each {one}' (one per member) or 'any {one}'; 'all' and 'any' "
                             f"also take a named group (group corners is a, b)")
        raise self._unknown(name, "region", list(self.world.regions) + list(self.groups))

    def _in(self, group: ast.Group, primed: bool, span: SourceSpan, exact: bool = False) -> Expr:
        """``loc`` in the group's regions or, unless ``exact``, in an area nested in one of them."""
        regions = self._regions_of(group)
        if not exact:
            regions = list(dict.fromkeys(inner for region in regions for inner in self.world.inside(region)))
        self._record(LOCATION, primed, span)
        return disj(Compare(LOCATION, "==", r, primed) for r in regions)

    def _moves(self, node: ast.Moves, primed: bool) -> Expr:
        self._check_move(node, primed)
        if node.origin is None:
            here, there = Not(self._in(node.destination, False, node.span)), self._in(node.destination, True, node.span)
        elif node.destination is None:
            here, there = self._in(node.origin, False, node.span), Not(self._in(node.origin, True, node.span))
        else:
            here, there = self._in(node.origin, False, node.span), self._in(node.destination, True, node.span)
        return conj([here, there])

    # ---- rules

    def _rule(self, rule: ast.Rule | ast.StartRule) -> None:
        if isinstance(rule, ast.StartRule):
            self._start(rule)
            return
        each = [g for part in rule.parts for g in _each_groups(part)]
        if len(each) > 1:
            raise self.error(
                "only one 'each' group per rule", each[1].span, "use 'any' for the others or write several rules"
            )
        if not each:
            self._binding, self._member = {}, None
            self._compile_rule(rule, rule.text)
            return
        group = each[0]
        if isinstance(group, ast.Member):
            members = self._members_of(group)
        else:
            members = self.world.rooms if group.kind == "each_room" else self._listed_regions(group.names)
        unbound: _UnboundAction | None = None
        compiled: list[str] = []
        before = {part: len(clauses) for part, clauses in self.parts.items()}
        try:
            for member in members:
                self._binding, self._member = {id(group): member}, member
                sizes = {part: len(clauses) for part, clauses in self.parts.items()}
                try:
                    self._compile_rule(rule, f"{rule.text} [{member}]")
                    compiled.append(member)
                except _UnboundAction as exc:  # a rule about opening doors says nothing of doors it cannot open
                    unbound = unbound or exc
                    for part, size in sizes.items():
                        del self.parts[part][size:]
        finally:
            self._member = None
        if not compiled and unbound is not None:
            raise SemplanError(unbound.diagnostics)
        if rule.form != "patrol":  # a patrol lists its regions to make one goal each
            self._note_each(rule, group, compiled, before)

    def _note_each(self, rule: ast.Rule, group: ast.Group | ast.Member, members: list[str], before: dict) -> None:
        """Note an each-group in a goal or fairness assumption: one per member is not all of them at once."""
        part = next((p for p in ("sys_liveness", "env_liveness") if len(self.parts[p]) > before[p]), None)
        if part is None:  # safety and initial rules: one clause per member is the same as all at once
            return
        kind = "goal" if part == "sys_liveness" else "fairness assumption"
        written = self._written(group.span)
        message = (f"'{written}' makes one {kind} per member ({', '.join(members)}): each holds infinitely often "
                   f"on its own, not necessarily at the same time as the others")
        hint = None
        if isinstance(group, ast.Member):
            within = f" in {group.within.text}" if group.within else ""
            hint = f"for one {kind} that needs every member at once, write 'all {group.what}s{within}'"
        self._note("each", rule, message, hint)

    def _note(self, kind: str, rule: ast.Rule, message: str, hint: str | None) -> None:
        self.notes.append({"kind": kind, "rule": rule.text, "message": message, "hint": hint,
                           "span": rule.span.to_json()})

    def _written(self, span: SourceSpan) -> str:
        """The text of a one-line span as the user wrote it."""
        lines = self.sources.texts.get(span.file, "").splitlines()
        line = lines[span.line - 1] if 0 < span.line <= len(lines) else ""
        return line[span.col - 1:(span.end_col - 1) if span.end_col else None]

    def _start(self, rule: ast.StartRule) -> None:
        """Where the robot starts (the spec's start replaces the map's), and the 'with false' starts."""
        if rule.with_false:
            self._with_false(rule)
        if rule.group is None and not rule.anywhere:
            return
        if self._start_rule is not None:
            raise self.error(
                f"the start is already given at {self._start_rule.span}", rule.span, "keep one 'the robot starts in'"
            )
        self._start_rule = rule
        self._leaf_spans = {}
        if rule.anywhere:
            return
        if rule.group.is_each:
            raise self.error("the robot starts in one region: 'each' would make one start per member",
                             rule.group.span, "write 'any of (...)' for a start in any of them")
        regions = self._start_regions = self._regions_of(rule.group)
        self._start_region = regions[0] if len(regions) == 1 else None
        self._add("sys_init", disj(Compare(LOCATION, "==", r) for r in regions), rule.span, rule.text)

    def _with_false(self, rule: ast.StartRule) -> None:
        """Every action, memory and boolean robot variable off (the environment: every sensor and boolean
        environment variable), as LTLMoP's 'starts with false'; doors and containers keep the map's state."""
        first = self._false_starts.setdefault(rule.owner, rule)
        if first is not rule:
            raise self.error(f"'with false' is already given at {first.span}", rule.span)
        roles = ("action", "memory", "variable") if rule.owner == "sys" else ("sensor", "variable")
        for variable in list(self.variables.values()):
            if variable.owner == rule.owner and variable.is_bool and variable.role in roles:
                self._add(f"{rule.owner}_init", Not(Var(variable.name)), rule.span, rule.text)

    def _check_start_set(self) -> None:
        """Initial conditions on the location that leave no start region (the map's, or the start rule's) are an
        error at the one that empties the set, not an empty set of starts."""
        if self._start_rule is None:
            starts, given = [self.world.start_region] if self.world.start_region else [], "the map starts the robot"
        else:
            starts, given = self._start_regions, f"the start rule at {self._start_rule.span} starts the robot"
        if not starts:
            return
        for formula, span in self._location_inits:
            left = [r for r in starts if evaluate(formula, {LOCATION: r})]
            if not left:
                self.diagnostics.append(self.error(
                    f"{given} in {' or '.join(starts)}, which this initial condition excludes", span,
                    "to start elsewhere, say where: 'the robot starts in any of (...)' replaces the map's start",
                ).diagnostics[0])
                return
            starts = left

    def _compiled(self, node: ast.Formula, primed: bool = False) -> tuple[Expr, set[tuple[str, bool]]]:
        """The formula of ``node`` and the ``(variable, primed)`` leaves it was built from."""
        outer, self._leaves = self._leaves, set()
        formula = self.formula(node, primed or bool(self._transition))
        leaves = self._leaves
        self._leaves = outer | leaves
        return formula, leaves

    def _compile_rule(self, rule: ast.Rule, text: str) -> None:
        self._leaf_spans, self._leaves = {}, set()
        form, parts = rule.form, rule.parts
        self._tense(rule)
        owner = "env" if rule.assumed else "sys"
        if form in ("eventually", "persistence"):
            self._reject_top_level(rule)
        if form == "initially":
            self._initially(rule, text)
        elif form in ("set", "toggle"):
            self._memory_events(rule, text)
        elif form == "ltl":
            self._ltl(rule, text)
        elif form in ("always", "do", "avoid"):
            body, leaves = self._compiled(parts[0])
            self._safety(Not(body) if form == "avoid" else body, leaves, owner, rule, text)
        elif form == "never":
            forbidden, leaves = self._compiled(parts[0])
            if len(parts) == 1:
                self._safety(Not(forbidden), leaves, owner, rule, text)
            else:
                condition, more = self._compiled(parts[1])
                self._safety(Implies(forbidden, condition), leaves | more, owner, rule, text)
        elif form == "if":
            (condition, leaves), (then, more) = self._compiled(parts[0]), self._compiled(parts[1])
            self._safety(Implies(condition, then), leaves | more, owner, rule, text)
        elif form == "after":
            (trigger, leaves), (effect, more) = self._compiled(parts[0]), self._compiled(parts[1], primed=True)
            self._safety(Implies(trigger, effect), leaves | more, self._binds(rule, parts[1], more), rule, text)
        elif form in ("response", "when"):  # when reads its consequence now, the response form in the next step
            condition, leaves = self._compiled(parts[0])
            effect, more = self._compiled(parts[1], primed=form == "response")
            owner = self._binds(rule, parts[1], more)
            self._liveness(Implies(condition, effect), leaves | more, owner, rule, text)
        else:  # often, visit, patrol
            goal, leaves = self._compiled(parts[0])
            owner = self._binds(rule, parts[0], leaves) if form == "often" else "sys"
            self._liveness(goal, leaves, owner, rule, text)
            if len(parts) > 1:  # visit R and stay there: once in R, the robot stays where it is
                stay, more = self._compiled(parts[1])
                self._safety(Implies(goal, stay), leaves | more, "sys", rule, text)

    def _tense(self, rule: ast.Rule) -> None:
        """Which state the rule's present tense reads (docs/language.md, "Timing").

        A safety rule under LTLMoP's timing, and any rule that says 'was' under semplan's, is a transition
        clause: the present tense reads the next state and 'was' the current one. A goal under LTLMoP's timing
        reads every tense in the current state, as LTLMoP's liveness does. Initial rules, 'after', the
        memory events and inline LTL keep their own meaning under both.
        """
        ltlmop = self._timing_of(rule) == "ltlmop"
        own_tense = rule.form in ("initially", "after", "set", "toggle", "ltl")
        self._tenseless = ltlmop and not own_tense and rule.form not in SAFETY_FORMS
        self._transition = ""
        if ltlmop and rule.form in SAFETY_FORMS:
            self._transition = "the file's timing is ltlmop"
        elif not own_tense and not self._tenseless and (was := _first_was(rule)) is not None:
            word = next((w for w in self._written(was.span).lower().split() if w in PAST_WORDS), "was")
            self._transition = f"the rule says '{word}'"

    def _memory_events(self, rule: ast.Rule, text: str) -> None:
        """``m is set on A, reset on B``: ``m' ↔ ¬B ∧ (A ∨ m)`` (reset wins); ``m is toggled on T``:
        ``m' ↔ (m ⊕ T)``. The events are the step's, as in LTLMoP: inputs in the next state (what the robot
        senses as it moves), the robot's own variables in the current one (what it did)."""
        memory = rule.parts[0].name
        variable = self.variables.get(memory.text)
        if variable is None or variable.owner != "sys" or not variable.is_bool or variable.role == "action":
            what = f"is {self.declared[memory.text][0]}" if memory.text in self.declared else "is not declared"
            raise self.error(f"only a memory is set, reset or toggled, and '{memory.text}' {what}", memory.span,
                             f"declare it: memory {memory.text}")
        if rule.assumed:
            raise self.error("a memory is the robot's; its events cannot be assumed", rule.span, "drop 'assume'")
        events = [self._step_event(part) for part in rule.parts[1:]]
        now, then = Var(memory.text), Var(memory.text, True)
        if rule.form == "toggle":
            value = Not(Iff(now, events[0]))
        else:
            value = conj([Not(events[1]) if len(events) > 1 else TRUE, disj([events[0], now])])
        self._add("sys_safety", Iff(then, value), rule.span, text)

    def _step_event(self, node: ast.Formula) -> Expr:
        """An event of a memory rule: its inputs read in the next state, the robot's variables as written."""
        formula, _leaves = self._compiled(node)

        def step(leaf):
            name = leaf.var if isinstance(leaf, Compare) else leaf.name
            return prime(leaf) if self.variables[name].owner == "env" and not leaf.primed else leaf

        return transform(formula, step)

    def _ltl(self, rule: ast.Rule, text: str) -> None:
        """``ltl "..."``: each conjunct φ, []φ or []<>φ into the initial, safety or liveness part."""
        written = rule.parts[0]
        try:
            parts = ltl.gr1_parts(ltl.parse(written.text))
        except ltl.LtlError as exc:
            raise self._ltl_error(exc.message, written, exc.offset, ltl.token_length(written.text, exc.offset),
                                  exc.hint) from None
        owner = "env" if rule.assumed else "sys"
        for kind, body in parts:
            self._leaf_spans, self._leaves = {}, set()
            formula, leaves = self._ltl_formula(body, written, False), self._leaves
            if kind == "liveness":
                self._liveness(formula, leaves, owner, rule, text)
            elif kind == "safety":
                self._safety(formula, leaves, owner, rule, text)
            elif primed := self._leaf_of(leaves, None, True):
                raise self.error("a part without [] describes the first state; 'next' looks at the second",
                                 primed[1], "write [](...) for a rule at every step")
            elif owner == "env" and (robot := self._leaf_of(leaves, "sys", False)):
                raise self.error(f"an assumption about the first state can only be about the environment, but "
                                 f"'{robot[0]}' belongs to the robot", robot[1])
            else:
                self._add("env_init" if self._only_env(leaves) else f"{owner}_init", formula, rule.span, text)

    def _ltl_error(self, message: str, written: ast.LtlText, offset: int, length: int,
                   hint: str | None = None) -> SemplanError:
        col = written.span.col + 1 + offset  # after the opening quote
        return self.error(message, SourceSpan(written.span.file, written.span.line, col, written.span.line,
                                              col + length), hint)

    def _ltl_formula(self, node: ltl.Node, written: ast.LtlText, primed: bool) -> Expr:
        """The Expr of an inline LTL node: names are boolean variables or regions (exactly), e./s. prefixes
        (LTLMoP's compiled files) dropped; ``next`` one level deep."""
        if node.op == "next":
            if primed:
                raise self._ltl_error("'next' inside 'next' looks two steps ahead", written, node.offset, 4)
            return self._ltl_formula(node.args[0], written, True)
        if node.op == "const":
            return TRUE if node.value else FALSE
        if node.op in ("name", "compare"):
            return self._ltl_atom(node, written, primed)
        args = [self._ltl_formula(a, written, primed) for a in node.args]
        if node.op == "not":
            return Not(args[0])
        if node.op in ("and", "or"):
            return conj(args) if node.op == "and" else disj(args)
        return Implies(*args) if node.op == "implies" else Iff(*args)

    def _ltl_atom(self, node: ltl.Node, written: ast.LtlText, primed: bool) -> Expr:
        name = node.word.removeprefix("e.").removeprefix("s.")
        span = self._ltl_error("", written, node.offset, len(node.word)).diagnostics[0].span
        variable = self.variables.get(name)
        if node.op == "name" and variable is not None and variable.is_bool:
            self._record(name, primed, span)
            return Var(name, primed)
        if node.op == "name" and name in self.world.regions:
            self._record(LOCATION, primed, span)
            return Compare(LOCATION, "==", name, primed)
        if node.op == "compare" and variable is not None and not variable.is_bool and node.value in _values(variable):
            self._record(name, primed, span)
            return Compare(name, "==" if node.compare == "=" else "!=", node.value, primed)
        if node.op == "compare" and variable is not None:
            raise self._ltl_error(f"'{node.value}' is not a value of '{name}', which takes "
                                  f"{self._domain_text(variable)}", written, node.offset, len(node.word))
        choices = [n for n, v in self.variables.items() if v.is_bool] + list(self.world.regions)
        raise self._ltl_error(f"unknown proposition '{name}' in the LTL formula", written, node.offset,
                              len(node.word), _did_you_mean(name, choices)
                              or "the names are boolean variables (sensors, actions, memories) and regions")

    def _reject_top_level(self, rule: ast.Rule) -> None:
        if rule.form == "persistence":
            raise self.error(
                "'eventually always P' (persistence) is not GR(1)",
                rule.span,
                "GR(1) goals recur: write 'infinitely often P'; if P must hold throughout, 'always P'",
            )
        inner = rule.parts[0]
        if isinstance(inner, ast.Unary) and inner.op == "eventually":
            raise self.error("'eventually eventually' is just 'eventually'", inner.span)
        raise self.error(
            "'eventually P' (reach P once) is not a GR(1) goal",
            rule.span,
            "GR(1) goals recur: write 'infinitely often P' or 'visit R'; to reach P once, "
            "keep a memory proposition that stays true after P",
        )

    def _initially(self, rule: ast.Rule, text: str) -> None:
        body = rule.parts[0]
        conjuncts = body.args if isinstance(body, ast.Nary) and body.op == "and" else (body,)
        for conjunct in conjuncts:
            formula, leaves = self._compiled(conjunct)
            primed = self._leaf_of(leaves, None, True)
            if primed:
                raise self.error(
                    "an initial condition describes the first state; 'next' and moves look at the second",
                    primed[1],
                    "move it into a rule: if ... then next ...",
                )
            if self._only_env(leaves):
                self._initially_set |= {n for n, _ in leaves if self.variables[n].role in ("openable", "placement")}
                self._add("env_init", formula, rule.span, text)
            else:
                if {n for n, _ in leaves} == {LOCATION}:
                    self._location_inits.append((formula, conjunct.span))
                self._add("sys_init", formula, rule.span, text)

    def _only_env(self, leaves: set[tuple[str, bool]]) -> bool:
        return bool(leaves) and all(self.variables[n].owner == "env" for n, _ in leaves)

    def _binds(self, rule: ast.Rule, consequence: ast.Formula, effect: set[tuple[str, bool]]) -> str:
        """Who the rule binds: a consequence only the environment controls makes an assumption, anything else
        a guarantee, unless the rule starts with 'assume'. An assumption made so is noted (binding_notes)."""
        if rule.assumed:
            return "env"
        if not self._only_env(effect):
            return "sys"
        _rule, _consequence, inputs = self._assumed_by_effect.setdefault(rule.span, (rule, consequence, []))
        inputs.extend(n for n, _ in sorted(effect, key=lambda leaf: self._leaf_spans[leaf].col) if n not in inputs)
        return "env"

    def _note_assumptions(self) -> None:
        """The notes for the rules that became assumptions because their consequence reads only the environment."""
        for rule, consequence, inputs in self._assumed_by_effect.values():
            message = (f"this rule is an assumption about the environment, not a task for the robot: "
                       f"'{self._written(consequence.span)}' mentions only what the environment reports "
                       f"({', '.join(inputs)})")
            self._note("assumption", rule, message,
                       "write 'assume' in front to say so; to make it the robot's task, say what the robot does "
                       "or where it is")

    def _leaf_of(
        self, leaves: set[tuple[str, bool]], owner: str | None, primed: bool | None
    ) -> tuple[str, SourceSpan] | None:
        """The first-written leaf owned by ``owner`` (None: anyone) in the given state (None: either)."""
        found = [
            (self._leaf_spans[(name, p)], name)
            for name, p in leaves
            if (primed is None or p == primed) and (owner is None or self.variables[name].owner == owner)
        ]
        if not found:
            return None
        span, name = min(found, key=lambda f: (f[0].line, f[0].col))
        return name, span

    def _safety(self, body: Expr, leaves: set, owner: str, rule: ast.Rule, text: str) -> None:
        invariant = not self._transition and not any(p for _, p in leaves)
        if owner == "env":
            robot = self._leaf_of(leaves, "sys", None if invariant else True)
            if robot and invariant:
                raise self.error(
                    f"an assumption that holds at every step can only be about the environment, "
                    f"but '{robot[0]}' belongs to the robot",
                    robot[1],
                    "to say how the world reacts to the robot, write: assume if <robot condition> then next <...>",
                )
            if robot:
                raise self.error(
                    f"an assumption cannot constrain what the robot does next ('{robot[0]}' in the next step)"
                    + _assumed_because(rule),
                    robot[1],
                    "assumptions may read the robot's current state only; state it as a robot rule instead",
                )
        elif leaves and self._leaf_of(leaves, "sys", False if invariant else True) is None:
            if not invariant and not any(p for _, p in leaves):
                raise self.error(
                    "the robot cannot make this true: every part of it is about the step before "
                    "('was', 'did', 'previously'), which is over when the rule is checked",
                    rule.span,
                    "say what the robot does or where it is now: the present tense reads the step it moves to",
                )
            raise self.error(
                "the robot cannot make this true: it constrains only what the environment reports",
                rule.span,
                "if the world guarantees it, start the rule with 'assume'",
            )
        if invariant:
            self._add(f"{owner}_init", body, rule.span, text)
            body = prime(body)
        self._add(f"{owner}_safety", body, rule.span, text)

    def _liveness(self, body: Expr, leaves: set, owner: str, rule: ast.Rule, text: str) -> None:
        """A goal, or a fairness assumption (a goal about the environment alone is one: see _binds)."""
        if owner == "env":
            robot = self._leaf_of(leaves, "sys", True)
            if robot:
                raise self.error(
                    f"an assumption cannot constrain what the robot does next ('{robot[0]}' in the next step)"
                    + _assumed_because(rule),
                    robot[1],
                    "fairness assumptions may read the robot's current state only",
                )
        self._add(f"{owner}_liveness", body, rule.span, text)

    def _add(self, part: str, formula: Expr, origin: SourceSpan | None, text: str) -> None:
        self.parts[part].append(Clause(formula, origin, text))

    # ---- generated clauses

    def _world_clauses(self, by_rules: bool = True) -> dict[str, list[Clause]]:
        """The clauses the map implies; with ``by_rules``, none for doors into regions the user's rules forbid."""
        world = self.world
        generated: dict[str, list[Clause]] = {p: [] for p in PARTS}
        # also when the spec's start equals the map's: diagnosis may drop the user's line, never the map's start
        if world.start_region is not None and (self._start_rule is None or self._start_region == world.start_region):
            generated["sys_init"].append(
                Clause(Compare(LOCATION, "==", world.start_region), None,
                       f"the robot starts in {world.start_region} (where the map puts it)")
            )
        for region, neighbours in world.neighbours().items():
            targets = [region] + neighbours
            description = ", ".join(neighbours) if neighbours else "nothing: the robot stays"
            generated["sys_safety"].append(
                Clause(
                    Implies(Compare(LOCATION, "==", region), disj(Compare(LOCATION, "==", t, True) for t in targets)),
                    world.origins.get(region),
                    f"movement: {region} connects to {description}",
                )
            )
        reachable = self._reachable(generated["sys_init"], by_rules)
        if by_rules:  # whether the user's rules pruned anything the map alone would keep
            self._pruned_by_rules = reachable != self._reachable(generated["sys_init"], False)
        for a, b, door in world.connections:
            if door is None or a not in reachable or b not in reachable:
                continue
            for here, there in ((a, b), (b, a)):
                generated["sys_safety"].append(
                    Clause(
                        Implies(conj([Compare(LOCATION, "==", here), Not(Var(f"{door}_open"))]),
                                Compare(LOCATION, "!=", there, True)),
                        world.origins.get(door),
                        f"door {door} closed blocks {here} -> {there}",
                    )
                )
        self._leave_out_unread(generated, reachable)
        generated["env_init"] = self._initial_world_inputs()
        return generated

    def _reachable(self, generated_init: list[Clause], by_rules: bool = True) -> set[str]:
        """The regions the robot can be in (see semplan.spec.relevance); every region without a map or regions."""
        if LOCATION not in self.variables:
            return set()
        return reachable_regions(
            self.world.neighbours(),
            LOCATION,
            [c.formula for c in generated_init + self.parts["sys_init"]],
            [c.formula for c in self.parts["sys_safety"]] if by_rules else [],
        )

    def _leave_out_unread(self, generated: dict[str, list[Clause]], reachable: set[str]) -> None:
        """Drop the inputs nothing the robot must do depends on: a container nobody opens or grabs from, a
        door that blocks no move the robot can make, a sensor no rule mentions; with them go their initial
        values and the assumptions that only they are about, when the environment can always keep those."""
        def names(clauses: Iterable[Clause]) -> set[str]:
            return {n for clause in clauses for n, _ in variables_of(clause.formula)}

        read = names(c for part in ("sys_init", "sys_safety", "sys_liveness", "env_liveness")
                     for c in self.parts[part] + generated[part])
        #: input -> the assumptions (part, clause) that mention it
        assumed: dict[str, list[tuple[str, Clause]]] = {}
        for part in ("env_init", "env_safety"):
            for clause in self.parts[part]:
                inputs = {n for n in names([clause]) if self.variables[n].owner == "env"}
                if len(inputs) > 1:  # an assumption relating two inputs keeps both
                    read |= inputs
                for name in inputs:
                    assumed.setdefault(name, []).append((part, clause))
        domains = {n: _values(v) for n, v in self.variables.items()}
        order = {n: {x: i for i, x in enumerate(v.domain.values)}
                 for n, v in self.variables.items() if isinstance(v.domain, EnumDomain)}
        for name, variable in list(self.variables.items()):
            if variable.owner != "env" or variable.role not in ("openable", "sensor") or name in read:
                continue
            own = assumed.get(name, [])
            if own:
                from_map = self._map_initial(variable)
                init = [c.formula for part, c in own if part == "env_init"] + ([from_map.formula] if from_map else [])
                safety = [c.formula for part, c in own if part == "env_safety"]
                if not always_satisfiable(init, safety, name, domains, order):
                    continue
                for part, clause in own:
                    self.parts[part] = [c for c in self.parts[part] if c is not clause]
                why = "read only by assumptions the environment can always keep"
            else:
                why = "no rule reads it"
            joins = self.world.door_joins.get(variable.target) if variable.role == "openable" else None
            unused = [r for r in joins or () if r not in reachable]
            if unused:
                why += f" (it leads into {unused[0]}, where the robot never goes)"
            del self.variables[name]
            self.left_out.append({"name": name, "role": variable.role, "why": why})

    def _initial_world_inputs(self) -> list[Clause]:
        """The initial states of the doors, containers and placements the map gives (see :meth:`_map_initial`)."""
        return [c for c in map(self._map_initial, self.variables.values()) if c is not None]

    def _map_initial(self, variable: Variable) -> Clause | None:
        """The map's initial state of a door, container or placement, unless an `initially` rule sets it; an
        assumption invariant that mentions it (its initial half is env_init too) keeps the map's beside it."""
        if variable.name in self._initially_set or variable.role not in ("openable", "placement"):
            return None
        world = self.world
        source = "the map" if world.map_path else "its declaration"
        thing, _, place = variable.target.partition(" in ")
        if variable.role == "openable":
            holds = world.openables[thing]
            text = f"initially {thing} is {'open' if holds else 'closed'} (from {source})"
        else:
            holds = world.lies_in(thing, place)
            text = f"initially {thing} is {'' if holds else 'not '}in {place} (from {source})"
        return Clause(Var(variable.name) if holds else Not(Var(variable.name)), world.origins.get(thing), text)

    # ---- driver

    def run(self, name: str, metadata: dict) -> GR1Spec:
        statements = self.sources.statements
        self._world_variables()
        self._collect(statements, self._declaration)
        rules = [s for s in statements if isinstance(s, (ast.Rule, ast.StartRule))]
        self._collect(rules, self._rule)
        self._check_start_set()
        if self.diagnostics:
            raise SemplanError(self.diagnostics)
        self._note_assumptions()
        self.notes.sort(key=lambda n: (n["span"]["file"], n["span"]["line"], n["kind"]))
        rules = (dict(self.variables), {p: list(c) for p, c in self.parts.items()})
        generated = self._world_clauses()
        metadata = {**metadata, "left_out": self.left_out, "notes": self.notes,
                    "start_region": self._start_region if self._start_rule else self.world.start_region}
        spec = self._spec(name, metadata, generated)
        if not self._pruned_by_rules:  # the world's clauses depend on the rules only through the regions reached
            return spec
        pruned = (self.variables, self.parts, self.left_out)
        self.variables, self.parts, self.left_out = dict(rules[0]), {p: list(c) for p, c in rules[1].items()}, []
        unpruned = self._spec(name, metadata, self._world_clauses(by_rules=False))
        self.variables, self.parts, self.left_out = pruned
        if unpruned.variables == spec.variables and all(unpruned.part(p) == spec.part(p) for p in PARTS):
            return spec
        return replace(spec, unpruned=unpruned)

    def _spec(self, name: str, metadata: dict, generated: dict[str, list[Clause]]) -> GR1Spec:
        return GR1Spec(
            variables=tuple(self.variables.values()),
            **{p: tuple(generated[p] + self.parts[p]) for p in PARTS},
            name=name,
            metadata=metadata,
        )


def _values(variable: Variable) -> tuple:
    """Every value of a variable, in domain order."""
    if isinstance(variable.domain, EnumDomain):
        return variable.domain.values
    if isinstance(variable.domain, IntDomain):
        return tuple(range(variable.domain.low, variable.domain.high + 1))
    return (False, True)


def _assumed_because(rule: ast.Rule) -> str:
    """Why a rule without 'assume' is an assumption, for the errors about assumptions."""
    return "" if rule.assumed else "; the rule is an assumption because what it requires mentions only the environment"


def _is_all(thing: ast.Thing | None) -> bool:
    return isinstance(thing, ast.Member) and thing.kind == "all"


def _over_members(thing: ast.Thing, formulas: list[Expr]) -> Expr:
    """The formulas about the members a thing stands for, combined: all at once for 'all', else any of them."""
    return conj(formulas) if _is_all(thing) else disj(formulas)


def _subnodes(node: ast.Formula) -> Iterable[ast.Formula | ast.Group | ast.Member]:
    """The node and every formula, region group and member group inside it, in writing order."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        if isinstance(n, ast.InRegion):
            stack.append(n.group)
        elif isinstance(n, ast.Moves):
            stack.extend(g for g in (n.destination, n.origin) if g is not None)
        elif isinstance(n, ast.ActionRef):
            if n.target is not None:
                stack.append(n.target)
        elif isinstance(n, (ast.OpenState, ast.IsIn, ast.NextTo)):
            stack.append(n.thing)
        elif isinstance(n, ast.MovesThrough):
            stack.append(n.door)
        elif isinstance(n, ast.Unary):
            stack.append(n.arg)
        elif isinstance(n, ast.Nary):
            stack.extend(reversed(n.args))
        elif isinstance(n, ast.Binary):
            stack.extend((n.right, n.left))


def _each_groups(node: ast.Formula) -> Iterable[ast.Group | ast.Member]:
    """The each-groups (of regions, doors, containers or objects) a formula mentions, in writing order."""
    return (n for n in _subnodes(node) if isinstance(n, (ast.Group, ast.Member)) and n.is_each)


def _first_was(rule: ast.Rule) -> ast.Unary | None:
    """The first previous-step form (was, did, previously) a rule mentions."""
    return next((n for part in rule.parts for n in _subnodes(part) if isinstance(n, ast.Unary) and n.op == "was"), None)


def binding_notes(spec: GR1Spec) -> list[Diagnostic]:
    """Who the rules bind, as notes at their rules: each rule that became an environment assumption because
    its consequence reads only the environment, and each 'each' in a goal that became one goal per member."""
    return [
        Diagnostic(note["message"], SourceSpan(**note["span"]), "note", note["hint"])
        for note in spec.metadata.get("notes", ())
    ]


def compile_text(
    text: str, filename: str = "<string>", map_path: str | None = None, floorplan: Floorplan | None = None
) -> GR1Spec:
    """Compile spec text; includes and the map line are resolved relative to ``filename``."""
    with gc_paused():
        sources = _Sources(text, filename)
        compiler = _Compiler(sources, map_path, floorplan)
        spec_file = filename if filename.startswith("<") else str(Path(filename).resolve())
        metadata = {"map": compiler.world.map_path, "spec_file": spec_file, "includes": list(sources.includes)}
        name = filename if filename.startswith("<") else Path(filename).stem
        return compiler.run(name, metadata)


def compile_file(path: str, map_path: str | None = None) -> GR1Spec:
    """Parse ``path``, follow its includes, load its map (or ``map_path``), check and compile it."""
    return compile_text(read_source(path), path, map_path)
