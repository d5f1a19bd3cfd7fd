"""GR(1) benchmark families from the literature, written as semplan specs (see each module).

``FAMILIES`` maps a family name to its generator and the sizes bench/synth.py
runs (chosen on the 2-core development machine to span about 1 s to 120 s of
slugs' time). A generator returns a :class:`Instance`: the GR(1) spec, from
which the slugsin file is written, and, where the spec language can say it, the
``.spec`` text it was compiled from.

loadbalancer, traffic and philosophers are held out: the solver is tuned on
the other families, and these show whether what it learnt carries over.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from semplan.logic.gr1 import GR1Spec


@dataclass(frozen=True)
class Instance:
    spec: GR1Spec
    #: the structured-English source, when the family is written in the spec language
    source: str | None = None


@dataclass(frozen=True)
class Family:
    generate: Callable[[int], Instance]
    sizes: tuple[int, ...]
    #: sizes for --quick (slugs well under a second)
    quick_sizes: tuple[int, ...]


def write_instance(instance: Instance, folder: Path) -> Path:
    """Write ``<name>.slugsin`` (and ``<name>.spec`` when there is a source) into ``folder``; the slugsin path."""
    from semplan.logic.slugsin import write_slugsin

    slugsin = folder / f"{instance.spec.name}.slugsin"
    slugsin.write_text(write_slugsin(instance.spec), encoding="utf-8")
    if instance.source is not None:
        (folder / f"{instance.spec.name}.spec").write_text(instance.source, encoding="utf-8")
    return slugsin


def families() -> dict[str, Family]:
    from . import buildings
    from . import amba, arbiter, evasion, genbuf, household, lift, loadbalancer, philosophers, pursuit, traffic

    return {
        "arbiter": arbiter.FAMILY,
        "lift": lift.FAMILY,
        "amba": amba.FAMILY,
        "genbuf": genbuf.FAMILY,
        "evasion": evasion.FAMILY,
        "household": household.FAMILY,
        "pursuit": pursuit.FAMILY,
        "loadbalancer": loadbalancer.FAMILY,
        "traffic": traffic.FAMILY,
        "philosophers": philosophers.FAMILY,
        **buildings.FAMILIES,
    }
