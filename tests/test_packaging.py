"""The package: a lean core with extras, a message naming the extra a command lacks, the wheel's contents.

The core is tested by running the command line in a fresh interpreter where
every optional module (and scipy, which the core no longer uses) fails to
import, as in a venv made by ``pip install semplan``; bench/install.py makes
such venvs for real (from the package index, so not in the tests).
"""

from __future__ import annotations

import ast
import json
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml

import semplan
from semplan.examples import PATTERNS, examples
from semplan.extras import OPTIONAL

REPO = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
EXTRAS = PYPROJECT["project"]["optional-dependencies"]
#: modules a venv without extras lacks: every optional one, and scipy
ABSENT = sorted({*OPTIONAL, "dask", "scipy"})
#: the files the README's commands name
README_FILES = ("specs/beer.spec", "specs/house-rules.spec", "maps/house.yaml", "scenarios/beer-door-closed.yaml",
                "scenarios/faults-household.yaml", "robots/house-zenoh.yaml", "specs/office-delivery.spec",
                "maps/office.yaml")

#: runs the command line with ``absent`` modules failing to import as ``failure`` says (the argv follows)
WITHOUT = """
import sys
absent, failure = set(sys.argv[1].split(",")), sys.argv[2]
class Absent:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in absent:
            if failure == "oserror":  # as cairocffi fails when the cairo library is not installed
                raise OSError("no library called \\"cairo-2\\" was found")
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None
sys.meta_path.insert(0, Absent())
from semplan.cli import main
main(sys.argv[3:], prog_name="semplan")
"""


def semplan_without(absent, *args: str, cwd: Path, failure: str = "missing") -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", WITHOUT, ",".join(absent), failure, *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def copied(tmp_path_factory) -> Path:
    """The examples as `semplan examples copy` lays them out, where the README's commands run."""
    folder = tmp_path_factory.mktemp("examples") / "semplan-examples"
    done = subprocess.run([sys.executable, "-m", "semplan", "examples", "copy", str(folder)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return folder


def requirement_name(requirement: str) -> str:
    return re.match(r"[A-Za-z0-9_.\-]+(\[[^\]]*\])?", requirement).group(0).lower()


# -- the extras ---------------------------------------------------------------------------------------------------


def test_every_optional_module_comes_with_the_extra_that_names_it():
    for module, home in OPTIONAL.items():
        assert home.distribution.lower() in {requirement_name(r) for r in EXTRAS[home.extra]}, module


def test_every_package_of_an_extra_is_one_semplan_names_in_its_message():
    named = {(home.extra, home.distribution.lower()) for home in OPTIONAL.values()}
    for extra in ("robot", "campaign", "lsp", "render"):
        for requirement in EXTRAS[extra]:
            assert (extra, requirement_name(requirement)) in named, requirement


def test_every_module_semplan_requires_is_in_the_table():
    """A require() of a module the table lacks would fail with a KeyError where it should name the extra."""
    for path in (REPO / "semplan").rglob("*.py"):
        for module in re.findall(r"\brequire\(\s*\"([\w.]+)\"", path.read_text(encoding="utf-8")):
            assert module in OPTIONAL, f"{path.relative_to(REPO)}: require({module!r}) is not in semplan.extras.OPTIONAL"


#: the one module that imports an optional package at its top: the pygls wiring, imported by `semplan lsp` after require()
TOP_LEVEL_OPTIONAL_IMPORTS = {"semplan/lsp/server.py"}


def imports_run_on_import(node: ast.AST):
    """The import statements a module runs when it is imported: not those in functions or under TYPE_CHECKING."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(child, ast.If) and ast.unparse(child.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            yield from (i for branch in child.orelse for i in imports_run_on_import(ast.Module([branch], [])))
            continue
        if isinstance(child, ast.Import):
            yield from (alias.name for alias in child.names)
        elif isinstance(child, ast.ImportFrom):
            yield child.module or ""
        else:
            yield from imports_run_on_import(child)


def test_optional_packages_are_imported_inside_the_functions_that_use_them():
    for path in sorted((REPO / "semplan").rglob("*.py")):
        name = path.relative_to(REPO).as_posix()
        optional = [m for m in imports_run_on_import(ast.parse(path.read_text(encoding="utf-8"))) if m.split(".")[0] in ABSENT]
        assert not optional or name in TOP_LEVEL_OPTIONAL_IMPORTS, f"{name} imports {optional} when it is imported"


def test_all_is_every_extra_and_test_pulls_in_all():
    assert EXTRAS["all"] == ["semplan[robot,campaign,lsp,render]"]
    assert set(EXTRAS) == {"robot", "campaign", "lsp", "render", "all", "test"}
    assert "semplan[all]" in EXTRAS["test"]


def test_the_core_needs_none_of_the_optional_packages_nor_scipy():
    core = {requirement_name(r) for r in PYPROJECT["project"]["dependencies"]}
    assert core == {"lark", "click", "rich", "pyyaml", "dd", "networkx", "numpy", "shapely"}


# -- the core, without any extra ----------------------------------------------------------------------------------


def test_the_core_checks_synthesizes_and_simulates_without_any_extra(copied, tmp_path):
    realizable = semplan_without(ABSENT, "check", "realizability", "specs/beer.spec", cwd=copied)
    assert realizable.returncode == 0, realizable.stderr
    controller = tmp_path / "beer.json"
    synth = semplan_without(ABSENT, "synth", "specs/beer.spec", "-o", str(controller), cwd=copied)
    assert synth.returncode == 0, synth.stderr
    assert json.loads(controller.read_text())["states"]
    picture = tmp_path / "beer-run.svg"
    run = semplan_without(ABSENT, "simulate", "specs/beer.spec", "--scenario", "scenarios/beer-door-closed.yaml",
                          "--render", str(picture), cwd=copied)
    assert run.returncode == 0, run.stderr
    assert "task done" in run.stdout and picture.read_text().startswith("<svg")


def test_a_robot_of_python_handlers_runs_on_the_core(copied, tmp_path):
    """Only Zenoh (and ROS 2, recordings) need the robot extra: a robot file of Python handlers does not."""
    sys.path.insert(0, str(REPO / "tests"))
    from test_runtime_handlers import robot_file

    shutil.copy(REPO / "tests" / "toyrobot.py", tmp_path)
    path, _ = robot_file(tmp_path)
    done = semplan_without(ABSENT, "run", "specs/beer.spec", "--robot", path, "--max-steps", "12", cwd=copied)
    assert done.returncode in (0, 1), done.stderr
    assert "task " in done.stdout and "semplan[" not in done.stdout + done.stderr and "Traceback" not in done.stderr


NEEDS_AN_EXTRA = [
    (["simulate", "specs/beer.spec", "--render", "OUT.png"], "render"),
    (["simulate", "specs/beer.spec", "--record", "OUT.mcap"], "robot"),
    (["replay", "OUT.mcap"], "robot"),
    (["run", "specs/beer.spec", "--robot", "robots/house-zenoh.yaml"], "robot"),
    (["robot", "serve", "maps/house.yaml"], "robot"),
    (["campaign", "specs/beer.spec", "--faults", "scenarios/faults-household.yaml", "--runs", "2"], "campaign"),
    (["lsp"], "lsp"),
]


@pytest.mark.parametrize(("command", "extra"), NEEDS_AN_EXTRA, ids=[" ".join(c[:2]) for c, _ in NEEDS_AN_EXTRA])
def test_a_command_that_needs_a_missing_extra_names_it_and_exits_2(copied, tmp_path, command, extra):
    out = tmp_path / "out"
    args = [str(out) + a[3:] if a.startswith("OUT") else a for a in command]
    done = semplan_without(ABSENT, *args, cwd=copied)
    assert done.returncode == 2, done.stdout + done.stderr
    assert f"pip install 'semplan[{extra}]'" in done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    assert not list(tmp_path.iterdir())  # nothing written


def test_the_campaign_report_needs_matplotlib_and_says_so_before_any_run(copied, tmp_path):
    report = tmp_path / "r.html"
    done = semplan_without(["matplotlib"], "campaign", "specs/beer.spec", "--faults", "scenarios/faults-household.yaml",
                           "--runs", "2", "--report", str(report), cwd=copied)
    assert done.returncode == 2 and "pip install 'semplan[render]'" in done.stderr
    assert "campaign --report" in done.stderr and not report.exists()


def test_a_missing_extra_in_json(copied, tmp_path):
    done = semplan_without(ABSENT, "simulate", "specs/beer.spec", "--render", str(tmp_path / "x.png"), "--json", cwd=copied)
    assert done.returncode == 2
    (diagnostic,) = json.loads(done.stdout)["diagnostics"]
    assert "cairosvg" in diagnostic["message"] and "pip install 'semplan[render]'" in diagnostic["message"]


def test_cairosvg_without_the_cairo_library_is_a_message_not_a_traceback(copied, tmp_path):
    """cairosvg installs without libcairo and then fails to import with an OSError (issue 24)."""
    done = semplan_without(["cairosvg"], "simulate", "specs/beer.spec", "--render", str(tmp_path / "x.png"), cwd=copied,
                           failure="oserror")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert 'no library called "cairo-2"' in done.stderr and "libcairo2" in done.stderr
    assert "pip install 'semplan[render]'" in done.stderr


# -- the examples -------------------------------------------------------------------------------------------------


def test_the_examples_hold_what_the_readme_uses():
    shipped = {e.path for e in examples()}
    assert set(README_FILES) <= shipped
    for name in re.findall(r"(?<![\w/.])((?:specs|maps|scenarios|robots)/[\w./-]+\.(?:spec|yaml))", (REPO / "README.md").read_text()):
        assert name in shipped, name


def test_the_package_data_is_the_examples_patterns():
    package_data = PYPROJECT["tool"]["setuptools"]["package-data"]
    assert tuple(package_data["semplan.examples"]) == PATTERNS
    for folder in ("specs", "maps", "scenarios", "robots"):
        link = REPO / "semplan" / "examples" / folder
        assert link.is_symlink() and link.resolve() == REPO / folder  # the top-level folders stay the source


def test_examples_list_in_json():
    done = subprocess.run([sys.executable, "-m", "semplan", "examples", "list", "--json"], capture_output=True, text=True)
    listed = {e["path"]: e for e in json.loads(done.stdout)["examples"]}
    assert listed["specs/beer.spec"]["kind"] == "spec"
    assert listed["specs/beer.spec"]["summary"] == "Bring a beer from the fridge to the bedroom."
    assert listed["maps/house.yaml"]["bytes"] == (REPO / "maps" / "house.yaml").stat().st_size


def test_examples_copy_lays_them_out_as_the_source_tree(copied):
    for example in examples():
        assert (copied / example.path).read_bytes() == (REPO / example.path).read_bytes()


def test_examples_copy_never_overwrites_and_writes_nothing_when_refused(tmp_path):
    mine = tmp_path / "specs" / "beer.spec"
    mine.parent.mkdir()
    mine.write_text("my own beer\n")
    done = subprocess.run([sys.executable, "-m", "semplan", "examples", "copy", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 2 and "specs/beer.spec" in done.stderr and "nothing was copied" in done.stderr
    assert mine.read_text() == "my own beer\n"
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")) == ["specs", "specs/beer.spec"]


@pytest.mark.parametrize("where", ["missing/parent/folder", "a-file"])
def test_examples_copy_refuses_a_folder_it_cannot_make(tmp_path, where):
    (tmp_path / "a-file").write_text("x")
    done = subprocess.run([sys.executable, "-m", "semplan", "examples", "copy", str(tmp_path / where), "--json"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and json.loads(done.stdout)["ok"] is False
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


# -- the wheel ----------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> zipfile.ZipFile:
    sys.path.insert(0, str(REPO / "bench"))
    from install import build_wheel

    built = build_wheel(tmp_path_factory.mktemp("wheel"), isolated=False)
    with zipfile.ZipFile(built) as archive:
        yield archive


def test_the_wheel_carries_the_examples_grammar_types_and_licence(wheel):
    names = set(wheel.namelist())
    for example in examples():
        entry = f"semplan/examples/{example.path}"
        assert entry in names, entry
        assert wheel.read(entry) == (REPO / example.path).read_bytes()
    assert {"semplan/grammars/semplan.lark", "semplan/py.typed", "semplan/examples/__init__.py"} <= names
    # every file of the package that git tracks, data as well as code (semplan task reads request/knowledge.yaml)
    tracked = subprocess.run(["git", "ls-files", "semplan"], capture_output=True, text=True, check=True, cwd=REPO).stdout
    assert {f for f in tracked.split() if "/examples/" not in f and "/grammars" not in f} <= names
    licence = next(n for n in names if n.endswith(".dist-info/licenses/LICENSE"))
    assert wheel.read(licence) == (REPO / "LICENSE").read_bytes()
    assert not any(n.startswith(("tests/", "bench/", "specs/", "maps/")) for n in names)
    assert all((info.external_attr >> 28) != 0o12 for info in wheel.infolist())  # no symlinks: real files


def test_the_wheels_metadata_has_a_lean_core_and_the_extras(wheel):
    metadata = wheel.read(next(n for n in wheel.namelist() if n.endswith(".dist-info/METADATA"))).decode()
    requires = re.findall(r"^Requires-Dist: (.*)$", metadata, re.M)
    core = {requirement_name(r) for r in requires if "extra ==" not in r}
    assert core == {"lark", "click", "rich", "pyyaml", "dd", "networkx", "numpy", "shapely"}
    assert set(re.findall(r"^Provides-Extra: (.*)$", metadata, re.M)) == set(EXTRAS)
    assert re.search(r"^License-Expression: MIT$", metadata, re.M)
    assert "Typing :: Typed" in metadata


def test_the_citation_file_matches_the_package():
    citation = yaml.safe_load((REPO / "CITATION.cff").read_text(encoding="utf-8"))
    assert citation["cff-version"] == "1.2.0"
    assert citation["version"] == PYPROJECT["project"]["version"] == semplan.__version__
    assert citation["license"] == PYPROJECT["project"]["license"] == "MIT"
    assert "MIT License" in (REPO / "LICENSE").read_text()
