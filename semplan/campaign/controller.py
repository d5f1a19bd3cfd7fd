"""The controller a campaign ships to its workers: the explicit machine while it is small, else the symbolic strategy.

Both forms travel as the JSON document of their controller file (a
``semplan-controller`` or a ``.ctrl`` ``semplan-symbolic-controller``), so
what a worker runs is exactly what the worst-runs folder holds for a replay.
The symbolic document is put in a canonical form first: dd numbers its nodes
by their memory addresses, which differ from one solve to the next, and the
campaign's key (what ``--resume`` trusts) must not.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import ExplicitController, Strategy

#: an explicit controller larger than this is not extracted: the campaign ships the symbolic strategy instead
MAX_CONTROLLER_STATES = 200_000


@dataclass(frozen=True)
class ShippedController:
    #: "explicit" or "symbolic"
    form: str
    #: the controller file's JSON document
    document: dict
    #: one sentence for the output: why this form
    why: str

    @property
    def file_name(self) -> str:
        """The name of its file in the worst-runs folder (``simulate --controller`` tells the forms by content)."""
        return "controller.json" if self.form == "explicit" else "controller.ctrl"

    @property
    def mark(self) -> str:
        """What the first lines of its file hold, so that a campaign replaces only a file a campaign wrote."""
        return f'"format": "{self.document["format"]}"'

    def text(self) -> str:
        return json.dumps(self.document, indent=1) + "\n"

    def identity(self) -> dict:
        """The document without what differs from one solve to the next (the explicit one's timings)."""
        return {k: v for k, v in self.document.items() if k != "stats"}

    def load(self, spec: GR1Spec) -> Strategy:
        """The controller to step (a worker does this once, into a BDD manager of its own for the symbolic form)."""
        if self.form == "explicit":
            return ExplicitController.from_json(self.document, spec)
        from semplan.synthesis.ctrl_file import parse_controller

        return parse_controller(self.document, spec, source="<campaign controller>")


def start_run(strategy: Strategy) -> None:
    """Before each run: a symbolic strategy numbers states from 0 again, as a freshly loaded one does.

    Then a run's trace is the same on a worker that ran a thousand runs
    before as in ``simulate --controller c.ctrl``, and the strategy's table of
    state numbers holds one run's states, not every state of every run.
    """
    from semplan.synthesis.strategy import SymbolicStrategy

    if isinstance(strategy, SymbolicStrategy):
        strategy.forget_states()


def campaign_controller(spec: GR1Spec, max_states: int = MAX_CONTROLLER_STATES,
                        symbolic: bool = False) -> ShippedController | None:
    """Solve once; the controller every worker gets, or None when the spec is unrealizable.

    Explicit when it has at most ``max_states`` states, else (or with
    ``symbolic``) the symbolic strategy; docs/campaigns.md says why the rule
    is this one.
    """
    from semplan.synthesis.ctrl_file import controller_text
    from semplan.synthesis.explicit import TooManyStates, extract_explicit
    from semplan.synthesis.solver import synthesize

    result = synthesize(spec, counterstrategy=False)
    if not result.realizable:
        return None
    why = "symbolic, as asked"
    if not symbolic:
        try:
            controller = extract_explicit(result.strategy, max_states=max_states)
            return ShippedController("explicit", controller.to_json(), f"explicit, {len(controller.states):,} states")
        except TooManyStates:
            why = f"symbolic: the explicit controller would have more than {max_states:,} states"
    return ShippedController("symbolic", canonical(json.loads(controller_text(result.strategy))), why)


def canonical(document: dict) -> dict:
    """A ``.ctrl`` document with its nodes numbered 2, 3, ... in dump order and its levels sorted by name.

    dd writes the nodes children first from the roots in a fixed order, so
    equal BDDs under the same variable order give equal documents; the sign
    of a reference (a complemented edge) is kept. Numbering starts at 2: dd's
    loader reads 1 and -1 as the constants.
    """
    dump = document.get("bdd")
    if dump is None:
        return document
    numbers: dict[int, int] = {}

    def ref(x):
        return x if x in ("T", "F") else (numbers[abs(x)] if x > 0 else -numbers[abs(x)])

    nodes = {}
    for key, (level, low, high) in ((k, v) for k, v in dump.items() if k not in ("level_of_var", "roots")):
        numbers[int(key)] = len(numbers) + 2
        nodes[str(numbers[int(key)])] = [level, ref(low), ref(high)]
    renumbered = {"level_of_var": dict(sorted(dump["level_of_var"].items())),
                  "roots": {name: ref(u) for name, u in dump["roots"].items()}, **nodes}
    return {**document, "bdd": renumbered}
