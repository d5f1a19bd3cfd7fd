"""The optional parts of semplan and the one message for a missing one.

``pip install semplan`` installs what synthesizes, verifies and simulates;
robots, campaigns, the language server and PNG pictures or plots need the
packages of an extra (pyproject.toml's ``[project.optional-dependencies]``).
Their modules are imported only inside the features that use them, through
:func:`require`, so a command that needs a missing one stops with a message
naming the extra to install (exit 2) instead of a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module
from types import ModuleType

from semplan.errors import SemplanError


@dataclass(frozen=True)
class OptionalModule:
    """Where an optional module comes from: its extra, the distribution pip installs, any system library."""

    extra: str
    distribution: str
    system: str = ""


#: every optional module semplan imports, by its import name (tests/test_packaging.py holds this to pyproject.toml)
OPTIONAL = {
    "zenoh": OptionalModule("robot", "eclipse-zenoh"),
    "mcap": OptionalModule("robot", "mcap"),
    "foxglove_schemas_protobuf": OptionalModule("robot", "foxglove-schemas-protobuf"),
    "rosbags": OptionalModule("robot", "rosbags"),
    "distributed": OptionalModule("campaign", "dask[distributed]"),
    "pygls": OptionalModule("lsp", "pygls"),
    "lsprotocol": OptionalModule("lsp", "pygls"),
    "cairosvg": OptionalModule("render", "cairosvg", "the cairo library (libcairo2 on Debian and Ubuntu)"),
    "matplotlib": OptionalModule("render", "matplotlib"),
}


class MissingExtra(SemplanError):
    """A feature needs an optional package this installation lacks (or cannot load)."""


def require(module: str, feature: str) -> ModuleType:
    """``module`` imported, or :class:`MissingExtra` saying which extra ``feature`` needs.

    Any failure to import counts (ImportError, and the OSError of a package
    whose C library is missing, as cairosvg's without libcairo): the message
    quotes it, so a broken installation is told apart from an absent one.
    """
    try:
        return import_module(module)
    except (ImportError, OSError) as exc:
        raise MissingExtra(missing_extra_message(module, feature, exc)) from None


def missing_extra_message(module: str, feature: str, problem: BaseException) -> str:
    """What to install for ``feature``, given the error importing ``module`` raised."""
    home = OPTIONAL[module]
    system = f", and {home.system}" if home.system else ""
    reason = str(problem).strip().splitlines()[0] if str(problem).strip() else type(problem).__name__
    return (f"{feature} needs {home.distribution}{system}, which this installation cannot import ({reason}); "
            f"it comes with semplan's '{home.extra}' extra: pip install 'semplan[{home.extra}]'")
