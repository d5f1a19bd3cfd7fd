"""``semplan import ltlmop``: an LTLMoP project (``.spec`` and ``.regions``) as a semplan spec and floorplan.

What is read (docs/migrating-from-ltlmop.md): the project's sections
(``fileMethods`` format: ``=== TITLE ===`` lines, ``Key:`` headers, data
lines); the regions file (JSON or the older tab-separated lines); and, when
LTLMoP compiled the project, its decomposed regions file
``NAME_decomposed.regions`` with the spec's ``RegionMapping``, whose pieces and
``Transitions`` are exactly the regions and adjacency LTLMoP synthesized over.
Without it the pieces are computed here (the overlay of the regions, the free
space of the boundary as ``others``, obstacles cut out), unconvexified.

The spec keeps LTLMoP's timing (``timing: ltlmop``): each sentence is read as
LTLMoP reads it (:mod:`semplan.importers.ltlmop_english`) and written with
``was`` for what LTLMoP reads in the current state of a safety rule.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file, unquoted_outside
from semplan.importers.ltlmop_english import (
    Formula, Node, SentenceReader, Untranslatable, Vocabulary, error_at, parse_jtlv,
)

#: metres per pixel of LTLMoP's region editor when --scale does not say (a 500-pixel room is 5 m)
DEFAULT_SCALE = 0.01
#: the robot's radius at most (m); smaller when the narrowest passage LTLMoP allows needs it
MAX_RADIUS = 0.1
#: seconds a declared action takes in the simulated house
ACTION_SECONDS = 1.0
_SECTION = re.compile(r"^=+\s*(?P<title>[^=]+)=+")
_HEADER = re.compile(r"^(?P<key>\w+):\s*(?:#.*)?$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: the sections the spec and the map are made of; every other one is kept as a comment
_TRANSLATED = ("Sensors", "Actions", "Customs", "Spec", "RegionMapping")
#: LTLMoP's locatives as its compiler finds them (case-sensitive, anywhere in a line)
_LOCATIVE = re.compile(r"near \w+|within \d+ (?:from|of) \w+|between \w+ and \w+")


@dataclass
class Entry:
    line: int
    text: str  # stripped, as LTLMoP keeps it
    raw: str  # the line as written, for carets


@dataclass
class SectionFile:
    """A file in LTLMoP's section format: ``{key: [entries]}`` over every section."""

    path: str
    text: str
    keys: dict[str, list[Entry]]

    def values(self, key: str) -> list[Entry]:
        return self.keys.get(key, [])

    def span(self, entry: Entry | None) -> SourceSpan:
        if entry is None:
            return SourceSpan(self.path, 1, 1)
        col = len(entry.raw) - len(entry.raw.lstrip()) + 1
        return SourceSpan(self.path, entry.line, col, entry.line, col + max(len(entry.text), 1))

    def error(self, entry: Entry | None, message: str, hint: str | None = None) -> SemplanError:
        return SemplanError(Diagnostic(message, self.span(entry), hint=hint, source_text=self.text))


def read_sections(path: str, text: str, verbatim_key: str = "Spec") -> SectionFile:
    """Sections, headers and data lines; blank and ``#`` lines count only under ``verbatim_key``."""
    keys: dict[str, list[Entry]] = {}
    key = None
    for number, raw in enumerate(text.splitlines(), 1):
        if key != verbatim_key and (raw.startswith("#") or not raw.strip()):
            continue
        if _SECTION.match(raw):
            key = None
        elif _HEADER.match(raw):
            key = _HEADER.match(raw).group("key")
            keys[key] = []
        elif key is None:
            raise SemplanError(Diagnostic("data before any 'Key:' header", SourceSpan(path, number, 1),
                                          hint="an LTLMoP file is made of 'Key:' headers and their lines",
                                          source_text=text))
        else:
            keys[key].append(Entry(number, raw.strip(), raw))
    for entries in keys.values():
        while entries and not entries[-1].text:
            entries.pop()
    return SectionFile(path, text, keys)


# -- regions -----------------------------------------------------------------------------------


@dataclass
class Piece:
    """A region of LTLMoP's regions file, in pixels (y downwards, as LTLMoP draws)."""

    name: str
    outline: list[tuple[float, float]]
    holes: list[list[tuple[float, float]]] = field(default_factory=list)
    obstacle: bool = False


@dataclass
class RegionsFile:
    path: str
    pieces: list[Piece]
    #: LTLMoP's adjacency (pairs of names) when the file lists Transitions
    transitions: set[frozenset[str]] | None


def read_regions(path: str) -> RegionsFile:
    """A ``.regions`` file: the JSON list of regions, or the older tab-separated lines, and its Transitions."""
    sections = read_sections(path, read_user_file(path, kind="LTLMoP regions file"), verbatim_key="")
    lines = sections.values("Regions")
    if not lines:
        raise sections.error(None, "the regions file has no 'Regions:' section")
    try:
        data = json.loads("\n".join(e.text for e in lines))
        pieces = [_json_piece(sections, lines[0], item) for item in data]
    except ValueError:
        pieces = [_tab_piece(sections, entry) for entry in lines]
    obstacles = {e.text for e in sections.values("Obstacles")}
    names = {p.name for p in pieces}
    for entry in sections.values("Obstacles"):
        if entry.text not in names:
            raise sections.error(entry, f"obstacle '{entry.text}' is not a region of the file")
    for piece in pieces:
        piece.obstacle = piece.name in obstacles
    transitions = None
    if "Transitions" in sections.keys:
        transitions = set()
        for entry in sections.values("Transitions"):
            parts = entry.text.split("\t")
            if len(parts) < 2 or not {parts[0], parts[1]} <= names:
                raise sections.error(entry, "a transition names two regions of the file, then their shared faces")
            transitions.add(frozenset(parts[:2]))
    return RegionsFile(path, pieces, transitions)


def _json_piece(sections: SectionFile, entry: Entry, item: object) -> Piece:
    if not isinstance(item, dict) or not isinstance(item.get("name"), str):
        raise sections.error(entry, "each region of the JSON list is an object with a 'name'")
    try:
        x0, y0 = (float(v) for v in item.get("position", (0, 0)))
        if str(item.get("type", "poly")).lower() == "rect":
            w, h = (float(v) for v in item["size"])
            outline = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]
            holes = []
        else:
            outline = [(x0 + float(x), y0 + float(y)) for x, y in item["points"]]
            holes = [[(x0 + float(x), y0 + float(y)) for x, y in hole] for hole in item.get("holeList", [])]
    except (KeyError, TypeError, ValueError):
        raise sections.error(entry, f"region '{item['name']}' has no readable position, size or points") from None
    return Piece(item["name"], outline, holes)


def _tab_piece(sections: SectionFile, entry: Entry) -> Piece:
    """The older format: name, type, x, y, width, height, red, green, blue, then the points of a polygon."""
    parts = entry.text.split("\t")
    try:
        x0, y0, w, h = (float(v) for v in parts[2:6])
        if parts[1].lower() == "rect":
            outline = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]
        else:
            coords = [float(v) for v in parts[9:]]
            outline = [(x0 + coords[i], y0 + coords[i + 1]) for i in range(0, len(coords) - 1, 2)]
    except (IndexError, ValueError):
        raise sections.error(entry, "a region line is: name, rect or poly, x, y, width, height, red, green, blue, points") from None
    return Piece(parts[0], outline)


# -- the project -------------------------------------------------------------------------------


@dataclass
class Decomposition:
    """The regions semplan's map gets (LTLMoP's pieces) and what each LTLMoP region name stands for."""

    pieces: list[Piece]
    mapping: dict[str, list[str]]  # LTLMoP region (or locative key) -> piece names
    transitions: set[frozenset[str]] | None
    source: str  # how the pieces were made, for the header
    obstacles: list[Piece] = field(default_factory=list)


@dataclass
class Imported:
    name: str
    spec_text: str
    map_text: str
    notes: list[str]
    regions: list[str]


def import_project(spec_path: str, scale: float = DEFAULT_SCALE) -> Imported:
    """Translate the project of ``spec_path``; raises SemplanError at the first thing it cannot translate."""
    project = read_sections(spec_path, read_user_file(spec_path, kind="LTLMoP project"))
    folder = Path(spec_path).parent
    name = Path(spec_path).stem
    options = _compile_options(project)
    if options.get("parser", "structured") not in ("structured", "ltl"):
        entry = next((e for e in project.values("CompileOptions") if e.text.lower().startswith("parser")), None)
        raise project.error(entry, f"LTLMoP's '{options['parser']}' parser is not imported: only structured English "
                                   "and LTL", hint="SLURP's sentences go through its NLP pipeline; compile them in "
                                   "LTLMoP and import the structured-English project it writes")
    region_entry = next(iter(project.values("RegionFile")), None)
    if region_entry is None or not region_entry.text:
        raise project.error(None, "the project names no RegionFile", hint="RegionFile: followed by the .regions file")
    if not region_entry.text.endswith(".regions"):
        raise project.error(region_entry, "the RegionFile must be an LTLMoP .regions file",
                            hint="nothing else is read as one (a project from elsewhere names the file)")
    regions_path = folder / region_entry.text
    try:
        original = read_regions(str(regions_path))
    except SemplanError as exc:  # a regions file outside the project's folder is not quoted (docs/architecture.md)
        raise unquoted_outside(exc, regions_path, folder.resolve(), region_entry.text, project.span(region_entry),
                               "an LTLMoP regions file", project.text) from None
    decomposition = _decompose(project, folder / f"{name}_decomposed.regions", original, options)
    vocab_names = _names(project)
    reader_vocab = Vocabulary(["e." + s for s in vocab_names["sensors"]],
                              ["s." + p for p in vocab_names["actions"] + vocab_names["customs"]],
                              ["s." + p.name for p in decomposition.pieces])
    region_names = _semplan_region_names(decomposition)
    writer = _Writer(project, decomposition, region_names, vocab_names)
    lines = writer.translate(reader_vocab, options)
    start_piece = writer.start_piece
    map_text, notes = _floorplan_text(name, original, decomposition, region_names, start_piece, scale,
                                      vocab_names["actions"])
    from semplan.world.loader import parse_floorplan

    plan = parse_floorplan(map_text, str(folder / f"{name}.yaml"))
    notes += adjacency_problems(plan, decomposition.transitions, region_names)
    header = [f"# Imported from the LTLMoP project {Path(spec_path).name} by semplan import ltlmop.",
              f"# Regions: {decomposition.source}; every original sentence is kept as a comment above its translation.",
              *[f"# LTLMoP {key}: {', '.join(e.text for e in project.values(key) if e.text)}"
                for key in project.keys if key not in _TRANSLATED and any(e.text for e in project.values(key))],
              *[f"# LTLMoP {key} disabled (no proposition, as in LTLMoP): "
                + ", ".join(e.text.partition(",")[0].strip() for e in project.values(key) if e.text.endswith("0"))
                for key in ("Sensors", "Actions") if any(e.text.endswith("0") for e in project.values(key))],
              *[f"# {note}" for note in notes]]
    spec_text = "\n".join(header + ["", f'map "{name}.yaml"', "timing: ltlmop", ""] + lines).rstrip() + "\n"
    _check_translation(spec_text, f"<the translation of {spec_path}>", plan)
    return Imported(name, spec_text, map_text, notes, [region_names[p.name] for p in decomposition.pieces])


def _check_translation(text: str, filename: str, plan) -> None:
    """The written spec must compile on the written map: a failure is the importer's, said as such, never a file
    that only `check` would refuse."""
    from semplan.spec import compile_text

    try:
        compile_text(text, filename, floorplan=plan)
    except SemplanError as exc:
        raise SemplanError([Diagnostic("the translation does not compile; this is a fault of semplan import ltlmop, "
                                       "please report it with the project", None),
                            *exc.diagnostics]) from None


def _compile_options(project: SectionFile) -> dict[str, str]:
    options = {}
    for entry in project.values("CompileOptions"):
        if ":" in entry.text:
            key, value = entry.text.split(":", 1)
            options[key.strip().lower()] = value.strip().lower()
    return options


def _names(project: SectionFile) -> dict[str, list[str]]:
    """Enabled sensors and actions (``name, 1``), and the customs: the propositions LTLMoP compiles."""
    found: dict[str, list[str]] = {}
    for key, kind in (("Sensors", "sensors"), ("Actions", "actions")):
        found[kind] = []
        for entry in project.values(key):
            name, _, flag = entry.text.partition(",")
            if not flag.strip().isdigit():
                raise project.error(entry, f"a line of {key} is 'name, 1' (enabled) or 'name, 0'")
            if int(flag) == 1:
                found[kind].append(_identifier(project, entry, name.strip()))
    found["customs"] = [_identifier(project, e, e.text) for e in project.values("Customs") if e.text]
    others = {n for kind in ("sensors", "customs") for n in found[kind]} | {"location"}
    for entry in project.values("Actions"):
        name = entry.text.partition(",")[0].strip()
        clash = [n for n in others | set(found["actions"]) - {name} if n.lower() == name.lower()]
        if name in found["actions"] and clash:
            raise project.error(entry, f"action '{name}' is '{name.lower()}' in semplan (verbs are lower case), "
                                       f"which '{clash[0]}' is too", hint="rename one of them in LTLMoP's project")
    return found


def _identifier(project: SectionFile, entry: Entry, name: str) -> str:
    if not _NAME.match(name):
        raise project.error(entry, f"'{name}' is no name semplan can use", hint="letters, digits and _, not first a digit")
    return name


def _decompose(project: SectionFile, decomposed_path: Path, original: RegionsFile, options: dict[str, str]) -> Decomposition:
    obstacles = [p for p in original.pieces if p.obstacle]
    if options.get("decompose", "true") not in ("true", "t", "1"):
        raise project.error(next((e for e in project.values("CompileOptions") if "decompose" in e.text), None),
                            "a project compiled without decomposition is not imported",
                            hint="set 'decompose: True' (LTLMoP's default)")
    mapping_entries = [e for e in project.values("RegionMapping") if e.text]
    if decomposed_path.is_file() and mapping_entries:
        pieces_file = read_regions(str(decomposed_path))
        names = {p.name for p in pieces_file.pieces}
        mapping = {}
        for entry in mapping_entries:
            key, sep, value = entry.text.partition("=")
            if not sep:
                raise project.error(entry, "a RegionMapping line is 'region = piece, piece, ...'")
            mapping[key.strip()] = [v.strip() for v in value.split(",") if v.strip()]
            unknown = [v for v in mapping[key.strip()] if v not in names]
            if unknown:
                raise project.error(entry, f"piece '{unknown[0]}' is not in {decomposed_path.name}",
                                    hint="the decomposed file is older or newer than the spec: compile the project again in LTLMoP")
        return Decomposition(pieces_file.pieces, mapping, pieces_file.transitions,
                             f"LTLMoP's decomposition {decomposed_path.name} and the spec's RegionMapping", obstacles)
    return _overlay(original, _locatives(project, original))


def _locatives(project: SectionFile, original: RegionsFile) -> dict:
    """The regions LTLMoP's compiler adds to the map for the spec's locatives, by LTLMoP's key
    (``between$a$and$b$``, ``near$r$50``), as shapely shapes in pixels: "between A and B" is the convex hull of
    the two outlines less both (the first order written names it), "within D of R" the convex hull of R's faces
    pushed D out with each corner cut at D from the vertex, "near R" within 50."""
    from shapely.geometry import MultiPoint, Polygon

    outlines = {p.name: p.outline for p in original.pieces if p.name.lower() != "boundary"}
    shapes = {}
    for entry in project.values("Spec"):
        if entry.text.startswith("#"):
            continue
        for found in _LOCATIVE.finditer(entry.text):
            words = found.group(0).split()
            named = [words[1]] if words[0] == "near" else [words[3]] if words[0] == "within" else [words[1], words[3]]
            missing = next((n for n in named if n not in outlines), None)
            if missing is not None:
                column = entry.raw.find(found.group(0)) + 1
                raise SemplanError(Diagnostic(
                    f"the locative names '{missing}', which is no region of {Path(original.path).name}",
                    SourceSpan(project.path, entry.line, column, entry.line, column + len(found.group(0))),
                    hint="name a region drawn in the regions file (not the boundary)", source_text=project.text))
            if words[0] == "between":
                a, b = named
                if f"between${b}$and${a}$" not in shapes:
                    polygons = [Polygon(outlines[a]).buffer(0), Polygon(outlines[b]).buffer(0)]
                    hull = MultiPoint(outlines[a] + outlines[b]).convex_hull
                    shapes.setdefault(f"between${a}$and${b}$", hull.difference(polygons[0]).difference(polygons[1]))
            else:
                distance = 50 if words[0] == "near" else int(words[1])
                shapes.setdefault(f"near${named[0]}${distance}", _pushed_out(outlines[named[0]], distance))
    return shapes


def _pushed_out(outline: list[tuple[float, float]], distance: float):
    """LTLMoP's region within ``distance`` of a polygon: each face moved ``distance`` away from the average of the
    vertices, each corner cut by the line at ``distance`` from the vertex square to the corner's bisector, then the
    convex hull of the corners so made."""
    from shapely.geometry import MultiPoint

    cx, cy = (sum(c) / len(outline) for c in zip(*outline))

    def away(ax, ay, bx, by, through):
        """The unit normal of the line a-b that points away from the centre (measured at ``through``)."""
        length = math.hypot(bx - ax, by - ay) or 1.0
        nx, ny = (ay - by) / length, (bx - ax) / length
        return (nx, ny) if nx * (through[0] - cx) + ny * (through[1] - cy) >= 0 else (-nx, -ny)

    def meet(n1, c1, n2, c2):
        det = n1[0] * n2[1] - n1[1] * n2[0]
        return None if abs(det) < 1e-12 else ((c1 * n2[1] - c2 * n1[1]) / det, (n1[0] * c2 - n2[0] * c1) / det)

    corners = []
    for index, (vx, vy) in enumerate(outline):
        before, after = outline[index - 1], outline[(index + 1) % len(outline)]
        n1, n2 = away(*before, vx, vy, (vx, vy)), away(vx, vy, *after, (vx, vy))
        p1, p2 = (vx + distance * n1[0], vy + distance * n1[1]), (vx + distance * n2[0], vy + distance * n2[1])
        chord = math.hypot(p2[0] - p1[0], p2[1] - p1[1])
        cut = away(*p1, *p2, p1) if chord > 1e-9 else n1
        cut_at = cut[0] * p1[0] + cut[1] * p1[1] + distance - math.sqrt(max(distance ** 2 - chord ** 2 / 4, 0.0))
        for normal, point in ((n1, p1), (n2, p2)):
            corner = meet(normal, normal[0] * point[0] + normal[1] * point[1], cut, cut_at)
            corners.append(corner or point)
    return MultiPoint(corners).convex_hull


def _overlay(original: RegionsFile, locatives: dict) -> Decomposition:
    """The pieces LTLMoP's decomposition makes, without its convexification: every overlap of regions (and of the
    regions LTLMoP adds for locatives) its own piece, the boundary's free space 'others', obstacles cut out."""
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    def polygon(piece: Piece):
        shape = Polygon(piece.outline, piece.holes)
        return shape if shape.is_valid else shape.buffer(0)

    regions = [p for p in original.pieces if not p.obstacle and p.name.lower() != "boundary"]
    boundary = next((p for p in original.pieces if p.name.lower() == "boundary"), None)
    blocked = unary_union([polygon(p) for p in original.pieces if p.obstacle])
    area = polygon(boundary) if boundary else unary_union([polygon(p) for p in regions])
    cells = [(area.difference(blocked), frozenset())]
    for name, shape in [(r.name, polygon(r)) for r in regions] + list(locatives.items()):
        split = []
        for cell, owners in cells:
            split += [(cell.intersection(shape), owners | {name}), (cell.difference(shape), owners)]
        cells = [(c, o) for c, o in split if c.area > 1e-6]
    pieces, mapping = [], {name: [] for name in [r.name for r in regions] + list(locatives)}
    mapping["others"] = []
    for cell, owners in cells:
        for part in getattr(cell, "geoms", [cell]):
            if part.geom_type != "Polygon" or part.area <= 1e-6:
                continue
            name = f"p{len(pieces) + 1}"
            pieces.append(Piece(name, list(part.exterior.coords)[:-1], [list(h.coords)[:-1] for h in part.interiors]))
            for owner in owners or {"others"}:
                mapping[owner].append(name)
    # LTLMoP joins pieces that share a face; the overlay's pieces share whole edges where they touch
    outlines = {p.name: Polygon(p.outline, p.holes).boundary for p in pieces}
    transitions = {frozenset((a, b)) for a in outlines for b in outlines
                   if a < b and outlines[a].intersection(outlines[b]).length > 1e-6}
    return Decomposition(pieces, mapping, transitions, "computed here from the regions file (LTLMoP's decomposition "
                         "without convexification; none was found beside the project)",
                         [p for p in original.pieces if p.obstacle])


def _locative_word(key: str) -> str:
    """A name for LTLMoP's locative key: between$a$and$b$ -> between_a_and_b, near$r$40 -> within_40_of_r."""
    parts = [p for p in key.split("$") if p]
    if parts and parts[0] == "between":
        return "_".join(parts)
    return f"within_{parts[2]}_of_{parts[1]}" if len(parts) == 3 and parts[0] == "near" else ""


def _semplan_region_names(decomposition: Decomposition) -> dict[str, str]:
    """A readable name for each piece: its LTLMoP region's when the region is that one piece alone,
    ``region_1, region_2`` for the pieces of one region, ``a_and_b`` for an overlap, LTLMoP's piece name otherwise."""
    owners: dict[str, list[str]] = {p.name: [] for p in decomposition.pieces}
    for region, pieces in decomposition.mapping.items():
        if "$" in region:
            continue  # a locative's pieces belong to the regions they lie in
        for piece in pieces:
            owners.setdefault(piece, []).append(region)
    names: dict[str, str] = {}
    taken = set()
    for region, pieces in decomposition.mapping.items():
        mine = [p for p in pieces if owners.get(p) == [region]]
        if "$" in region or not _NAME.match(region) or region == "location":
            continue
        for index, piece in enumerate(mine, 1):
            candidate = region if len(mine) == 1 and len(pieces) == 1 else f"{region}_{index}"
            if candidate not in taken:
                names[piece] = candidate
                taken.add(candidate)
    for key, pieces in decomposition.mapping.items():
        word = _locative_word(key) if "$" in key else ""
        mine = [p for p in pieces if not owners.get(p) and p not in names]
        for index, piece in enumerate(mine, 1):
            candidate = word if len(mine) == 1 else f"{word}_{index}"
            if word and _NAME.match(candidate) and candidate not in taken:
                names[piece] = candidate
                taken.add(candidate)
    for piece in decomposition.pieces:
        shared = "_and_".join(sorted(owners.get(piece.name, [])))
        if piece.name not in names and len(owners.get(piece.name, [])) > 1 and _NAME.match(shared) and shared not in taken:
            names[piece.name] = shared
            taken.add(shared)
        elif piece.name not in names:
            candidate = piece.name if _NAME.match(piece.name) and piece.name not in taken else f"piece_{len(taken) + 1}"
            names[piece.name] = candidate
            taken.add(candidate)
    return names


# -- the spec ----------------------------------------------------------------------------------


class _Writer:
    """Each sentence as a comment and the semplan rules of LTLMoP's formulas for it."""

    def __init__(self, project: SectionFile, decomposition: Decomposition, region_names: dict[str, str],
                 names: dict[str, list[str]]):
        self.project, self.decomposition, self.region_names, self.names = project, decomposition, region_names, names
        self.start_piece: str | None = None
        self.nested = self._nesting()
        self.pieces = {"s." + p.name for p in decomposition.pieces}
        #: named groups of pieces the spec declares (an LTLMoP region of several pieces, a locative, a Group)
        self.groups: dict[frozenset[str], str] = {}
        #: the groups LTLMoP's 'Group G is ...' named (the others are a region's pieces, named after the region)
        self.sentence_groups: set[str] = set()
        self.taken = set(region_names.values()) | {n for kind in names.values() for n in kind} | {"location", "target"}
        #: LTLMoP's region bits: bit 0 is the most significant of a piece's index in the decomposed file
        self.bits = max(1, math.ceil(math.log2(len(decomposition.pieces)))) if len(decomposition.pieces) > 1 else 0
        bit_sensors = [f"sbit{k}" for k in range(self.bits)]
        #: sensors sbit0, sbit1, ... are the region of a target the robot follows (LTLMoP's follow sensor)
        self.target = "target" if self.bits and set(bit_sensors) <= set(names["sensors"]) else None
        self.bit_sensors = set(bit_sensors) if self.target else set()

    def _nesting(self) -> set[str]:
        """The pieces with another piece inside one of their holes: semplan nests those, so 'exactly in' them."""
        from shapely.geometry import Polygon

        with_holes = [p for p in self.decomposition.pieces if p.holes]
        found = set()
        for piece in with_holes:
            filled = Polygon(piece.outline)
            if any(o is not piece and filled.contains(Polygon(o.outline).representative_point())
                   for o in self.decomposition.pieces):
                found.add(piece.name)
        return found

    def translate(self, vocab: Vocabulary, options: dict[str, str]) -> list[str]:
        sensors = [s for s in self.names["sensors"] if s not in self.bit_sensors]
        out = [f"sensor {', '.join(sensors)}"] if sensors else []
        if self.target:
            out += ["# LTLMoP's region bits " + ", ".join(sorted(self.bit_sensors)) + " are the region of a target:",
                    f"environment variable {self.target}: {', '.join(self.region_names[p.name] for p in self.decomposition.pieces)}"]
        out += [f"action {a.lower()}" for a in self.names["actions"]]
        if any(a != a.lower() for a in self.names["actions"]):
            out.insert(0, "# semplan's verbs are lower case: " + ", ".join(
                f"{a} is {a.lower()}" for a in self.names["actions"] if a != a.lower()))
        out += [f"memory {', '.join(self.names['customs'])}"] if self.names["customs"] else []
        for region, pieces in sorted(self.decomposition.mapping.items()):
            shown = [self.region_names[p] for p in pieces]
            if [region] != shown:
                out.append(f"# LTLMoP's {region.replace('$', ' ').strip()}: {', '.join(shown) or 'no piece'}")
            group = self._group_name(region) if len(pieces) > 1 else None
            if group:
                out.append(self._declare_group(group, pieces, shown))
        out.append("")
        entries = self.project.values("Spec")
        body = self._ltl(entries) if options.get("parser") == "ltl" else self._english(entries, vocab)
        if not any(line.startswith("the robot starts in") or line.startswith("the robot starts anywhere") for line in body):
            out += ["# LTLMoP lets the robot start in any region when no sentence says where", "the robot starts anywhere"]
        return out + body

    def _english(self, entries: list[Entry], vocab: Vocabulary) -> list[str]:
        reader = SentenceReader(vocab)
        out: list[str] = []
        for entry in entries:
            if not entry.text or entry.text.startswith("#"):
                out.append(entry.text)
                continue
            try:
                line = self._prefixed(entry.text.rstrip("."), vocab)
                before = dict(vocab.groups)
                formulas = reader.read(line)
                rules = self._rules(formulas)
                for group in [g for g in vocab.groups if g not in before or before[g] != vocab.groups[g]][:1]:
                    rules = self._ltlmop_group(group, vocab.groups[group])
            except Untranslatable as failure:
                raise error_at(self.project.path, entry.line, entry.raw, failure) from None
            out += [f"# {entry.text}", *rules]
        return out

    def _prefixed(self, line: str, vocab: Vocabulary) -> str:
        """LTLMoP's substitutions before its parser runs: locatives and region names to their pieces, then
        the sensors and robot propositions with their prefixes."""
        mapping = self.decomposition.mapping

        def pieces(key: str, joiner: str, written: str | None = None) -> str:
            if key not in mapping:
                raise Untranslatable(f"LTLMoP's decomposition has no region for '{key.replace('$', ' ').strip()}'",
                                     written, "compile the project again in LTLMoP")
            if written and not mapping[key]:
                raise Untranslatable(f"'{written}' covers no area of the map (LTLMoP's region for it is empty)",
                                     written, "two rooms side by side have nothing between them")
            return "(" + joiner.join("s." + p for p in mapping[key]) + ")"

        line = re.sub(r"near (\w+)", lambda m: pieces(f"near${m.group(1)}$50", " or ", m.group(0)), line)
        line = re.sub(r"within (\d+) (from|of) (\w+)",
                      lambda m: pieces(f"near${m.group(3)}${m.group(1)}", " or ", m.group(0)), line)
        line = re.sub(r"between (\w+) and (\w+)",
                      lambda m: pieces(f"between${m.group(1)}$and${m.group(2)}$", " or ", m.group(0)), line)
        for region in mapping:
            if "$" not in region and region != "others":
                line = re.sub(rf"\b{re.escape(region)}\b", pieces(region, " | ").replace("\\", "\\\\"), line)
        for sensor in vocab.sensors:
            line = re.sub(rf"\b{re.escape(sensor[2:])}\b", sensor, line)
        for prop in vocab.robot_props:
            line = re.sub(rf"\b{re.escape(prop[2:])}\b", prop, line)
        return line

    def _rules(self, formulas: list[Formula]) -> list[str]:
        rules = []
        for formula in formulas:
            if formula.text.strip() == "FOLLOW_SENSOR_CONSTRAINTS":
                rules += self._follow_constraints()
                continue
            if formula.event is not None and formula.event[0][2:] in self.names["customs"]:
                memory, set_on, reset_on = formula.event
                rule = f"{memory[2:]} is set on {self._render(parse_jtlv(set_on), 'event')}"
                rules.append(rule + (f", reset on {self._render(parse_jtlv(reset_on), 'event')}" if reset_on else ""))
                continue
            if formula.toggle is not None and _reads_as_event(parse_jtlv(formula.toggle[1])):
                memory, event = formula.toggle
                rules.append(f"{memory[2:]} is toggled on {self._render(parse_jtlv(event), 'event')}")
                continue
            node = self._decode(parse_jtlv(formula.text))
            if formula.toggle is not None:
                rules += [f"always {self._render(part, 'trans')}" for part in node[1:]]
            elif formula.part == "SysInit" and formula.role == "region":
                rules.append(self._start(node))
            elif formula.part == "SysInit" and formula.all_false:
                rules.append("the robot starts with false")
            elif formula.part == "EnvInit" and formula.all_false:
                rules.append("the environment starts with false")
            elif formula.part.endswith("Init"):
                rules.append(f"initially {self._render(node, 'init')}")
            elif formula.part.endswith("Trans"):
                prefix = "assume always" if formula.part == "EnvTrans" else "always"
                rules.append(f"{prefix} {self._render(node, 'trans')}")
            else:
                prefix = "assume infinitely often" if formula.part == "EnvGoals" else "infinitely often"
                rules.append(f"{prefix} {self._render(node, 'goal')}")
        return rules

    # -- LTLMoP's region bits ------------------------------------------------------------------

    def _follow_constraints(self) -> list[str]:
        """LTLMoP's FOLLOW_SENSOR_CONSTRAINTS: the target moves as the robot may, to a neighbouring region or not."""
        if not self.target or self.decomposition.transitions is None:
            raise Untranslatable("FOLLOW_SENSOR_CONSTRAINTS needs the sensors sbit0, sbit1, ... and LTLMoP's "
                                 "decomposition", "FOLLOW_SENSOR_CONSTRAINTS")
        rules = []
        for piece in self.decomposition.pieces:
            near = [piece.name] + sorted(next(iter(pair - {piece.name})) for pair in self.decomposition.transitions
                                         if piece.name in pair)
            goes = " or ".join(f"{self.target} = {self.region_names[n]}" for n in near)
            rules.append(f"assume always was {self.target} = {self.region_names[piece.name]} implies ({goes})")
        return rules

    def _bit(self, node: Node) -> tuple[str, bool, int, bool] | None:
        """(vector 's' or 'e', reads next, bit, value) of a literal of a region bit, else None."""
        positive = node[0] == "var"
        var = node if positive else node[1] if node[0] == "not" and node[1][0] == "var" else None
        if var is None:
            return None
        found = re.fullmatch(r"(s\.bit|e\.sbit)(\d+)", var[1])
        if not found or (found.group(1) == "e.sbit" and not self.target):
            return None
        return found.group(1)[0], var[2], int(found.group(2)), positive

    def _decode(self, node: Node) -> Node:
        """Region bits as what they mean: a full code as a region ('value'), bitwise equality as 'same'."""
        kind = node[0]
        if kind == "var" and node[1] == "TARGET_IS_STATIONARY" and self.target:
            return ("same", ("e", False), ("e", True))
        if kind == "var" and self._bit(node):
            raise Untranslatable("a region bit alone, not a whole region code", node[1][2:])
        if kind in ("var", "const", "stay"):
            return node
        if kind == "iff" and self._bit(node[1]) and self._bit(node[2]):
            (va, ta, ka, _), (vb, tb, kb, _) = self._bit(node[1]), self._bit(node[2])
            if ka == kb:
                return ("bit_same", (va, ta), (vb, tb), ka)
        if kind != "and":
            return (kind, *(self._decode(c) for c in node[1:]))
        flat: list[Node] = []
        for child in node[1:]:
            child = child if self._bit(child) else self._decode(child)
            flat += list(child[1:]) if child[0] == "and" else [child]
        codes: dict[tuple[str, bool], dict[int, bool]] = {}
        same: dict[tuple, set[int]] = {}
        rest: list[Node] = []
        for child in flat:
            bit = self._bit(child)
            if bit:
                codes.setdefault(bit[:2], {})[bit[2]] = bit[3]
            elif child[0] == "bit_same":
                same.setdefault(child[1:3], set()).add(child[3])
            else:
                rest.append(child)
        for (vector, reads_next), bits in codes.items():
            if set(bits) != set(range(self.bits)):
                raise Untranslatable("a region code that leaves out some of its bits", None)
            index = int("".join("1" if bits[k] else "0" for k in range(self.bits)), 2)
            rest.append(("value", vector, index, reads_next))
        for pair, bits in same.items():
            if bits != set(range(self.bits)):
                raise Untranslatable("an equality of region codes that leaves out some of their bits", None)
            rest.append(("same", *pair))
        return rest[0] if len(rest) == 1 else ("and", *rest)

    def _render_bits(self, node: Node, mode: str) -> str:
        def was(text: str, reads_next: bool) -> str:
            return f"was ({text})" if mode == "trans" and not reads_next else text

        if node[0] == "value":
            _, vector, index, reads_next = node
            if index >= len(self.decomposition.pieces):
                return "false"  # a code no region has
            piece = self.decomposition.pieces[index].name
            if vector == "s":
                return self._region(["s." + piece], reads_next, mode)
            return was(f"{self.target} = {self.region_names[piece]}", reads_next)
        (va, ta), (vb, tb) = node[1], node[2]
        if {va, vb} == {"s", "e"} and ta == tb:
            return was(f"location = {self.target}", ta)
        if va == vb and ta != tb and mode == "trans":
            if va == "s":
                return "stay there"
            return "(" + " or ".join(f"(was {self.target} = {v} and {self.target} = {v})"
                                     for v in (self.region_names[p.name] for p in self.decomposition.pieces)) + ")"
        raise Untranslatable("an equality of region codes semplan cannot write", None)

    def _start(self, node: Node) -> str:
        pieces = _region_set(node, self.pieces)
        if pieces is None or not pieces:
            raise Untranslatable("a start in regions is one region or a choice of regions", None)
        names = [self.region_names[p[2:]] for p in pieces]
        self.start_piece = self.start_piece or pieces[0][2:]
        if len(names) == 1:
            return f"the robot starts in {names[0]}"
        group = self.groups.get(frozenset(p[2:] for p in pieces))
        if group:
            return f"the robot starts in any {group}" if group in self.sentence_groups else f"the robot starts in {group}"
        return f"the robot starts in any of ({', '.join(names)})"

    # -- trees as semplan formulas ------------------------------------------------------------

    def _render(self, node: Node, mode: str) -> str:
        """``mode``: 'init' and 'goal' read every name in the current state; 'trans' writes LTLMoP's current
        state with 'was' and its next state plainly (timing: ltlmop); 'event' writes a memory's event, whose
        timing semplan gives as LTLMoP does (inputs next, the robot's own current)."""
        kind = node[0]
        if kind in ("value", "same"):
            return self._render_bits(node, mode)
        group = _region_set(node, self.pieces)
        if group is not None and kind == "or":
            return self._region(group, node[1][2], mode)
        if kind == "var":
            name, reads_next = node[1], node[2]
            if mode == "goal" and reads_next:
                raise Untranslatable("a goal that reads the next state", name[2:])
            if name in self.pieces:
                return self._region([name], reads_next, mode)
            word = name[2:] if name[:2] in ("e.", "s.") else name
            word = word.lower() if word in self.names["actions"] else word
            if not _NAME.match(word):
                raise Untranslatable(f"'{name}' is no proposition of the project", name)
            return f"was {word}" if mode == "trans" and not reads_next else word
        if kind == "const":
            return "true" if node[1] else "false"
        if kind == "stay":
            return "stay there"
        if kind == "not":
            return f"not {self._child(node[1], mode)}"
        if kind in ("and", "or"):
            return f" {kind} ".join(self._child(c, mode) for c in node[1:])
        word = "implies" if kind == "imp" else "iff"
        return f"{self._child(node[1], mode)} {word} {self._child(node[2], mode)}"

    def _child(self, node: Node, mode: str) -> str:
        text = self._render(node, mode)
        simple = node[0] in ("var", "const", "stay", "value", "same") or (node[0] == "not" and node[1][0] in ("var", "const"))
        return text if simple or (node[0] == "or" and _region_set(node, self.pieces)) else f"({text})"

    def _group_name(self, key: str) -> str | None:
        """A free name for the group of an LTLMoP region or locative key (``between$a$and$b$``), or None."""
        word = _locative_word(key) if "$" in key else key
        return word if word and _NAME.match(word) and word not in self.taken else None

    def _declare_group(self, name: str, pieces: list[str], shown: list[str]) -> str:
        self.taken.add(name)
        if not any(p in self.nested for p in pieces):
            self.groups[frozenset(pieces)] = name
        return f"group {name} is {', '.join(shown)}"

    def _ltlmop_group(self, name: str, members: list[str]) -> list[str]:
        """LTLMoP's 'Group rooms is a, b' as semplan's group, when its members are regions or groups, once each."""
        shown, pieces = [], []
        for member in members:
            found = _region_set(parse_jtlv(member), self.pieces) if member.strip() not in ("", "FALSE") else None
            if not found:
                return []
            names = [p[2:] for p in found]
            shown.append(self.region_names[names[0]] if len(names) == 1 else self.groups.get(frozenset(names), ""))
            pieces += names
        if "" in shown or len(set(pieces)) != len(pieces) or not _NAME.match(name) or name in self.taken:
            return []
        self.sentence_groups.add(name)
        return [self._declare_group(name, pieces, shown)]

    def _region(self, pieces: list[str], reads_next: bool, mode: str) -> str:
        names = [self.region_names[p[2:]] for p in pieces]
        where = "exactly in" if any(p[2:] in self.nested for p in pieces) else "in"
        group = self.groups.get(frozenset(p[2:] for p in pieces)) if len(pieces) > 1 else None
        place = group or (names[0] if len(names) == 1 else f"any of ({', '.join(names)})")
        return f"was {where} {place}" if mode == "trans" and not reads_next else f"{where} {place}"


    # -- LTL sections --------------------------------------------------------------------------

    def _ltl(self, entries: list[Entry]) -> list[str]:
        """The 'ltl' parser: assumptions, a line of dashes, guarantees; each line a conjunct whose temporal
        prefix says its part."""
        out, owner = [], "Env"
        known = set(self.names["sensors"]) | set(self.names["actions"]) | set(self.names["customs"])
        for entry in entries:
            text = re.sub(r"#.*$", "", entry.text).strip()
            if re.fullmatch(r"-+", text):
                owner = "Sys"
                out.append("# --- (LTLMoP: the guarantees follow)")
                continue
            if not text:
                out.append(entry.text)
                continue
            try:
                for region, pieces in self.decomposition.mapping.items():
                    if "$" not in region:
                        text = re.sub(rf"\b(?:s\.)?{re.escape(region)}\b", "(" + " | ".join("s." + p for p in pieces) + ")", text)
                text = re.sub(r"(?<![\w.])([A-Za-z_]\w*)(?![\w.(])",
                              lambda m: ("e." if m.group(1) in self.names["sensors"] else "s.") + m.group(1)
                              if m.group(1) in known else m.group(1), text)
                if text == "FOLLOW_SENSOR_CONSTRAINTS":
                    formulas = [Formula("EnvTrans", text)]
                elif text.startswith("[]<>"):
                    formulas = [Formula(f"{owner}Goals", text[4:])]
                elif text.startswith("[]"):
                    formulas = [Formula(f"{owner}Trans", text[2:])]
                else:
                    init = Formula(f"{owner}Init", text)
                    node = parse_jtlv(text)
                    formulas = [Formula(init.part, text, "region")] if owner == "Sys" and _region_set(node, self.pieces) else [init]
                out += [f"# {entry.text}", *self._rules(formulas)]
            except Untranslatable as failure:
                raise error_at(self.project.path, entry.line, entry.raw, failure) from None
        return out


def _region_set(node: Node, pieces: set[str]) -> list[str] | None:
    """The pieces of a disjunction of region pieces all read at one time, or of one piece; None otherwise."""
    if node[0] == "var":
        return [node[1]] if node[1] in pieces else None
    if node[0] != "or":
        return None
    found = []
    for child in node[1:]:
        inner = _region_set(child, pieces)
        if inner is None or _time(child) != _time(node[1]):
            return None
        found += inner
    return found


def _time(node: Node) -> bool | None:
    return node[2] if node[0] == "var" else _time(node[1]) if node[0] == "or" else None


# -- the floorplan -----------------------------------------------------------------------------


def _floorplan_text(name: str, original: RegionsFile, decomposition: Decomposition, region_names: dict[str, str],
                    start_piece: str | None, scale: float, actions: list[str]) -> tuple[str, list[str]]:
    """The map: the pieces as regions (y flipped, pixels times ``scale``), obstacles and holes as furniture, the
    robot small enough for the narrowest passage, its start in the spec's first start region."""
    from shapely.geometry import Polygon
    from shapely.ops import polylabel

    all_points = [pt for p in original.pieces + decomposition.pieces for pt in p.outline]
    min_x = min(x for x, _ in all_points)
    max_y = max(y for _, y in all_points)

    def metres(points):
        return [(round((x - min_x) * scale, 4), round((max_y - y) * scale, 4)) for x, y in points]

    shapes = {p.name: Polygon(metres(p.outline), [metres(h) for h in p.holes]) for p in decomposition.pieces}
    shared = [shapes[a].boundary.intersection(shapes[b].boundary).length
              for a in shapes for b in shapes if a < b and shapes[a].boundary.intersection(shapes[b].boundary).length > 1e-6]
    narrowest = min(shared, default=1.0)
    radius = round(min(MAX_RADIUS, 0.4 * narrowest), 4)
    notes = [f"1 pixel of LTLMoP's map is {scale:g} m; the robot's radius {radius:g} m fits the narrowest passage "
             f"({narrowest:.3g} m)"]
    start = start_piece or decomposition.pieces[0].name
    start_shape = shapes[start].buffer(-radius * 1.5)
    start_shape = start_shape if not start_shape.is_empty else shapes[start]
    if start_shape.geom_type != "Polygon":
        start_shape = max(start_shape.geoms, key=lambda g: g.area)
    point = polylabel(start_shape, tolerance=max(radius / 4, 1e-4))
    out = [f"# The map of the LTLMoP project {name}, made by semplan import ltlmop from {Path(original.path).name}.",
           f"# {notes[0]}.", f"name: {name}", "units: m", "robot:", f"  radius: {radius:g}", "  speed: 0.5",
           f"  start: [{point.x:.4f}, {point.y:.4f}]", "regions:"]
    for piece in decomposition.pieces:
        out.append(f"  {region_names[piece.name]}:  # LTLMoP's {piece.name}")
        out.append(f"    polygon: {_points(shapes[piece.name].exterior.coords[:-1])}")
    furniture = []
    for obstacle in decomposition.obstacles:
        shape = Polygon(metres(obstacle.outline))
        shape = shape if shape.is_valid else shape.buffer(0)
        for index, part in enumerate(getattr(shape, "geoms", [shape]), 1):
            if part.geom_type == "Polygon" and part.area > 1e-9:
                furniture.append((f"{obstacle.name}_{index}" if hasattr(shape, "geoms") else obstacle.name, part))
    for piece in decomposition.pieces:
        for index, hole in enumerate(shapes[piece.name].interiors, 1):
            hole_shape = Polygon(hole.coords)
            if not any(other != piece.name and hole_shape.contains(s.representative_point()) for other, s in shapes.items()):
                furniture.append((f"{region_names[piece.name]}_hole_{index}", hole_shape))
    taken = set(region_names.values())
    if furniture:
        out.append("furniture:")
        for fname, shape in furniture:
            fname = fname if _NAME.match(fname) and fname not in taken else f"obstacle_{len(taken)}"
            taken.add(fname)
            out.append(f"  {fname}: {{polygon: {_points(shape.exterior.coords[:-1])}}}")
    if actions:
        out.append(f"actions:  # the actions of the project, each a timed action in the simulated house")
        out += [f"  {a.lower()}: {{seconds: {ACTION_SECONDS:g}}}" for a in actions]
    return "\n".join(out) + "\n", notes


def _points(coords) -> str:
    return "[" + ", ".join(f"[{x:.4f}, {y:.4f}]".replace(".0000", "") for x, y in coords) + "]"


def adjacency_problems(imported_map, decomposition_transitions: set[frozenset[str]] | None,
                       region_names: dict[str, str]) -> list[str]:
    """Where the map's adjacency (from its geometry) differs from LTLMoP's Transitions, in words."""
    if decomposition_transitions is None:
        return []
    ours = {frozenset((a.a, a.b)) for a in imported_map.adjacency}
    theirs = {frozenset(region_names[n] for n in pair) for pair in decomposition_transitions}
    return ([f"the map joins {' and '.join(sorted(p))}, which LTLMoP does not" for p in sorted(ours - theirs, key=sorted)]
            + [f"LTLMoP joins {' and '.join(sorted(p))}, which the map does not" for p in sorted(theirs - ours, key=sorted)])


def _reads_as_event(node: Node) -> bool:
    """Whether a formula reads its inputs in the next state and the robot's own in the current one, as a
    memory's event in semplan does (a toggle on 'end of' a robot's proposition does not)."""
    if node[0] == "var":
        return node[2] == node[1].startswith("e.")
    return all(_reads_as_event(child) for child in node[1:] if isinstance(child, tuple))
