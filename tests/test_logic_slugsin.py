"""slugsin reading and writing: semantics of the operators, diagnostics, round trips, the benchmark files."""

from __future__ import annotations

import csv
import itertools
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semplan.errors import SemplanError, SourceSpan
from semplan.logic.bitblast import bitblast
from semplan.logic.expr import (
    FALSE,
    TRUE,
    And,
    Compare,
    Const,
    Expr,
    Iff,
    Implies,
    Not,
    Or,
    Var,
    Xor,
    children,
    evaluate,
    walk,
)
from semplan.logic.gr1 import PARTS, Clause, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.logic.slugsin import parse_slugsin, read_slugsin, write_slugsin

BENCH = Path(__file__).resolve().parents[1].parent / "shared" / "bench"


# -- helpers: normal forms and DAG-aware equality ------------------------------------------


def normal(e: Expr) -> Expr:
    """A normal form both sides of a round trip share: And/Or flattened, -> and <-> expanded as the writer does."""
    memo: dict[int, Expr] = {}
    for node in _post_order(e):
        args = [memo[id(c)] for c in children(node)]
        if isinstance(node, (Const, Var)):
            out = node
        elif isinstance(node, Not):
            out = Not(args[0])
        elif isinstance(node, Implies):
            out = _flat(Or, [Not(args[0]), args[1]])
        elif isinstance(node, Iff):
            out = Not(Xor(args[0], args[1]))
        elif isinstance(node, Xor):
            out = Xor(args[0], args[1])
        else:
            out = _flat(type(node), args)
        memo[id(node)] = out
    return memo[id(e)]


def _flat(kind, args):
    flat = []
    for a in args:
        flat.extend(a.args if isinstance(a, kind) else (a,))
    if not flat:
        return TRUE if kind is And else FALSE
    return flat[0] if len(flat) == 1 else kind(tuple(flat))


def _post_order(e: Expr):
    done: set[int] = set()
    stack = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in done:
            continue
        if expanded:
            done.add(id(node))
            yield node
        else:
            stack.append((node, True))
            stack.extend((c, False) for c in children(node))


def same(a: Expr, b: Expr) -> bool:
    """Structural equality that visits each pair of shared nodes once (no exponential blow-up)."""
    seen: set[tuple[int, int]] = set()
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if (id(x), id(y)) in seen:
            continue
        seen.add((id(x), id(y)))
        if type(x) is not type(y):
            return False
        if isinstance(x, (Const, Var)):
            if x != y:
                return False
            continue
        cx, cy = children(x), children(y)
        if len(cx) != len(cy):
            return False
        stack.extend(zip(cx, cy))
    return True


def same_spec(a: GR1Spec, b: GR1Spec) -> bool:
    for owner in ("env", "sys"):
        if [v.name for v in a.variables if v.owner == owner] != [v.name for v in b.variables if v.owner == owner]:
            return False
    return all(
        len(a.part(p)) == len(b.part(p)) and all(same(normal(x.formula), normal(y.formula)) for x, y in zip(a.part(p), b.part(p)))
        for p in PARTS
    )


# -- reading --------------------------------------------------------------------------------

SMALL = """\
# a comment
[INPUT]
a
b

[OUTPUT]
c

[ENV_INIT]
| ! a ! b
[SYS_INIT]
c
[ENV_TRANS]
| a' b'
[SYS_TRANS]
  ^ c' a'
[SYS_LIVENESS]
c
& c ! a
"""


def test_reads_sections_variables_and_formulas():
    spec = parse_slugsin(SMALL, "small.slugsin")
    assert spec.name == "small"
    assert [(v.name, v.owner, v.is_bool) for v in spec.variables] == [("a", "env", True), ("b", "env", True), ("c", "sys", True)]
    assert spec.env_init[0].formula == Or((Not(Var("a")), Not(Var("b"))))
    assert spec.env_safety[0].formula == Or((Var("a", True), Var("b", True)))
    assert spec.sys_safety[0].formula == Xor(Var("c", True), Var("a", True))
    assert spec.sys_safety[0].origin == SourceSpan("small.slugsin", 16, 3, 16, 10)
    assert spec.sys_safety[0].text == "^ c' a'"
    assert len(spec.sys_liveness) == 2 and spec.env_liveness == ()


def test_memory_buffer_follows_the_slugs_documentation_example():
    # slugs' documentation gives this line for "x + 1 <= 2" over a two-bit x (0..3)
    text = (
        "[INPUT]\nx@0.0.3\nx@1\n[ENV_INIT]\n"
        "$ 5 ^ 1 x@0.0.3 & 1 x@0.0.3 ^ x@1 ? 1 & x@1 ? 1 & ! ? 3 | & ! ? 2 1 & | 1 ! ? 2 | & ! ? 0 0 & | 0 ! ? 0 1\n"
    )
    formula = parse_slugsin(text, "doc.slugsin").env_init[0].formula
    for x in range(4):
        assert evaluate(formula, {"x@0.0.3": bool(x & 1), "x@1": bool(x & 2)}) == (x + 1 <= 2)


def test_recalled_elements_are_shared_nodes():
    text = "[INPUT]\na\nb\n[ENV_INIT]\n$ 2 & a b | ? 0 ! ? 0\n"
    formula = parse_slugsin(text, "m.slugsin").env_init[0].formula
    assert isinstance(formula, Or) and formula.args[0] is formula.args[1].arg


def test_nested_buffers_recall_their_own_elements():
    text = "[INPUT]\na\nb\n[ENV_INIT]\n$ 2 a $ 2 ! b & ? 0 ? 0\n"
    formula = parse_slugsin(text, "m.slugsin").env_init[0].formula
    # inner "? 0" is "! b" (the inner buffer), not "a"
    for a, b in itertools.product([False, True], repeat=2):
        assert evaluate(formula, {"a": a, "b": b}) is (not b)


def test_lines_thousands_of_tokens_deep_parse_without_recursion():
    n = 6000
    text = "[INPUT]\na\n[OUTPUT]\nc\n[SYS_TRANS]\n" + "& " * n + " ".join(["a", "c'"] * (n // 2)) + " a\n"
    spec = parse_slugsin(text, "deep.slugsin")
    formula = spec.sys_safety[0].formula
    assert sum(1 for _ in walk(formula)) == n + 2
    back = parse_slugsin(write_slugsin(spec), "back.slugsin")
    assert same(back.sys_safety[0].formula, formula)


@pytest.mark.parametrize(
    "text, message, line, col",
    [
        ("[INPUT]\na\n[OUTPUT_F]\nb\n", "section [OUTPUT_F]: slugs-only extension not supported", 3, 1),
        ("[INPUT]\na\n[ENV_TRANS_HARD]\n", "section [ENV_TRANS_HARD]: slugs-only extension not supported", 3, 1),
        ("a\n[INPUT]\n", "line outside any section", 1, 1),
        ("[INPUT]\na\n[ENV_INIT]\n& a z\n", "undeclared variable z", 4, 5),
        ("[INPUT]\na\n[ENV_INIT]\n& a\n", "formula ends early: '&' at column 1 has 1 of its 2 operands", 4, 4),
        ("[INPUT]\na\n[ENV_INIT]\n! a a\n", "stray text after a complete formula: 'a'", 4, 5),
        ("[INPUT]\na\n[ENV_INIT]\n$ 2 a ? 1\n", "'? 1' recalls buffer element 1, but only elements 0..0 are complete", 4, 7),
        ("[INPUT]\na\n[ENV_INIT]\n& a ? 0\n", "no '$' buffer is open", 4, 5),
        ("[INPUT]\na\n[ENV_INIT]\n$ x a\n", "'$' must be followed by the number of buffer elements", 4, 1),
        ("[INPUT]\na\n[ENV_INIT]\n$ 0 a\n", "at least one element", 4, 3),
        ("[INPUT]\na\n[OUTPUT]\nc\n[ENV_TRANS]\n| a c'\n", "[ENV_TRANS] may not mention the next value of output c", 6, 5),
        ("[INPUT]\na\n[OUTPUT]\nc\n[ENV_INIT]\nc\n", "[ENV_INIT] may not mention the current value of output c", 6, 1),
        ("[INPUT]\na\n[SYS_INIT]\na'\n", "[SYS_INIT] may not mention the next value of input a", 4, 1),
        ("[INPUT]\na\na\n", "variable a is declared twice (first at line 2)", 3, 1),
        ("[INPUT]\n&\n", "'&' is not a usable slugsin variable name", 2, 1),
        ("[ENV_INIT]\na\n[INPUT]\na\n", "variable a is used before its declaration (line 4)", 2, 1),
        ("[INPUT]\na\n[ENV_INIT]\n! a # note\n", "stray text", 4, 5),
    ],
)
def test_bad_input_gives_a_positioned_diagnostic(text, message, line, col):
    with pytest.raises(SemplanError) as info:
        parse_slugsin(text, "bad.slugsin")
    diag = info.value.diagnostics[0]
    assert message in diag.message
    assert (diag.span.file, diag.span.line, diag.span.col) == ("bad.slugsin", line, col)
    rendered = diag.render()
    assert rendered.startswith(f"bad.slugsin:{line}:{col}: error: ") and "^" in rendered


def test_read_missing_file_is_a_clean_error(tmp_path):
    with pytest.raises(SemplanError, match="cannot read"):
        read_slugsin(str(tmp_path / "absent.slugsin"))


# -- writing --------------------------------------------------------------------------------


def test_writer_bit_blasts_and_comments_origins():
    spec = GR1Spec(
        variables=(Variable("n", "env", IntDomain(0, 2)), Variable("loc", "sys", EnumDomain(("hall", "bed")))),
        env_safety=(Clause(Compare("n", "<=", 1, True), SourceSpan("r.spec", 4, 2), "n stays small"),),
        sys_liveness=(Clause(Compare("loc", "==", "bed"), SourceSpan("r.spec", 7, 1), "visit bed"),),
        name="rooms",
    )
    text = write_slugsin(spec)
    assert "[INPUT]\nn@0.0.2\nn@1\n" in text and "[OUTPUT]\nloc@0.0.1\n" in text
    assert "# r.spec:4:2: n stays small\n" in text and "# domain of n" in text
    back = parse_slugsin(text, "rooms.slugsin")
    assert same_spec(back, bitblast(spec)[0])


def test_writer_refuses_what_slugs_would_reject():
    spec = GR1Spec(
        variables=(Variable("a", "env"), Variable("c", "sys")),
        env_init=(Clause(Var("c"), SourceSpan("r.spec", 2, 1), "c at start"),),
    )
    with pytest.raises(SemplanError) as info:
        write_slugsin(spec)
    assert "env_init may not mention the current value of output c" in info.value.diagnostics[0].message
    assert info.value.diagnostics[0].span == SourceSpan("r.spec", 2, 1)


def test_shared_nodes_go_into_one_buffer():
    # a ladder of n shared levels would be 2**n tokens written out as a tree
    node: Expr = Var("a")
    for i in range(40):
        node = Xor(node, Not(node)) if i % 2 else And((node, Var("b")))
    spec = GR1Spec(variables=(Variable("a", "env"), Variable("b", "env")), env_init=(Clause(node),))
    line = write_slugsin(spec).split("[ENV_INIT]\n")[1].splitlines()[0]
    assert line.startswith("$ ") and len(line.split()) < 400
    back = parse_slugsin(write_slugsin(spec), "ladder.slugsin").env_init[0].formula
    assert same(normal(back), normal(node))


# -- property tests -------------------------------------------------------------------------

NAMES = ["a", "b", "c", "d"]
OWNERS = {"a": "env", "b": "env", "c": "sys", "d": "sys"}


def leaf_strategy(allowed):
    return st.one_of(st.sampled_from([TRUE, FALSE]), st.sampled_from([Var(n, p) for n, p in allowed]))


def formulas(allowed):
    return st.recursive(
        leaf_strategy(allowed),
        lambda sub: st.one_of(
            sub.map(Not),
            st.lists(sub, min_size=0, max_size=4).map(lambda xs: And(tuple(xs))),
            st.lists(sub, min_size=0, max_size=4).map(lambda xs: Or(tuple(xs))),
            st.tuples(sub, sub).map(lambda t: Implies(*t)),
            st.tuples(sub, sub).map(lambda t: Iff(*t)),
            st.tuples(sub, sub).map(lambda t: Xor(*t)),
        ),
        max_leaves=12,
    )


def visible(part):
    from semplan.logic.slugsin import VISIBLE

    return [(n, p) for n in NAMES for p in (False, True) if (OWNERS[n], p) in VISIBLE[part]]


specs = st.fixed_dictionaries(
    {part: st.lists(formulas(visible(part)), max_size=3) for part in PARTS}
).map(
    lambda parts: GR1Spec(
        variables=tuple(Variable(n, OWNERS[n]) for n in NAMES),
        name="random",
        **{p: tuple(Clause(f, SourceSpan("r.spec", i + 1, 1), f"rule {i}") for i, f in enumerate(fs)) for p, fs in parts.items()},
    )
)


@settings(max_examples=80, deadline=None)
@given(formulas(visible("sys_safety")))
def test_formula_round_trip(formula):
    spec = GR1Spec(variables=tuple(Variable(n, OWNERS[n]) for n in NAMES), sys_safety=(Clause(formula),))
    back = parse_slugsin(write_slugsin(spec), "rt.slugsin").sys_safety[0].formula
    assert same(normal(back), normal(formula))
    for values in itertools.product([False, True], repeat=2 * len(NAMES)):
        now, nxt = dict(zip(NAMES, values[:4])), dict(zip(NAMES, values[4:]))
        assert evaluate(back, now, nxt) == evaluate(formula, now, nxt)


@settings(max_examples=60, deadline=None)
@given(specs)
def test_spec_round_trip(spec):
    assert same_spec(parse_slugsin(write_slugsin(spec), "rt.slugsin"), spec)


# -- the benchmark files --------------------------------------------------------------------


def bench_verdicts() -> dict[Path, str]:
    """Verdict of plain slugs (no extension flags) per benchmark file."""
    verdicts = {}
    for folder in ("slugs-examples", "slugs-generated"):
        with open(BENCH / folder / "VERDICTS.tsv", encoding="utf-8") as fh:
            for row in csv.DictReader(fh, delimiter="\t"):
                if not row.get("slugs_flags"):  # rows with flags are about slugs extensions
                    verdicts[BENCH / folder / row["path"]] = row["verdict"]
    return verdicts


needs_bench = pytest.mark.skipif(not BENCH.is_dir(), reason="benchmark data ../shared/bench is not checked out beside the repository")


@needs_bench
def test_every_bench_slugsin_file_parses_or_is_a_clean_error():
    verdicts = bench_verdicts()
    files = sorted(BENCH.rglob("*.slugsin"))
    assert files
    for path in files:
        if verdicts.get(path) == "error":
            with pytest.raises(SemplanError) as info:
                read_slugsin(str(path))
            assert "slugs-only extension not supported" in info.value.diagnostics[0].message
            assert info.value.diagnostics[0].span.file == str(path)
            continue
        spec = read_slugsin(str(path))
        assert spec.variables, path
        back = parse_slugsin(write_slugsin(spec), "back.slugsin")
        assert same_spec(back, spec), path
    assert {v for p, v in verdicts.items() if p.suffix == ".slugsin"} >= {"error", "realizable", "unrealizable"}
