"""LTLMoP's verdicts against semplan's on the example projects of an LTLMoP checkout (issue 22).

For every project ``*.spec`` under the checkout's ``src/examples`` (or ``examples``):

1. LTLMoP compiles it, in a scratch copy of the examples (compiling writes the
   decomposed regions, ``.ltl``, ``.smv`` and ``.aut`` files beside the spec),
   with a Python 2.7 that has numpy and Polygon2 (``--python2``), and says
   realizable or not; or the verdicts come from a file recorded earlier
   (``--verdicts FILE``; ``--record FILE`` writes one);
2. ``semplan import ltlmop`` turns the compiled project into a spec and a map
   (with ``--uncompiled``: the project as the checkout has it, in a second copy
   without any decomposed regions file, so the importer computes the pieces);
3. ``semplan check realizability`` decides it.

It prints one row per project: LTLMoP's verdict and time, semplan's, and
whether they agree; ``--markdown`` prints the table for
docs/migrating-from-ltlmop.md. Without a checkout it says so and exits 0 (the
checkout is GPL and lives outside this repository). Example:

    python bench/ltlmop.py --ltlmop /tmp/ltlmop/src \\
        --python2 "env PYENV_VERSION=2.7.18 python2.7" --py2-path /tmp/ltlmop/py2
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the Python 2 program that compiles one project with LTLMoP's own compiler and prints its verdict as JSON
LTLMOP_COMPILE = r"""
import sys, os, time, json, logging
sys.path[:0] = [p for p in sys.argv[2:] if p]
logging.basicConfig(level=logging.ERROR)
import specCompiler
started = time.time()
result = specCompiler.SpecCompiler(sys.argv[1]).compile()
print("VERDICT " + json.dumps({"compiled": result is not None,
                               "realizable": bool(result[0]) if result else None,
                               "seconds": time.time() - started}))
"""
#: seconds LTLMoP may take for one project
LTLMOP_TIMEOUT = 600


def examples_of(checkout: Path) -> Path | None:
    for candidate in (checkout / "src" / "examples", checkout / "examples"):
        if candidate.is_dir():
            return candidate
    return None


def ltlmop_verdict(spec: Path, lib: Path, python2: list[str], py2_path: str) -> dict:
    """LTLMoP's own compiler on ``spec`` (in its folder): compiled?, realizable?, seconds, or why it failed."""
    try:
        run = subprocess.run([*python2, "-c", LTLMOP_COMPILE, spec.name, str(lib), py2_path], cwd=spec.parent,
                             capture_output=True, text=True, timeout=LTLMOP_TIMEOUT)
    except subprocess.TimeoutExpired:
        return {"compiled": False, "why": f"LTLMoP took over {LTLMOP_TIMEOUT} s"}
    for line in run.stdout.splitlines():
        if line.startswith("VERDICT "):
            return json.loads(line[len("VERDICT "):])
    last = [line for line in (run.stderr or run.stdout).splitlines() if line.strip()]
    return {"compiled": False, "why": last[-1].strip() if last else f"exit {run.returncode}"}


def semplan_verdict(spec: Path, out: Path) -> dict:
    """Import the project and check it: imported?, realizable?, seconds of the check."""
    semplan = [sys.executable, "-m", "semplan"]
    run = subprocess.run([*semplan, "import", "ltlmop", str(spec), "-o", str(out), "--force", "--json"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        return {"imported": False, "why": _first_error(run.stdout or run.stderr)}
    imported = json.loads(run.stdout)
    started = time.perf_counter()
    check = subprocess.run([*semplan, "check", "realizability", imported["spec"], "--json"], capture_output=True, text=True)
    seconds = time.perf_counter() - started
    try:
        answer = json.loads(check.stdout)
    except ValueError:
        return {"imported": True, "why": (check.stderr or check.stdout).strip()[:200], "spec": imported["spec"]}
    if "realizable" not in answer:
        return {"imported": True, "why": _first_error(check.stdout), "spec": imported["spec"]}
    return {"imported": True, "realizable": answer["realizable"], "seconds": seconds, "spec": imported["spec"],
            "notes": imported.get("notes", [])}


def _first_error(output: str) -> str:
    """The first diagnostic of a command's --json answer, or its first line."""
    try:
        return json.loads(output)["diagnostics"][0]["message"][:200]
    except (ValueError, KeyError, IndexError, TypeError):
        return (output.strip().splitlines() or ["no output"])[0][:200]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ltlmop", type=Path, help="an LTLMoP checkout (its src/lib and src/examples)")
    parser.add_argument("--python2", default="python2.7", help="the command that runs LTLMoP's Python 2.7")
    parser.add_argument("--py2-path", default="", help="a folder added to Python 2's path (numpy, Polygon2)")
    parser.add_argument("--verdicts", type=Path, help="LTLMoP's verdicts recorded by --record, instead of running it")
    parser.add_argument("--record", type=Path, help="write LTLMoP's verdicts to this JSON file")
    parser.add_argument("--work", type=Path, help="scratch folder (default: a temporary one)")
    parser.add_argument("--only", nargs="*", default=None, help="project names to run (default: all)")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--uncompiled", action="store_true",
                        help="import each project from a copy LTLMoP did not compile (no decomposed regions file)")
    args = parser.parse_args(argv)
    if args.ltlmop is None or examples_of(args.ltlmop) is None:
        print(f"skipped: no LTLMoP checkout (give --ltlmop DIR, a clone of github.com/VerifiableRobotics/LTLMoP); "
              f"{'none given' if args.ltlmop is None else f'{args.ltlmop} has no src/examples'}")
        return 0
    examples = examples_of(args.ltlmop)
    lib = examples.parent / "lib"
    work = args.work or Path(tempfile.mkdtemp(prefix="ltlmop-bench-"))
    copy = work / "examples"
    if not copy.exists():
        shutil.copytree(examples, copy)
    uncompiled = work / "uncompiled"
    if args.uncompiled and not uncompiled.exists():
        shutil.copytree(examples, uncompiled, ignore=shutil.ignore_patterns("*_decomposed.regions"))
    (work / "imported").mkdir(exist_ok=True)
    recorded = json.loads(args.verdicts.read_text()) if args.verdicts else {}
    python2 = shlex.split(args.python2)
    rows = []
    for spec in sorted(copy.rglob("*.spec")):
        key = str(spec.relative_to(copy))
        if args.only is not None and spec.stem not in args.only:
            continue
        theirs = recorded.get(key) or ltlmop_verdict(spec, lib, python2, args.py2_path)
        recorded[key] = theirs
        source = uncompiled / key if args.uncompiled else spec
        ours = semplan_verdict(source, work / "imported" / spec.stem) if theirs.get("compiled") else {}
        if ours:
            ours["from"] = "uncompiled" if args.uncompiled else "compiled"
        rows.append((key, theirs, ours))
        print(f"{key}: LTLMoP {theirs}; semplan {ours}", file=sys.stderr)
    if args.record:
        args.record.write_text(json.dumps(recorded, indent=2, sort_keys=True) + "\n")
    print_table(rows, args.markdown)
    compiled = [r for r in rows if r[1].get("compiled")]
    agree = [r for r in compiled if r[2].get("realizable") == r[1].get("realizable")]
    print(f"\n{len(agree)} of {len(compiled)} projects LTLMoP compiles get its verdict; "
          f"{len(rows) - len(compiled)} LTLMoP does not compile here.")
    return 0 if len(agree) == len(compiled) else 1


def _verdict(answer: dict) -> str:
    if "realizable" in answer and answer["realizable"] is not None:
        return "realizable" if answer["realizable"] else "unrealizable"
    return f"— ({answer.get('why', 'not run')})"


def print_table(rows, markdown: bool) -> None:
    header = ["project", "LTLMoP", "LTLMoP s", "semplan", "semplan s", "agree", "imported from"]
    lines = []
    for key, theirs, ours in rows:
        agree = "yes" if theirs.get("compiled") and ours.get("realizable") == theirs.get("realizable") else (
            "no" if theirs.get("compiled") else "—")
        lines.append([key, _verdict(theirs), f"{theirs['seconds']:.2f}" if "seconds" in theirs else "",
                      _verdict(ours) if ours else "", f"{ours['seconds']:.2f}" if "seconds" in ours else "", agree,
                      ours.get("from", "")])
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for line in lines:
            print("| " + " | ".join(cell.replace("|", "/") for cell in line) + " |")
    else:
        widths = [max(len(h), *(len(line[i]) for line in lines)) if lines else len(h) for i, h in enumerate(header)]
        for line in [header, *lines]:
            print("  ".join(cell.ljust(w) for cell, w in zip(line, widths)))


if __name__ == "__main__":
    os.environ.setdefault("PYTHONPATH", str(Path(__file__).resolve().parent.parent))
    sys.exit(main())
