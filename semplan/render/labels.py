"""Where the words of a picture go: every label in a free spot, none on another, none cut by a wall or the edge.

The placer works in SVG pixels. Each label says what it names (an anchor point,
and for a room or a piece of furniture the shape it belongs in) and is given
the cheapest free box near it, in the order the labels come: first the spots
touching a small symbol (right, left, above, below), then a spiral of spots
further away (joined to the anchor by a thin leader line). A box may never
overlap a placed label, cross a wall or leave the map; covering a symbol, a
piece of furniture, the robot's path or another room only costs more. Text widths come from the
widest of Helvetica/Arial (Liberation Sans) and DejaVu Sans, so the boxes hold
the words whichever of those fonts the viewer has.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

from shapely.geometry import Polygon, box
from shapely.ops import unary_union
from shapely.prepared import prep

#: advance widths (thousandths of an em) of ASCII 32..126, the larger of Liberation Sans and DejaVu Sans
_REGULAR = (
    318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337, 636, 636, 636, 636, 636, 636,
    636, 636, 636, 636, 337, 337, 838, 838, 838, 556, 1015, 684, 686, 722, 770, 667, 611, 778, 752, 295, 500, 667,
    557, 863, 748, 787, 667, 787, 722, 667, 611, 732, 684, 989, 685, 667, 685, 390, 337, 390, 838, 556, 500, 613,
    635, 550, 635, 615, 352, 635, 634, 278, 278, 579, 278, 974, 634, 612, 635, 635, 411, 521, 392, 634, 592, 818,
    592, 592, 525, 636, 337, 636, 838,
)
_BOLD = (
    348, 456, 521, 838, 696, 1002, 872, 306, 457, 457, 523, 838, 380, 415, 380, 365, 696, 696, 696, 696, 696, 696,
    696, 696, 696, 696, 400, 400, 838, 838, 838, 611, 1000, 774, 762, 734, 830, 683, 683, 821, 837, 372, 556, 775,
    637, 995, 837, 850, 733, 850, 770, 720, 682, 812, 774, 1103, 771, 724, 725, 457, 365, 457, 838, 556, 500, 675,
    716, 593, 716, 678, 435, 716, 712, 343, 343, 665, 343, 1042, 712, 687, 716, 716, 493, 595, 478, 712, 652, 924,
    645, 652, 582, 712, 365, 712, 838,
)
#: a line of text is this many font sizes high (ascent plus descent of both fonts, rounded up)
LINE_HEIGHT = 1.2
#: pixels kept free around every label box
PAD = 1.5
#: how far (pixels) the spiral of spots reaches around an anchor, and the distance between its spots
SEARCH_RADIUS, SEARCH_STEP = 160.0, 5.0
#: spots tried for all labels together, shared out evenly (at least 60, at most 4000 each): a map with
#: thousands of labels is drawn in seconds, its labels that find no spot that soon are left out
SPOT_BUDGET = 300_000

Box = tuple[float, float, float, float]


def text_width(words: str, size: float, bold: bool = False) -> float:
    """Pixels the words take at ``size``; characters beyond ASCII count as one em."""
    table = _BOLD if bold else _REGULAR
    return size * sum(table[ord(c) - 32] if 32 <= ord(c) < 127 else 1000 for c in words) / 1000.0


def text_box(words: str, size: float, cx: float, cy: float, bold: bool = False) -> Box:
    """The box of words centred on (cx, cy)."""
    half_w, half_h = text_width(words, size, bold) / 2, size * LINE_HEIGHT / 2
    return (cx - half_w, cy - half_h, cx + half_w, cy + half_h)


def overlap(a: Box, b: Box) -> float:
    """Area two boxes share."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0.0


def wrap(words: str, width: float, size: float, bold: bool = False) -> list[str]:
    """Lines of at most ``width`` pixels, broken between words; a word wider than a line gets a line of its own."""
    lines: list[str] = []
    for word in words.split():
        if lines and text_width(f"{lines[-1]} {word}", size, bold) <= width:
            lines[-1] = f"{lines[-1]} {word}"
        else:
            lines.append(word)
    return lines or [""]


@dataclass
class Label:
    """Words to place: ``anchor`` is what they name; ``home`` (pixels) is the shape they belong inside, if any."""

    words: str
    size: float
    colour: str
    anchor: tuple[float, float]
    #: half the size of the symbol at the anchor: the first spots touch it
    radius: float = 0.0
    bold: bool = False
    home: Polygon | None = None
    #: the box's centre to try first (the middle of a room); the anchor when None
    preferred: tuple[float, float] | None = None
    #: furniture names sit on their furniture; every other label pays for covering some
    avoid_furniture: bool = True
    #: a white box behind the words keeps them readable over lines (words on the path always get one)
    backed: bool = False


@dataclass
class Placed:
    label: Label
    box: Box
    #: the leader line's end on the box, when the box is away from its anchor
    leader: tuple[float, float] | None = None
    #: the words lie on the robot's path (they get a white box behind them)
    on_path: bool = False

    @property
    def centre(self) -> tuple[float, float]:
        return ((self.box[0] + self.box[2]) / 2, (self.box[1] + self.box[3]) / 2)


@dataclass
class Scene:
    """What labels must keep clear of: ``walls`` and ``bounds`` strictly; symbols, furniture, the path, other rooms and the margin at a cost."""

    bounds: Box
    walls: Sequence[Polygon]
    symbols: list[Box] = field(default_factory=list)
    furniture: list[Box] = field(default_factory=list)
    #: the robot's path (a shape in pixels): words on it are hard to read
    path: object = None
    #: the map's regions (a shape in pixels): words outside them, in the margin, are far from everything
    inside: object = None


class _Grid:
    """Placed boxes bucketed by cells, so a check looks only at its neighbours."""

    def __init__(self, cell: float = 64.0):
        self.cell, self.cells = cell, {}

    def _keys(self, b: Box) -> Iterable[tuple[int, int]]:
        c = self.cell
        for i in range(int(b[0] // c), int(b[2] // c) + 1):
            for j in range(int(b[1] // c), int(b[3] // c) + 1):
                yield (i, j)

    def add(self, b: Box) -> None:
        for key in self._keys(b):
            self.cells.setdefault(key, []).append(b)

    def hits(self, b: Box) -> bool:
        return any(overlap(b, other) > 0 for key in self._keys(b) for other in self.cells.get(key, ()))

    def overlaps(self, b: Box) -> Iterable[float]:
        """The area ``b`` shares with each stored box it overlaps (each box once)."""
        seen = {other for key in self._keys(b) for other in self.cells.get(key, ())}
        return (a for a in (overlap(b, other) for other in seen) if a > 0)


def _touching_spots(label: Label, w: float, h: float) -> list[tuple[float, float]]:
    """Centres of boxes touching the anchor's symbol: right, left, above, below, then the corners."""
    x, y = label.anchor
    gap = label.radius + 3
    dx, dy = gap + w / 2, gap + h / 2
    return [(x + dx, y), (x - dx, y), (x, y - dy), (x, y + dy), (x + dx, y - dy), (x - dx, y - dy),
            (x + dx, y + dy), (x - dx, y + dy)]


@lru_cache(maxsize=8)
def _spiral(radius: float, step: float) -> tuple[tuple[float, float, float], ...]:
    """(dx, dy, distance) of a square grid around a point, nearest first."""
    n = int(radius // step)
    spots = [(i * step, j * step, step * math.hypot(i, j))
             for i in range(-n, n + 1) for j in range(-n, n + 1) if math.hypot(i, j) * step <= radius]
    return tuple(sorted(spots, key=lambda s: s[2]))


def _leader_end(label: Label, b: Box) -> tuple[float, float] | None:
    """The point of the box nearest the anchor, when the box is neither by the anchor's symbol nor in its home."""
    if label.home is not None and label.home.intersects(box(*b)):
        return None
    x, y = label.anchor
    nx, ny = min(max(x, b[0]), b[2]), min(max(y, b[1]), b[3])
    return (nx, ny) if math.hypot(nx - x, ny - y) > label.radius + 6 else None


def _index(boxes: Iterable[Box]) -> _Grid:
    grid = _Grid()
    for b in boxes:
        grid.add(b)
    return grid


def place_labels(labels: Sequence[Label], scene: Scene) -> list[Placed]:
    """A box for every label that can have one, in the order given (put the most constrained first).

    A label that finds no free spot within SEARCH_RADIUS searches the whole map; a label that finds
    none within its share of SPOT_BUDGET is left out (its thing keeps its tooltip).
    """
    share = max(60, min(4000, SPOT_BUDGET // max(len(labels), 1)))
    walls = prep(unary_union(list(scene.walls))) if scene.walls else None
    symbols, furniture, taken = _index(scene.symbols), _index(scene.furniture), _Grid()
    path = prep(scene.path) if scene.path is not None and not scene.path.is_empty else None
    inside = prep(scene.inside) if scene.inside is not None else None
    placed: list[Placed] = []
    x0, y0, x1, y1 = scene.bounds
    whole_map = max(x1 - x0, y1 - y0)
    for label in labels:
        w = text_width(label.words, label.size, label.bold) + 2 * PAD
        h = label.size * LINE_HEIGHT + 2 * PAD
        home = prep(label.home) if label.home is not None else None

        def price(cx: float, cy: float, distance: float) -> float | None:
            """What a box centred here costs; None where it may not go."""
            b = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
            if b[0] < x0 or b[1] < y0 or b[2] > x1 or b[3] > y1 or taken.hits(b):
                return None
            shape = box(*b)
            if walls is not None and walls.intersects(shape):
                return None
            total = distance + sum(1000.0 + a for a in symbols.overlaps(b))
            if label.avoid_furniture:
                total += sum(40.0 + a / 4 for a in furniture.overlaps(b))
            if path is not None and path.intersects(shape):
                total += 60.0
            if inside is not None and not inside.contains(shape):
                total += 100.0
            if home is not None and not home.contains(shape):
                total += 400.0
            return total

        first = label.preferred or label.anchor
        if label.preferred is not None:
            candidates = [(first[0], first[1], 0.0)]
        else:
            candidates = [(cx, cy, 2.0 * k) for k, (cx, cy) in enumerate(_touching_spots(label, w, h))]
        # away from a symbol costs 20 more than touching it: then the leader line is needed
        away = 0.0 if label.preferred is not None else 20.0
        best: tuple[float, float, float] | None = None
        for radius, step in ((SEARCH_RADIUS, SEARCH_STEP), (whole_map, max(SEARCH_STEP, whole_map / 150))):
            spiral = ((first[0] + dx, first[1] + dy, away + d) for dx, dy, d in _spiral(radius, step))
            for cx, cy, distance in itertools.islice(itertools.chain(candidates, spiral), share):
                if best is not None and distance >= best[2]:
                    break
                total = price(cx, cy, distance)
                if total is not None and (best is None or total < best[2]):
                    best = (cx, cy, total)
            if best is not None:
                break
            candidates = []
        if best is None:
            continue
        b = text_box(label.words, label.size, best[0], best[1], label.bold)
        taken.add((b[0] - PAD, b[1] - PAD, b[2] + PAD, b[3] + PAD))
        placed.append(Placed(label, b, _leader_end(label, b), path is not None and path.intersects(box(*b))))
    return placed
