"""The example specs, floorplans, scenarios and robot files, shipped inside the package.

They live at the top of the source tree (specs/, maps/, scenarios/, robots/),
where the README's commands name them; this folder holds symlinks to those
four folders, so that a wheel carries the same files (pyproject.toml's
package data for ``semplan.examples`` is :data:`PATTERNS`). ``semplan
examples copy DIR`` puts them into a folder of the user's, laid out as in the
source tree, where those commands work as written.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from semplan.errors import SemplanError

#: the files shipped, relative to this folder (pyproject.toml's package data, held to it by tests/test_packaging.py)
PATTERNS = ("*/*.spec", "*/*.yaml", "*/*.py", "*/*/*.json5", "*/*/*.txt")
#: what the files of each folder are
KINDS = {"specs": "spec", "maps": "floorplan", "scenarios": "scenario", "robots": "robot"}
#: at most this many files are named when a copy would overwrite some
SHOWN_CONFLICTS = 5


@dataclass(frozen=True)
class Example:
    """One shipped file: where it goes (``specs/beer.spec``), what it is, and its first comment line."""

    path: str
    kind: str
    summary: str
    size: int

    def to_json(self) -> dict:
        return {"path": self.path, "kind": self.kind, "summary": self.summary, "bytes": self.size}


def folder() -> Path:
    """Where the examples are: in the installed package, or (through the symlinks) the source tree's folders."""
    return Path(__file__).parent


def examples() -> list[Example]:
    """Every shipped example, by path."""
    root = folder()
    paths = sorted({p.relative_to(root).as_posix() for pattern in PATTERNS for p in root.glob(pattern) if p.is_file()})
    return [_example(root, path) for path in paths]


def _example(root: Path, path: str) -> Example:
    data = (root / path).read_bytes()
    first = data.split(b"\n", 1)[0].decode("utf-8", "replace").strip()
    summary = first.lstrip("#").strip() if first.startswith("#") else ""
    return Example(path, KINDS.get(path.split("/")[0], "file"), summary, len(data))


def copy_examples(destination: str | Path) -> list[Example]:
    """Copy every example into ``destination`` (made if missing, inside a folder that exists), laid out
    as in the source tree; refused, with nothing written, when any of the files is there already."""
    target = Path(destination)
    if not target.parent.is_dir():
        raise SemplanError(f"{destination}: the folder {target.parent} does not exist (only the last folder is made)")
    if target.exists() and not target.is_dir():
        raise SemplanError(f"{destination}: not a folder")
    shipped = examples()
    taken = [e.path for e in shipped if (target / e.path).exists() or (target / e.path).is_symlink()]
    if taken:
        shown = ", ".join(taken[:SHOWN_CONFLICTS]) + (f" and {len(taken) - SHOWN_CONFLICTS} more" if len(taken) > SHOWN_CONFLICTS else "")
        raise SemplanError(f"{destination}: {len(taken)} of the example files are there already ({shown}); "
                           "nothing was copied: copy into a new or empty folder")
    target.mkdir(exist_ok=True)
    root = folder()
    for example in shipped:
        written = target / example.path
        written.parent.mkdir(parents=True, exist_ok=True)
        with open(written, "xb") as out:  # "x": never over a file that turned up since the check
            out.write((root / example.path).read_bytes())
    return shipped
