"""The stages import downwards only (docs/architecture.md, "Layout").

Every import statement of every module under semplan/ counts, also one inside
a function or under ``if TYPE_CHECKING``: an import deferred to run time is
still a dependency, and today's circle between the runtime and the simulated
house was made of exactly such an import.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

import networkx as nx
import pytest

import semplan

ROOT = Path(semplan.__file__).parent

#: the stages, lowest first; a stage imports nothing from the stages after it, nor from the others of its own row
STAGES = (
    ("semplan.errors", "semplan.lazy"),  # diagnostics and reading user files, which every stage shares
    ("semplan.extras",),  # the optional packages, and the message naming the extra that holds a missing one
    ("semplan.logic",),  # formulas and GR1Spec, the data the stages hand on
    ("semplan.world",),  # the floorplan (a spec's map line names one, so the compiler reads it)
    ("semplan.spec",),
    ("semplan.synthesis",),
    ("semplan.diagnosis",),
    ("semplan.request",),  # a task asked in words, turned into a spec for the map (``semplan task``)
    ("semplan.importers",),  # other tools' projects (LTLMoP) as a spec and a map (``semplan import ltlmop``)
    ("semplan.motion",),
    ("semplan.runtime",),  # the generic runtime with the handler and Zenoh robots
    ("semplan.execution",),  # the simulated house: one robot among the others
    ("semplan.campaign",),
    ("semplan.lsp", "semplan.render", "semplan.examples"),  # semplan.examples: the shipped example files
    ("semplan.api",),  # the library's functions, which ``import semplan`` exports and the commands use
    ("semplan.cli",),
    ("semplan.__main__",),
)
#: the modules of the generic runtime: they import no robot, not even one of the runtime package
GENERIC_RUNTIME = tuple(f"semplan.runtime.{name}" for name in ("loop", "robot", "monitor", "trace", "policies"))
#: the root package is the front door above every stage; all a stage may read from it is the version
ROOT_NAMES_FOR_STAGES = {"__version__"}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path) -> set[str]:
    """The semplan modules ``path`` imports; ``from package import name`` counts as the submodule when there is one."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "semplan")
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "semplan":
            assert node.level == 0, f"{path}: a relative import"
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                if (ROOT.parent / Path(*sub.split("."))).with_suffix(".py").exists() or (
                    ROOT.parent / Path(*sub.split("."))
                ).is_dir():
                    found.add(sub)
                elif node.module != "semplan" or alias.name not in ROOT_NAMES_FOR_STAGES:
                    found.add(node.module)
    return found


def stage_of(module: str) -> int | None:
    """The row of ``module`` in STAGES (the longest package that holds it), None for the root package."""
    for index, row in enumerate(STAGES):
        if any(module == p or module.startswith(p + ".") for p in row):
            return index
    return None


def package_of(module: str) -> str:
    """The package of STAGES that holds ``module`` (a module of none stands for itself)."""
    return next((p for row in STAGES for p in row if module == p or module.startswith(p + ".")), module)


def package_files() -> list[Path]:
    """The modules of the package; a symlinked folder (semplan/examples links to the example files) is not one."""
    return sorted(Path(folder, name) for folder, _, names in os.walk(ROOT) for name in names if name.endswith(".py"))


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return {module_name(path): imports_of(path) for path in package_files()}


def test_every_module_belongs_to_a_stage(graph):
    """A new package must be given its place in the stage order before it can be imported."""
    assert [m for m in graph if m != "semplan" and stage_of(m) is None] == []


def test_no_stage_imports_a_stage_above_it_or_beside_it(graph):
    wrong = sorted(
        f"{module} imports {target}"
        for module, targets in graph.items()
        if module != "semplan"
        for target in targets
        if package_of(module) != package_of(target)
        and (stage_of(target) is None or stage_of(target) >= stage_of(module))
    )
    assert wrong == []


def test_the_generic_runtime_imports_no_robot(graph):
    """The loop, the Robot protocol, the monitor, the trace and the policies: not the house, not a transport."""
    assert [m for m in GENERIC_RUNTIME if m not in graph] == []
    wrong = sorted(
        f"{module} imports {target}"
        for module in GENERIC_RUNTIME
        for target in graph[module]
        if stage_of(target) is None
        or stage_of(target) > stage_of("semplan.runtime")
        or (package_of(target) == "semplan.runtime" and target not in GENERIC_RUNTIME + ("semplan.runtime",))
    )
    assert wrong == []


def test_no_import_circle_between_packages(graph):
    packages = nx.DiGraph()
    for module, targets in graph.items():
        for target in targets:
            if module != "semplan" and target != "semplan" and package_of(module) != package_of(target):
                packages.add_edge(package_of(module), package_of(target))
    assert list(nx.simple_cycles(packages)) == []


def test_the_checks_see_an_import_inside_a_function(tmp_path):
    """The circle this test was written against was an import inside a function."""
    module = tmp_path / "late.py"
    module.write_text("def run():\n    from semplan.runtime.loop import Runtime\n    import semplan.execution\n")
    assert imports_of(module) == {"semplan.runtime.loop", "semplan.execution"}
