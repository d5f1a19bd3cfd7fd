r"""The GR(1) intermediate form: typed variables and the six parts of a GR(1) spec.

A GR(1) specification is an implication between two conjunctions of

    init  /\  G safety  /\  /\_i GF liveness_i

one for the environment (assumptions) and one for the system (guarantees).
Every clause keeps the source span of the rule it came from, so later stages
(diagnosis, the language server) can point back at the user's words.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

from semplan.errors import SourceSpan
from semplan.logic.expr import Expr

Owner = Literal["env", "sys"]

#: What a variable means to the executor; see docs/architecture.md.
#:  location    the robot's region (sys, enumeration of region names)
#:  action      a robot action primitive, on for this step (sys, bool); ``verb``/``target`` say which
#:  openable    whether a door or container is open (env, bool); ``target`` names it
#:  sensor      any other environment boolean the world reports (env, bool)
#:  placement   whether an object lies in a region or container (env, bool); ``target`` is "<object> in <place>"
#:  memory      a robot memory proposition (sys, bool)
#:  variable    a user-declared finite-domain or boolean variable (either owner)
Role = Literal["location", "action", "openable", "sensor", "placement", "memory", "variable"]


@dataclass(frozen=True)
class BoolDomain:
    def size(self) -> int:
        return 2


@dataclass(frozen=True)
class EnumDomain:
    values: tuple[str, ...]

    def size(self) -> int:
        return len(self.values)


#: the most values an integer variable may take: every reader checks it, as the verifier, the explicit
#: controller and the compiler list a domain value by value (a 16-bit counter is 65,536 values)
MAX_INT_DOMAIN_VALUES = 65_536


@dataclass(frozen=True)
class IntDomain:
    low: int
    high: int

    def size(self) -> int:
        return self.high - self.low + 1


Domain = BoolDomain | EnumDomain | IntDomain


@dataclass(frozen=True)
class Variable:
    name: str
    owner: Owner
    domain: Domain = BoolDomain()
    role: Role = "variable"
    #: for actions, the verb ("open", "grab", "move"); None otherwise
    verb: str | None = None
    #: for actions and openables, the door/container/object/region acted on; for ``put`` and
    #: placements "<object> in <place>"
    target: str | None = None
    origin: SourceSpan | None = None

    @property
    def is_bool(self) -> bool:
        return isinstance(self.domain, BoolDomain)


def in_domain(variable: Variable, value: object) -> bool:
    """Whether ``value`` is one of the variable's values: a region name of its enumeration, an integer in its
    range (a bool is none), or a bool."""
    if isinstance(variable.domain, EnumDomain):
        return isinstance(value, str) and value in variable.domain.values
    if isinstance(variable.domain, IntDomain):
        return isinstance(value, int) and not isinstance(value, bool) and variable.domain.low <= value <= variable.domain.high
    return isinstance(value, bool)


@dataclass(frozen=True)
class Clause:
    """One conjunct of one GR(1) part, with the rule it came from."""

    formula: Expr
    origin: SourceSpan | None = None
    #: the rule as the user wrote it (or a generated description such as "door blocks passage")
    text: str = ""


PARTS = ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness")


@dataclass(frozen=True)
class GR1Spec:
    variables: tuple[Variable, ...]
    env_init: tuple[Clause, ...] = ()
    sys_init: tuple[Clause, ...] = ()
    env_safety: tuple[Clause, ...] = ()
    sys_safety: tuple[Clause, ...] = ()
    env_liveness: tuple[Clause, ...] = ()
    sys_liveness: tuple[Clause, ...] = ()
    name: str = ""
    #: free-form facts the executor needs (e.g. the map file the spec was compiled against)
    metadata: dict = field(default_factory=dict, compare=False)
    #: the same rules with the world's clauses generated from the map alone, when the compiler pruned
    #: them by the user's rules (a region a rule forbids gets no door clauses): cores are searched in
    #: this one, since dropping such a rule must bring those clauses back (docs/diagnosis.md)
    unpruned: "GR1Spec | None" = field(default=None, compare=False, repr=False)

    @property
    def inputs(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.owner == "env")

    @property
    def outputs(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.owner == "sys")

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def part(self, name: str) -> tuple[Clause, ...]:
        return getattr(self, name)

    def with_parts(self, **parts: tuple[Clause, ...]) -> "GR1Spec":
        """A copy with some parts replaced (used by diagnosis to drop rules); its rules are no longer the unpruned ones."""
        return replace(self, unpruned=None, **parts)


def location_variable(spec: GR1Spec) -> Variable | None:
    """The robot's region, when the spec has one (role ``location``)."""
    return next((v for v in spec.variables if v.role == "location"), None)


def action_variables(spec: GR1Spec) -> list[Variable]:
    """The robot's action primitives, in the spec's order (role ``action``)."""
    return [v for v in spec.variables if v.role == "action"]
