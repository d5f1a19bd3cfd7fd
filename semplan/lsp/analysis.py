"""What the language server knows about a spec buffer, computed from text and paths alone.

Nothing here speaks LSP: positions are the spec's own (lines and columns from
1, code points), so the editor-facing layer only converts. While the user types
the buffer is often broken; :func:`statements_of` then parses line by line
(every statement is one line), so completion and definitions keep working
from the lines that do parse.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from stat import S_ISREG

from semplan.errors import Diagnostic, SemplanError, SourceSpan
from semplan.logic.gr1 import PARTS, Clause, GR1Spec
from semplan.lsp.ltl import render_clause
from semplan.lsp.transport import MAX_FILE_BYTES, UnreadableDocument, read_regular_file
from semplan.spec import ast
from semplan.spec.compiler import binding_notes, compile_text
from semplan.spec.format import keywords
from semplan.spec.parser import parse_text
from semplan.spec.world import world_from_floorplan
from semplan.world.model import Floorplan

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: lines parsed together after a syntax error (see statements_of)
RECOVERY_WINDOW = 16


@dataclass(frozen=True)
class Symbol:
    """A name the spec may use and where it is defined (a spec line or a map's YAML line)."""

    name: str
    #: sensor, memory, action, variable, value, region, group (of regions), door, container, object, open-state
    kind: str
    span: SourceSpan | None
    detail: str = ""


@dataclass
class SymbolTable:
    """The names visible in a buffer: its declarations, its includes', and its map's."""

    symbols: dict[str, list[Symbol]] = field(default_factory=dict)
    #: the floorplan named by the first map line, when it loads
    map_path: Path | None = None
    floorplan: Floorplan | None = None
    #: (line in the buffer, file) for each include and map line of the buffer itself
    references: list[tuple[int, Path]] = field(default_factory=list)
    #: every file reached from the buffer (resolved) -> the buffer line whose include or map leads to it
    brought_in_by: dict[Path, int] = field(default_factory=dict)

    def add(self, symbol: Symbol) -> None:
        self.symbols.setdefault(symbol.name, []).append(symbol)

    def lookup(self, name: str) -> list[Symbol]:
        return self.symbols.get(name, [])


class FloorplanCache:
    """Loaded floorplans keyed by path, reloaded when the file changes on disk."""

    def __init__(self) -> None:
        self._plans: dict[Path, tuple[tuple[int, int], Floorplan | None]] = {}

    def get(self, path: Path) -> Floorplan | None:
        """The floorplan, or None when it does not load (the compiler then reports why)."""
        from semplan.world.loader import load_floorplan

        try:
            stat = path.stat()
        except (OSError, ValueError):  # ValueError: a NUL byte in the name
            return None
        if not S_ISREG(stat.st_mode) or stat.st_size > MAX_FILE_BYTES:
            return None  # a device or FIFO would never finish loading
        key = file_key(path)
        stamp = (stat.st_mtime_ns, stat.st_size)
        cached = self._plans.get(key)
        if cached is None or cached[0] != stamp:
            try:
                plan = load_floorplan(str(path))
            except SemplanError:
                plan = None
            cached = self._plans[key] = (stamp, plan)
        return cached[1]


def file_key(path: Path) -> Path:
    """``path`` resolved, to tell files apart; as written when it cannot be resolved (a symlink loop,
    a NUL byte), so that the analysis goes on and the compiler's error about the line shows."""
    try:
        return path.resolve()
    except (OSError, RuntimeError, ValueError):
        return path


def relative_to(spec_file: str, written: str) -> Path:
    """Where an include or map line points: relative to the file it is written in (as the compiler reads it)."""
    base = Path.cwd() if spec_file.startswith("<") else Path(spec_file).parent
    return base / written


def statements_of(text: str, filename: str) -> list[ast.Statement]:
    """The statements of ``text``; with syntax errors, those of every line outside the broken ones.

    A statement is one line, so the lines before the one a syntax error points
    at parse on their own. After an error the search goes on in a window of
    RECOVERY_WINDOW lines that doubles while it parses: few errors cost a few
    parses, and an error on every line one short parse per line, so the cost
    stays linear in the buffer's size (bench/editor.py).
    """
    lines = text.splitlines()
    statements: list[ast.Statement] = []
    start, window = 0, max(len(lines), 1)  # the first try is the whole buffer
    while start < len(lines):
        end = min(start + window, len(lines))
        try:
            statements.extend(parse_text("\n".join(lines[start:end]), filename, first_line=start + 1).statements)
        except SemplanError as exc:
            span = exc.diagnostics[0].span
            broken = min(max((span.line if span else end) - 1, start), end - 1)
            if broken > start:
                window = broken - start  # the lines before the error, on their own
            else:
                start, window = start + 1, RECOVERY_WINDOW
            continue
        start, window = end, 2 * window
    return sorted(statements, key=lambda s: (s.span.line, s.span.col))


def _read(path: Path) -> str | None:
    """An included file's text; None for one that is missing, special (a FIFO, a device) or too large."""
    try:
        return read_regular_file(path)
    except UnreadableDocument:
        return None


def _declarations(statements: Iterable[ast.Statement], table: SymbolTable) -> None:
    for s in statements:
        if isinstance(s, ast.NamesDecl):
            for name in s.names:
                table.add(Symbol(name.text, s.kind, name.span))
        elif isinstance(s, ast.ActionDecl):
            for item in s.items:
                written = item.verb.text + (f" {item.target.text}" if item.target else "")
                table.add(Symbol(item.verb.text, "action", item.span, written))
        elif isinstance(s, ast.VariableDecl):
            owner = "robot" if s.owner == "sys" else "environment"
            table.add(Symbol(s.name.text, "variable", s.name.span, f"{owner} variable"))
            if isinstance(s.domain, tuple):
                for value in s.domain:
                    table.add(Symbol(value.text, "value", value.span, f"a value of {s.name.text}"))
        elif isinstance(s, ast.DoorDecl):
            table.add(Symbol(s.name.text, "door", s.name.span, f"between {s.between[0].text} and {s.between[1].text}"))
        elif isinstance(s, ast.ContainerDecl):
            table.add(Symbol(s.name.text, "container", s.name.span, f"in {s.region.text}"))
        elif isinstance(s, ast.ObjectDecl):
            table.add(Symbol(s.name.text, "object", s.name.span, f"in {s.location.text}"))
        elif isinstance(s, ast.GroupDecl):
            table.add(Symbol(s.name.text, "group", s.name.span, "regions " + ", ".join(m.text for m in s.members)))


def _map_symbols(plan: Floorplan, path: Path, table: SymbolTable) -> None:
    world = world_from_floorplan(plan, str(path))
    for region in plan.regions:
        inside = f" inside {region.parent}" if region.parent else ""
        table.add(Symbol(region.name, "region", region.origin, f"{region.kind}{inside} ({path.name})"))
    for name, kind in world.openable_kind.items():
        table.add(Symbol(name, kind, world.origins.get(name), f"from {path.name}"))
    for name, location in world.objects.items():
        table.add(Symbol(name, "object", world.origins.get(name), f"in {location} ({path.name})"))


def symbol_table(text: str, filename: str, floorplans: FloorplanCache) -> SymbolTable:
    """Every name the buffer can use, following includes (from disk) and the first map line."""
    table = SymbolTable()
    #: (text, file name, the buffer line that led here; None for the buffer itself)
    pending: list[tuple[str, str, int | None]] = [(text, filename, None)]
    seen: set[Path] = set() if filename.startswith("<") else {file_key(Path(filename))}
    while pending:
        source, name, via = pending.pop(0)
        statements = statements_of(source, name)
        _declarations(statements, table)
        for s in statements:
            if not isinstance(s, (ast.IncludeDecl, ast.MapDecl)):
                continue
            target = relative_to(name, s.path)
            line = s.span.line if via is None else via
            if via is None:
                table.references.append((line, target))
            key = file_key(target)
            table.brought_in_by.setdefault(key, line)
            if isinstance(s, ast.MapDecl):
                if table.map_path is None:
                    table.map_path = target
                continue
            if key in seen:
                continue
            seen.add(key)
            included = _read(target)
            if included is not None:
                pending.append((included, str(target), line))
    if table.map_path is not None:
        table.floorplan = floorplans.get(table.map_path)
        if table.floorplan is not None:
            _map_symbols(table.floorplan, table.map_path, table)
    for names in list(table.symbols.values()):
        for symbol in names:
            if symbol.kind in ("door", "container"):
                table.add(Symbol(f"{symbol.name}_open", "open-state", symbol.span, f"whether {symbol.name} is open"))
    return table


# ---- diagnostics --------------------------------------------------------


def compile_buffer(text: str, filename: str, table: SymbolTable) -> tuple[GR1Spec | None, list[Diagnostic]]:
    """Compile the buffer as the CLI would; the map comes from the cache when it loaded.

    A spec that compiles gets notes (shown as information) saying who its rules bind, as `check syntax`
    prints them; only the buffer's own rules get them, not those of the files it includes.
    """
    try:
        spec = compile_text(text, filename, floorplan=table.floorplan)
    except SemplanError as exc:
        return None, exc.diagnostics
    return spec, [note for note in binding_notes(spec) if same_file(note.span.file, filename)]


def same_file(a: str, b: str) -> bool:
    if a.startswith("<") or b.startswith("<"):
        return a == b
    return file_key(Path(a)) == file_key(Path(b))


def place_in_buffer(diagnostic: Diagnostic, filename: str, table: SymbolTable) -> Diagnostic:
    """The diagnostic as it shows in the buffer: one about another file moves to the line that brings it in."""
    span = diagnostic.span
    if span is not None and same_file(span.file, filename):
        return diagnostic
    line = 1
    if span is not None and not span.file.startswith("<"):
        line = table.brought_in_by.get(file_key(Path(span.file)), line)
    message = f"{span}: {diagnostic.message}" if span is not None else diagnostic.message
    return Diagnostic(message, SourceSpan(filename, line, 1), diagnostic.severity, diagnostic.hint)


# ---- realizability ------------------------------------------------------


def realizability_diagnostics(spec: GR1Spec, filename: str, semantics: str = "default") -> list[Diagnostic]:
    """The rules of a minimal unrealizable core; for a realizable spec, vacuity as warnings (or nothing).

    The core comes from :mod:`semplan.diagnosis`; without that package the
    verdict goes on line 1. Core rules may lie in included files: the server
    shows those on the include line (:func:`place_in_buffer`).
    """
    try:
        from semplan.diagnosis.core import core_and_failure
        from semplan.diagnosis.rules import RuleGame
    except ImportError:
        from semplan.synthesis.solver import check_realizable

        if check_realizable(spec, semantics).realizable:
            return []
        return [Diagnostic(f"unrealizable ({semantics} semantics)", SourceSpan(filename, 1, 1))]
    game = RuleGame(spec, semantics)
    if game.realizable():
        from semplan.diagnosis.explain import as_warnings
        from semplan.diagnosis.vacuity import vacuity_problems

        return as_warnings(vacuity_problems(spec, semantics, game))
    if spec.unpruned is not None:  # cores are searched with the world's clauses the user's rules pruned
        spec = spec.unpruned
        game = RuleGame(spec, semantics)
    core, failure = core_and_failure(spec, semantics, game)
    # one rule may stand for several clauses with one origin (patrol: a goal per region)
    spans = list({(r.origin.file, r.origin.line, r.origin.col): r.origin for r in core.rules}.values())
    verdict = f"unrealizable ({semantics} semantics): {failure.message}"
    if not spans:
        return [Diagnostic(f"{verdict}; it stays so without any of the robot's rules", SourceSpan(filename, 1, 1))]
    return [
        Diagnostic(
            f"{verdict}\nthis rule is in a minimal unrealizable core of {len(spans)} rule(s)",
            span,
            hint="without any one rule of the core the rest is realizable",
        )
        for span in spans
    ]


# ---- hover, completion, definition --------------------------------------


def word_at(line_text: str, col: int) -> tuple[str, int] | None:
    """The name under column ``col`` (from 1) and the column where it starts."""
    for match in _WORD.finditer(line_text):
        if match.start() < col <= match.end() + 1:
            return match.group(), match.start() + 1
    return None


def clauses_on_line(spec: GR1Spec, filename: str, line: int) -> list[tuple[str, Clause]]:
    return [
        (part, clause)
        for part in PARTS
        for clause in spec.part(part)
        if clause.origin is not None and clause.origin.line == line and same_file(clause.origin.file, filename)
    ]


def hover_text(spec: GR1Spec | None, table: SymbolTable, filename: str, line_text: str, line: int, col: int) -> str | None:
    """Markdown: the GR(1) clauses the rule on ``line`` compiles to, and what the word under the cursor names."""
    sections: list[str] = []
    if spec is not None:
        rendered = [render_clause(part, clause.formula) for part, clause in clauses_on_line(spec, filename, line)]
        if rendered:
            sections.append("\n".join(f"- {meaning}: `{ltl}`" for meaning, ltl in rendered))
    for ref_line, target in table.references:
        if ref_line == line:
            sections.append(f"`{file_key(target)}`" + ("" if target.is_file() else " (no such file)"))
    found = word_at(line_text, col)
    if found:
        for symbol in table.lookup(found[0]):
            where = f" — {symbol.span}" if symbol.span else ""
            detail = f" ({symbol.detail})" if symbol.detail else ""
            sections.append(f"**{symbol.name}**: {symbol.kind}{detail}{where}")
    return "\n\n".join(sections) or None


def _in_comment_or_string(line_text: str, col: int) -> bool:
    quoted = False
    for ch in line_text[: col - 1]:
        if ch == '"':
            quoted = not quoted
        elif ch == "#" and not quoted:
            return True
    return quoted


def completions(table: SymbolTable, line_text: str, col: int) -> list[Symbol]:
    """Names (first definition of each) and keywords that may go at column ``col``; none in comments and strings."""
    if _in_comment_or_string(line_text, col):
        return []
    names = [found[0] for found in table.symbols.values()]
    taken = {s.name for s in names}
    return names + [Symbol(word, "keyword", None) for word in keywords() if word not in taken]


def definition(table: SymbolTable, line_text: str, line: int, col: int) -> SourceSpan | None:
    """Where the word under the cursor is defined; on an include or map line, the file it names."""
    found = word_at(line_text, col)
    if found:
        candidates = table.lookup(found[0])
        actions = [s for s in candidates if s.kind == "action"]
        if len(actions) > 1:
            rest = line_text[found[1] - 1 + len(found[0]):].split()
            target = rest[0] if rest else None
            candidates = [s for s in actions if s.detail.split()[1:] == [target]] or actions
        for symbol in candidates:
            if symbol.span is not None:
                return symbol.span
    for ref_line, target in table.references:
        if ref_line == line:
            return SourceSpan(str(target), 1, 1)
    return None
