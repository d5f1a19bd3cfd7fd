"""Package front doors that import their modules on first use.

``semplan.cli`` must start fast (issue 11: ``--help`` in 0.15 s), and importing
a package runs its ``__init__``: a front door that imported every module would
drag the solver, the planner or shapely into commands that need none of them.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Any


def lazy_exports(package: str, homes: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package`` that imports ``name`` from its submodule ``homes[name]``.

    It also gives the package a ``__dir__`` that lists those names before they are imported, so
    ``dir()``, ``help()`` and an editor's completion show the front door, not an empty module.
    """
    namespace = import_module(package).__dict__
    namespace["__dir__"] = lambda: sorted(set(namespace) | set(homes))

    def __getattr__(name: str) -> Any:
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{homes[name]}"), name)
        namespace[name] = value
        return value

    return __getattr__
