"""Household requests in plain English become task specs (``semplan task``, docs/tasks.md).

The understanding is deterministic and offline: the request grammar
(:mod:`semplan.request.grammar`) over the map's own words
(:mod:`semplan.request.vocabulary`) and a knowledge base of where things
usually are (:mod:`semplan.request.knowledge`); :mod:`semplan.request.plan`
writes the spec and :mod:`semplan.request.report` tells an unrealizable
request back in its own words. This stage sits above spec, world, synthesis
and diagnosis, and below the CLI.
"""

from semplan.lazy import lazy_exports

_HOME = {
    "translate": "translate", "TaskRequest": "translate", "NeedsAnswer": "plan", "Question": "plan", "Task": "plan",
    "load_knowledge": "knowledge", "explain_unrealizable": "report",
}

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
