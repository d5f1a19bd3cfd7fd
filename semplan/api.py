"""semplan as a library: one function for each step of the pipeline (docs/api.md).

Each is a thin door to the stage that does the work, so the command line and a
script get the same answers; ``import semplan`` exports them lazily
(``semplan.load`` imports this module on first use, and this module imports a
stage only inside the function that needs it). Errors in what a caller gives
(a spec, a map, a controller) are :class:`semplan.errors.SemplanError`.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from semplan.execution.scenario import Scenario
    from semplan.logic.gr1 import GR1Spec
    from semplan.runtime.trace import Trace
    from semplan.synthesis.controller import ExplicitController, Strategy
    from semplan.synthesis.solver import SynthesisResult
    from semplan.synthesis.verifier import VerificationReport
    from semplan.world.model import Floorplan

PathLike = str | os.PathLike[str]


def load(spec: PathLike, map: PathLike | None = None) -> GR1Spec:
    """The GR(1) form of a ``.spec`` file (compiled, with its includes and map; ``map`` overrides its map
    line) or of a ``.slugsin`` file (read as it is)."""
    spec = os.fspath(spec)
    if spec.endswith(".slugsin"):
        from semplan.errors import SemplanError
        from semplan.logic.slugsin import read_slugsin

        if map is not None:
            raise SemplanError("a map (--map) applies to .spec files, not to .slugsin files")
        return read_slugsin(spec)
    from semplan.execution.verbs import check_declared_actions
    from semplan.spec import compile_file

    compiled = compile_file(spec, map_path=None if map is None else os.fspath(map))
    check_declared_actions(compiled)
    return compiled


def compile_text(text: str, filename: str = "<string>", map: PathLike | None = None) -> GR1Spec:
    """The GR(1) form of spec text; its includes and map line are found relative to ``filename``."""
    from semplan.spec import compile_text as compile_spec

    return compile_spec(text, filename, map_path=None if map is None else os.fspath(map))


def parse_slugsin(text: str, filename: str = "<slugsin>") -> GR1Spec:
    """The GR(1) spec a slugsin text (the interchange format of slugs) describes."""
    from semplan.logic.slugsin import parse_slugsin as parse

    return parse(text, filename)


def to_slugsin(spec: GR1Spec) -> str:
    """``spec`` in the slugsin format (what `semplan compile --to slugsin` prints)."""
    from semplan.logic.slugsin import write_slugsin

    return write_slugsin(spec)


def check_realizable(spec: GR1Spec, semantics: str = "default") -> SynthesisResult:
    """Only the verdict (``.realizable``), stopping as soon as an initial state is known to lose."""
    from semplan.synthesis.solver import check_realizable as check

    return check(spec, semantics)


def synthesize(spec: GR1Spec, semantics: str = "default", counterstrategy: bool = True) -> SynthesisResult:
    """The verdict with a symbolic strategy (``.strategy``, when realizable) or the environment's
    counterstrategy (``.counterstrategy``, when not and asked for)."""
    from semplan.synthesis.solver import synthesize as solve

    return solve(spec, semantics, counterstrategy=counterstrategy)


def extract(strategy: Strategy, minimize: bool = False, **caps) -> ExplicitController:
    """The explicit Mealy machine of a symbolic strategy (``.to_json()``, ``.to_dot()``); ``caps`` are
    those of :func:`semplan.synthesis.explicit.extract_explicit` (``max_states`` and others, capped by default)."""
    from semplan.synthesis.explicit import extract_explicit

    return extract_explicit(strategy, minimize=minimize, **caps)


def verify(spec: GR1Spec, controller: ExplicitController | PathLike, semantics: str | None = None) -> VerificationReport:
    """The independent verifier: does ``controller`` (an explicit machine, or a controller file in any
    format `semplan check controller` reads) satisfy ``spec``? ``.ok``, ``.failures``, ``.checks``."""
    from semplan.synthesis.symbolic_verifier import verify_explicit, verify_symbolic

    if not isinstance(controller, (str, os.PathLike)):
        return verify_explicit(spec, controller, semantics)
    from semplan.synthesis.controller import ExplicitController, read_json_document
    from semplan.synthesis.ctrl_file import looks_symbolic
    from semplan.synthesis.slugs_json import from_slugs_json, looks_like_slugs

    path = os.fspath(controller)
    data = read_json_document(path)
    if looks_symbolic(data):
        return verify_symbolic(spec, data, path, semantics)
    if looks_like_slugs(data):
        return verify_explicit(spec, from_slugs_json(data, spec, path), semantics or "default", kind="slugs")
    return verify_explicit(spec, ExplicitController.from_json(data, spec, source=path), semantics)


def load_floorplan(path: PathLike) -> Floorplan:
    """A floorplan YAML file, loaded and checked (docs/floorplan.md)."""
    from semplan.world.loader import load_floorplan as load_plan

    return load_plan(os.fspath(path))


def load_scenario(path: PathLike) -> Scenario:
    """A scenario YAML file: what the environment does in a simulated run (docs/simulation.md)."""
    from semplan.execution.scenario import load_scenario as load_scripted

    return load_scripted(os.fspath(path))


def simulate(
    spec: GR1Spec,
    floorplan: Floorplan | PathLike | None = None,
    scenario: Scenario | PathLike | None = None,
    *,
    strategy: Strategy | None = None,
    seed: int = 0,
    samples: int = 2000,
    **options,
) -> Trace:
    """Run ``strategy`` (by default the one :func:`synthesize` finds for ``spec``) in the simulated house
    of ``floorplan`` (by default the spec's map) under ``scenario``, on a roadmap of ``samples`` points.

    ``options`` are those of :func:`semplan.execution.simulate` (``max_steps``, ``sync``,
    ``goal_order``, ``reenter``); the trace's ``.outcome`` says how the run ended.
    """
    from semplan.errors import SemplanError
    from semplan.execution import simulate as run
    from semplan.motion.roadmap import Roadmap

    if floorplan is None:
        floorplan = spec.metadata.get("map")
        if not floorplan:
            raise SemplanError(f"{spec.name}: simulate needs a floorplan: pass one, or give the spec a map line")
    if isinstance(floorplan, (str, os.PathLike)):
        floorplan = load_floorplan(floorplan)
    if isinstance(scenario, (str, os.PathLike)):
        scenario = load_scenario(scenario)
    if strategy is None:
        result = synthesize(spec, counterstrategy=False)
        if not result.realizable:
            raise SemplanError(f"{spec.name}: the spec is unrealizable; no controller satisfies it, so there is nothing to simulate")
        strategy = result.strategy
    roadmap = Roadmap.build(floorplan, samples=samples, k=12, seed=seed)
    return run(strategy, floorplan, roadmap, scenario, seed=seed, **options)


__all__ = ["check_realizable", "compile_text", "extract", "load", "load_floorplan", "load_scenario", "parse_slugsin",
           "simulate", "synthesize", "to_slugsin", "verify"]
