"""The controller a campaign ships to its workers: the symbolic strategy, as the document of its ``.ctrl`` file.

Always the symbolic form: with the answers a worker remembers
(:class:`RememberedSteps`) a step costs what a look-up in the explicit
machine costs (about 10 microseconds on the beer task), while the
explicit machine of a house of real size does not fit (the office floor's has
more than 262,000 states) and a large one is slow to extract and to ship;
docs/campaigns.md has the figures. What a worker runs is exactly the
``controller.ctrl`` the worst-runs folder holds for a replay, the same bytes
``synth -o`` writes: the document is in the canonical form of
:func:`semplan.synthesis.ctrl_file.canonical`, so the campaign's key (what
``--resume`` trusts) does not depend on the solve.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import ControllerState, Strategy

#: answers a worker remembers before it starts over (a few kilobytes each)
REMEMBERED_STEPS = 10_000


@dataclass(frozen=True)
class ShippedController:
    #: the ``.ctrl`` file's JSON document, in canonical form
    document: dict
    #: the name of its file in the worst-runs folder
    file_name = "controller.ctrl"

    @property
    def mark(self) -> str:
        """What the first lines of its file hold, so that a campaign replaces only a file a campaign wrote."""
        return f'"format": "{self.document["format"]}"'

    @property
    def nodes(self) -> int:
        return sum(1 for key in (self.document.get("bdd") or {}) if key.isdigit())

    def text(self) -> str:
        from semplan.synthesis.ctrl_file import document_text

        return document_text(self.document)

    def load(self, spec: GR1Spec) -> "RememberedSteps":
        """The strategy to step, in a BDD manager of its own (a worker does this once per campaign)."""
        from semplan.synthesis.ctrl_file import parse_controller

        return RememberedSteps(parse_controller(self.document, spec, source="<campaign controller>"))


def start_run(strategy: Strategy) -> None:
    """Before each run of a worker: a symbolic strategy numbers its states from 0 again (see RememberedSteps)."""
    if isinstance(strategy, RememberedSteps):
        strategy.start_run()


class RememberedSteps:
    """A symbolic strategy whose answers a worker remembers across runs.

    Stepping the BDDs costs about ten times what a look-up in the explicit
    machine costs (134 against 13 microseconds on the beer task), while the
    runs of a campaign visit the same few states again and again; the
    strategy is deterministic, so an answer, once known, is the answer.
    States are numbered per run in the order they first appear, which is how
    a freshly loaded strategy numbers them: a run's trace is the same on a
    worker that ran a thousand runs before as in ``simulate --controller
    c.ctrl``. Both tables are bounded: the numbers hold one run's states, the
    answers at most ``limit``.
    """

    def __init__(self, strategy, limit: int = REMEMBERED_STEPS):
        self.strategy, self.spec, self.limit = strategy, strategy.spec, limit
        self._inputs = [v.name for v in strategy.spec.inputs]
        self._answers: dict[tuple, tuple | None] = {}
        self._numbers: dict[tuple, int] = {}

    def __getattr__(self, name: str):
        """What the goal scheduler asks besides steps (goals met, waits, look-ahead inputs) comes from the strategy."""
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.strategy, name)

    def start_run(self) -> None:
        self._numbers.clear()
        self.strategy.forget_states()

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        return self._answer(("initial", tuple(sorted(inputs.items()))), lambda: self.strategy.initial(inputs))

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None:
        # the strategy reads only the inputs of the spec
        key = (tuple(sorted(state.values.items())), state.goal, tuple(inputs.get(name) for name in self._inputs))
        return self._answer(key, lambda: self.strategy.successor(state, inputs))

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        return self._answer(("reenter", tuple(sorted(values.items())), mode), lambda: self.strategy.reenter(values, mode))

    def _answer(self, key: tuple, step) -> ControllerState | None:
        if key not in self._answers:
            if len(self._answers) >= self.limit:
                self._answers.clear()
            answer = step()
            self._answers[key] = None if answer is None else (answer.values, answer.goal)
        known = self._answers[key]
        if known is None:
            return None
        values, goal = known
        number = self._numbers.setdefault((tuple(sorted(values.items())), goal), len(self._numbers))
        return ControllerState(number, values, goal)


def campaign_controller(spec: GR1Spec) -> ShippedController | None:
    """Solve once; the controller every worker gets, or None when the spec is unrealizable."""
    from semplan.synthesis.ctrl_file import controller_document
    from semplan.synthesis.solver import synthesize

    result = synthesize(spec, counterstrategy=False)
    if not result.realizable:
        return None
    return ShippedController(controller_document(result.strategy))
