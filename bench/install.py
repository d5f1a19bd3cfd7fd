"""Benchmark of installing semplan: the lean core against every extra, each in a fresh venv.

Builds the wheel of this checkout once, then, for each set of extras, makes a
fresh venv (``python -m venv``) and times ``pip install WHEEL[extras]`` with
pip's cache off, so every package is downloaded as on a new machine; the
size is the whole venv on disk (pip and setuptools included) and its
site-packages. In the core venv it then runs ``check realizability``,
``synth`` and ``simulate`` on the beer example copied out by ``semplan
examples copy``, and a command that needs an extra, to show the message.

``--baseline REV`` adds a row for the package of an earlier commit, with
no extras (9a7fe54, before issue 24, required every dependency).

    python bench/install.py [--extras "" all] [--baseline 9a7fe54] [--keep DIR]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.table import Table

REPO = Path(__file__).resolve().parent.parent
#: the commands the core must run (exit 0), in a folder made by `semplan examples copy`
CORE_COMMANDS = (
    ["check", "realizability", "specs/beer.spec"],
    ["synth", "specs/beer.spec", "-o", "beer.json"],
    ["simulate", "specs/beer.spec", "--scenario", "scenarios/beer-door-closed.yaml", "--render", "beer.svg"],
)
#: a command that needs an extra (exit 2 and the message naming it, in a venv without it)
NEEDS_EXTRA = ["simulate", "specs/beer.spec", "--render", "beer.png"]


def size_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and not p.is_symlink()) / 2**20


#: what a copy of the checkout leaves out before the wheel is built from it
NOT_SOURCE = (".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis")


def build_wheel(into: Path, isolated: bool = True, revision: str | None = None) -> Path:
    """The wheel of this checkout (or of a commit of it), built from a copy (symlinks kept), so no build/
    folder is left in the checkout and none left over from before goes into the wheel. ``isolated=False``
    builds with this interpreter's setuptools instead of one pip installs for the build."""
    source = into / "source"
    if revision:
        source.mkdir(parents=True)
        archive = subprocess.run(["git", "-C", str(REPO), "archive", revision], capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(source)], input=archive, check=True)
    else:
        shutil.copytree(REPO, source, symlinks=True, ignore=shutil.ignore_patterns(*NOT_SOURCE))
    isolation = [] if isolated else ["--no-build-isolation"]
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", *isolation, "-w", str(into), str(source)],
                   check=True, capture_output=True)
    return next(into.glob("semplan-*.whl"))


def install(wheel: Path, extras: str, venv: Path) -> dict:
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    target = f"{wheel}[{extras}]" if extras else str(wheel)
    started = time.perf_counter()
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-cache-dir", target], check=True)
    seconds = time.perf_counter() - started
    site = next((venv / "lib").glob("python3*/site-packages"))
    listed = subprocess.run([str(venv / "bin" / "pip"), "list", "--format=freeze"], capture_output=True, text=True,
                            check=True).stdout.split()
    return {"seconds": seconds, "venv_mb": size_mb(venv), "site_mb": size_mb(site), "packages": len(listed)}


def run_commands(venv: Path, work: Path) -> list[tuple[str, int, str]]:
    semplan = str(venv / "bin" / "semplan")
    subprocess.run([semplan, "examples", "copy", str(work)], check=True, capture_output=True)
    done = []
    for command in (*CORE_COMMANDS, NEEDS_EXTRA):
        result = subprocess.run([semplan, *command], cwd=work, capture_output=True, text=True)
        words = [line for line in (result.stderr or result.stdout).splitlines() if any(c.isalnum() for c in line)]
        done.append((" ".join(command), result.returncode, words[-1].strip() if words else ""))
    return done


def _figures(row: dict) -> list[str]:
    return [f"{row['seconds']:.1f}", f"{row['venv_mb']:.0f}", f"{row['site_mb']:.0f}", str(row["packages"])]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--extras", nargs="+", default=["", "all"], help='sets of extras to compare ("" is the core)')
    parser.add_argument("--baseline", metavar="REV", help="also install the package of this commit (no extras)")
    parser.add_argument("--keep", type=Path, help="make the venvs here and keep them (default: a temporary folder)")
    args = parser.parse_args()
    console = Console(width=max(Console().width, 120))
    root = args.keep or Path(tempfile.mkdtemp(prefix="semplan-install-"))
    root.mkdir(parents=True, exist_ok=True)
    try:
        wheel = build_wheel(root / "wheel")
        table = Table(title=escape(f"pip install {wheel.name}[extras] into a fresh venv, pip's cache off (Python "
                            f"{sys.version.split()[0]})"))
        for column in ("extras", "install s", "venv MB", "site-packages MB", "packages"):
            table.add_column(column, justify="right")
        rows = {}
        for extras in args.extras:
            rows[extras] = install(wheel, extras, root / f"venv-{extras or 'core'}")
            row = rows[extras]
            table.add_row(escape(f"[{extras}]") if extras else "(none: the core)", *_figures(row))
        if args.baseline:
            old = build_wheel(root / "baseline-wheel", revision=args.baseline)
            rows[args.baseline] = install(old, "", root / "venv-baseline")
            table.add_row(f"{args.baseline}, as it was", *_figures(rows[args.baseline]))
        console.print(table)
        if "" in rows:
            for name, row in rows.items():
                if name:
                    console.print(escape(f"core / {name}: time {rows['']['seconds'] / row['seconds']:.2f}, "
                                         f"venv size {rows['']['venv_mb'] / row['venv_mb']:.2f}"))
        if "" in rows:
            commands = Table(title="in the core venv, in a folder made by `semplan examples copy`")
            for column in ("semplan ...", "exit", "last line"):
                commands.add_column(column)
            for command, code, last in run_commands(root / "venv-core", root / "examples"):
                commands.add_row(command, str(code), escape(last))
            console.print(commands)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
