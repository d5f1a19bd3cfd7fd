"""Bit-blasting: finite-domain variables become vectors of boolean bits.

The solver and the slugsin writer only know booleans. A variable with ``n``
values becomes ``max(1, ceil(log2 n))`` bits named as slugs' structuredslugs
compiler names them (least significant bit first): ``x@0.<low>.<high>``,
``x@1``, ``x@2``, ... The bits hold the *code* of the value: ``value - low``
for an integer domain, the declaration index for an enumeration.

Comparisons against constants are rewritten into comparator circuits built bit
by bit (linear in the number of bits), and, when the number of values is not a
power of two, a "domain of x" clause keeps the unused codes out: an assumption
for environment variables, a guarantee for system variables.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from semplan.errors import Diagnostic, SemplanError
from semplan.logic.expr import (
    FALSE,
    TRUE,
    Compare,
    Expr,
    Not,
    Value,
    Var,
    conj,
    disj,
    leaves,
    transform,
)
from semplan.logic.gr1 import PARTS, BoolDomain, Clause, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.logic.slugsin import PrefixClause


@dataclass(frozen=True)
class BitField:
    """The bits that carry one finite-domain variable."""

    variable: Variable
    #: bit variable names, least significant first
    bits: tuple[str, ...]

    @property
    def size(self) -> int:
        return self.variable.domain.size()

    def code(self, value: Value) -> int:
        """The code of a domain value; ValueError when the value is not in the domain."""
        domain = self.variable.domain
        if isinstance(domain, EnumDomain):
            if isinstance(value, str) and value in domain.values:
                return domain.values.index(value)
        elif isinstance(value, int) and not isinstance(value, bool) and domain.low <= value <= domain.high:
            return value - domain.low
        raise ValueError(f"{value!r} is not in the domain of {self.variable.name} ({describe_domain(domain)})")

    def value(self, code: int) -> Value:
        """The domain value a code stands for; ValueError for an unused code."""
        if not 0 <= code < self.size:
            raise ValueError(
                f"bits of {self.variable.name} hold code {code}, outside its domain "
                f"({describe_domain(self.variable.domain)})"
            )
        domain = self.variable.domain
        return domain.values[code] if isinstance(domain, EnumDomain) else domain.low + code


@dataclass(frozen=True)
class Encoding:
    """How the variables of a spec map to the bits of its bit-blasted form."""

    #: the variables of the original spec, in order
    variables: tuple[Variable, ...]
    #: the finite-domain variables, by name (boolean variables stand for themselves)
    fields: Mapping[str, BitField]

    def bits(self, name: str) -> tuple[str, ...]:
        """The bit variables of an original variable (a boolean variable is its own bit)."""
        field = self.fields.get(name)
        return field.bits if field else (name,)

    def decode(self, bit_values: Mapping[str, bool]) -> dict[str, Value]:
        """Original values from bit values.

        Variables none of whose bits are given are left out (so the inputs
        alone can be decoded); a variable with only some of its bits given, or
        with a code outside its domain, is a ValueError.
        """
        values: dict[str, Value] = {}
        for v in self.variables:
            bits = self.bits(v.name)
            present = [b in bit_values for b in bits]
            if not any(present):
                continue
            if not all(present):
                missing = [b for b, p in zip(bits, present) if not p]
                raise ValueError(f"cannot decode {v.name}: bits {', '.join(missing)} are missing")
            field = self.fields.get(v.name)
            if field is None:
                values[v.name] = bool(bit_values[v.name])
            else:
                values[v.name] = field.value(sum(1 << i for i, b in enumerate(bits) if bit_values[b]))
        return values

    def encode(self, values: Mapping[str, Value]) -> dict[str, bool]:
        """Bit values for the given original values (ValueError for a value outside its domain)."""
        bit_values: dict[str, bool] = {}
        for name, value in values.items():
            field = self.fields.get(name)
            if field is None:
                bit_values[name] = bool(value)
                continue
            code = field.code(value)
            bit_values.update((b, bool(code >> i & 1)) for i, b in enumerate(field.bits))
        return bit_values


def describe_domain(domain) -> str:
    if isinstance(domain, EnumDomain):
        return "one of " + ", ".join(domain.values)
    if isinstance(domain, IntDomain):
        return f"{domain.low}..{domain.high}"
    return "true or false"


def bit_names(name: str, domain: EnumDomain | IntDomain) -> tuple[str, ...]:
    """structuredslugs bit names: ``x@0.<low>.<high>`` for the LSB, then ``x@1``, ``x@2``, ..."""
    low, high = (0, domain.size() - 1) if isinstance(domain, EnumDomain) else (domain.low, domain.high)
    width = max(1, (domain.size() - 1).bit_length())
    return (f"{name}@0.{low}.{high}",) + tuple(f"{name}@{i}" for i in range(1, width))


def equal_code(bits: list[Var], code: int) -> Expr:
    """The bits spell ``code``."""
    return conj(b if code >> i & 1 else Not(b) for i, b in enumerate(bits))


def ordered_code(bits: list[Var], code: int, op: str) -> Expr:
    """The unsigned number the bits spell is ``op code`` (``<``, ``<=``, ``>``, ``>=``).

    Built from the least significant bit up: after bit ``i`` the formula
    decides the comparison of the low ``i+1`` bits, so a higher bit that
    differs from the constant overrides the verdict of the lower ones.
    """
    below = op in ("<", "<=")
    verdict = TRUE if op in ("<=", ">=") else FALSE  # what equal numbers give
    for i, b in enumerate(bits):
        constant_bit = bool(code >> i & 1)
        # a bit on the wanted side of the constant's bit wins, equal bits defer to the lower ones
        wins = Not(b) if below else b
        verdict = disj((wins, verdict)) if constant_bit == below else conj((wins, verdict))
    return verdict


def compare_code(bits: list[Var], op: str, code: int) -> Expr:
    if op == "==":
        return equal_code(bits, code)
    if op == "!=":
        return disj(Not(b) if code >> i & 1 else b for i, b in enumerate(bits))
    return ordered_code(bits, code, op)


def bitblast(spec: GR1Spec) -> tuple[GR1Spec, Encoding]:
    """The same spec over boolean bits only, and the encoding that maps values to bits."""
    by_name = {v.name: v for v in spec.variables}
    fields = {
        v.name: BitField(v, bit_names(v.name, v.domain)) for v in spec.variables if not v.is_bool
    }
    new_variables: list[Variable] = []
    for v in spec.variables:
        if v.name in fields:
            new_variables.extend(
                Variable(b, v.owner, BoolDomain(), "variable", origin=v.origin) for b in fields[v.name].bits
            )
        else:
            new_variables.append(v)
    taken = [b for f in fields.values() for b in f.bits if b in by_name]
    if taken:
        clash = by_name[taken[0]]
        raise SemplanError(
            Diagnostic(f"variable {clash.name} has the name of a bit of a finite-domain variable", clash.origin)
        )

    def rewrite(clause: Clause, part: str) -> Clause:
        # reuse one circuit per distinct comparison, so repeated comparisons stay shared
        circuits: dict[tuple, Expr] = {}

        def fail(message: str) -> SemplanError:
            where = f" (in {clause.text})" if clause.text else f" (in {part})"
            return SemplanError(Diagnostic(message + where, clause.origin))

        def leaf(node: Var | Compare) -> Expr:
            if isinstance(node, Var):
                v = by_name.get(node.name)
                if v is None:
                    raise fail(f"unknown variable {node.name}")
                if not v.is_bool:
                    raise fail(f"{node.name} is not boolean; compare it with a value of its domain")
                return node
            key = (node.var, node.op, node.value, node.primed)
            if key in circuits:
                return circuits[key]
            v = by_name.get(node.var)
            if v is None:
                raise fail(f"unknown variable {node.var}")
            if v.is_bool:
                if node.op not in ("==", "!=") or not isinstance(node.value, bool):
                    raise fail(f"{node.var} is boolean: only == true/false and != true/false apply")
                positive = node.value == (node.op == "==")
                circuit = Var(node.var, node.primed) if positive else Not(Var(node.var, node.primed))
            else:
                field = fields[node.var]
                try:
                    code = field.code(node.value)
                except ValueError as exc:
                    raise fail(f"{node.var} {node.op} {node.value}: {exc}") from None
                # enumeration codes are declaration indexes, so order comparisons follow that order
                circuit = compare_code([Var(b, node.primed) for b in field.bits], node.op, code)
            circuits[key] = circuit
            return circuit

        if isinstance(clause, PrefixClause) and all(name in by_name and by_name[name].is_bool for name in clause.names):
            return clause  # a slugsin line over declared booleans: nothing to rewrite or check, no tree to build
        needs_rewrite = False
        for node in leaves(clause.formula):
            if isinstance(node, Compare):
                needs_rewrite = True
                break
            leaf(node)  # checks the boolean leaves
        if not needs_rewrite:
            return clause
        return Clause(transform(clause.formula, leaf), clause.origin, clause.text)

    parts = {part: [rewrite(c, part) for c in spec.part(part)] for part in PARTS}
    for name, field in fields.items():
        v = field.variable
        if field.size == 1 << len(field.bits):
            continue
        now = ordered_code([Var(b) for b in field.bits], field.size - 1, "<=")
        nxt = ordered_code([Var(b, True) for b in field.bits], field.size - 1, "<=")
        text = f"domain of {name}"
        init_part, safety_part = ("env_init", "env_safety") if v.owner == "env" else ("sys_init", "sys_safety")
        parts[init_part].append(Clause(now, v.origin, text))
        parts[safety_part].append(Clause(nxt, v.origin, text))
    blasted = GR1Spec(
        variables=tuple(new_variables),
        name=spec.name,
        metadata=dict(spec.metadata),
        **{part: tuple(clauses) for part, clauses in parts.items()},
    )
    return blasted, Encoding(tuple(spec.variables), fields)
