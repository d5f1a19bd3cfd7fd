"""The one-pass slugsin reader: lines without buffers go from text to BDDs with no formula tree, as the old path did.

The old path is the token-by-token reader (``_Reader.formula``) for every
line, its trees bit-blasted, ordered by walking them and translated by
``to_bdd``; it is still the path of lines with ``$`` buffers and of lines
with errors. Each test compares the two on the same text.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
from test_logic_slugsin import same

from semplan.errors import SemplanError
from semplan.logic.bitblast import bitblast
from semplan.logic.expr import FALSE, TRUE, And, Expr, Not, Or, Var, Xor
from semplan.logic.gr1 import PARTS, Clause, GR1Spec
from semplan.logic.slugsin import PrefixClause, _Reader, parse_slugsin, prefix_formula, read_slugsin, write_slugsin
from semplan.synthesis.encoding import BACKEND, SymbolicGame
from semplan.synthesis.order import static_order
from semplan.synthesis.solver import Solver

BENCH = Path(__file__).resolve().parents[1].parent / "shared" / "bench"
CONVERTED = BENCH / "slugs-examples" / "converted"

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from families import families, write_instance  # noqa: E402


class _TreeReader(_Reader):
    """The reader before the one pass: every line parsed token by token into a tree."""

    def checked_names(self, number, part, plain_tokens):
        return None


def old_path(text: str, filename: str) -> GR1Spec:
    return _TreeReader(text, filename).spec()


def bench_files() -> list:
    files = sorted(BENCH.glob("**/*.slugsin")) if BENCH.is_dir() else []
    if not files:
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"benchmark data {BENCH} is absent"))]
    return [pytest.param(path, id=str(path.relative_to(BENCH))) for path in files]


def family_files(tmp_path: Path) -> list[Path]:
    """The quick sizes of every family of bench/families, written as slugsin (the project's own small examples)."""
    return [write_instance(family.generate(n), tmp_path) for family in families().values() for n in family.quick_sizes]


def clause_bdds(spec: GR1Spec, bdd) -> dict[str, list]:
    """The clauses' BDDs, sifted as they are built (in the declared order Cinderella's take gigabytes)."""
    return SymbolicGame(spec, reorder=True, bdd=bdd).clause_bdds


def assert_same_as_old_path(text: str, filename: str) -> GR1Spec:
    new, old = parse_slugsin(text, filename), old_path(text, filename)
    assert new.variables == old.variables
    assert static_order(new) == static_order(old)
    for part in PARTS:
        assert [(c.origin, c.text) for c in new.part(part)] == [(c.origin, c.text) for c in old.part(part)]
        assert all(same(a.formula, b.formula) for a, b in zip(new.part(part), old.part(part), strict=True))
    if BACKEND == "cudd":  # one manager for both, so equal functions are the same node
        from dd import cudd

        bdd = cudd.BDD()
        assert clause_bdds(new, bdd) == clause_bdds(old, bdd)
    return new


@pytest.mark.parametrize("path", bench_files())
def test_bench_files_give_the_old_paths_clauses_order_and_bdds(path):
    text = path.read_text(encoding="utf-8")
    expected = diagnostics(old_path, text)
    if expected:  # slugs-only sections: the same errors
        assert diagnostics(parse_slugsin, text) == expected
    else:
        assert_same_as_old_path(text, str(path))


@pytest.mark.skipif(not CONVERTED.is_dir(), reason=f"benchmark data {CONVERTED} is absent")
@pytest.mark.parametrize("name", sorted(p.name for p in CONVERTED.glob("*.slugsin")) if CONVERTED.is_dir() else [])
def test_converted_examples_keep_their_verdicts(name):
    path = CONVERTED / name
    new, old = read_slugsin(str(path)), old_path(path.read_text(encoding="utf-8"), str(path))
    for semantics in ("default", "robotics"):
        assert Solver(new, semantics).solve(strategy=False).realizable == \
            Solver(old, semantics).solve(strategy=False).realizable


def test_family_files_give_the_old_paths_clauses_and_verdicts(tmp_path):
    for path in family_files(tmp_path):
        new = assert_same_as_old_path(path.read_text(encoding="utf-8"), str(path))
        old = old_path(path.read_text(encoding="utf-8"), str(path))
        assert Solver(new).solve(strategy=False).realizable == Solver(old).solve(strategy=False).realizable


def test_solving_a_flat_file_builds_no_formula_tree(tmp_path):
    path = write_instance(families()["pursuit"].generate(4), tmp_path)
    spec = read_slugsin(str(path))
    clauses = [c for part in PARTS for c in spec.part(part)]
    assert clauses and all(isinstance(c, PrefixClause) for c in clauses)
    blasted, _ = bitblast(spec)
    assert all(a is b for part in PARTS for a, b in zip(blasted.part(part), spec.part(part)))
    assert Solver(spec).solve(strategy=False).realizable
    assert not any("_formula" in vars(c) for c in clauses), "the solve built a formula tree"


def random_formula(rng: random.Random, depth: int) -> Expr:
    """Formulas with runs of one operator, negated runs, constants and repeated or clashing literals."""
    if depth == 0 or rng.random() < 0.2:
        roll = rng.random()
        if roll < 0.08:
            return rng.choice((TRUE, FALSE))
        return Var(rng.choice("abc"), rng.random() < 0.4)
    kind = rng.choice((And, Or, Xor, Not, And, Or))
    if kind is Not:
        return Not(random_formula(rng, depth - 1))
    if kind is Xor:
        return Xor(random_formula(rng, depth - 1), random_formula(rng, depth - 1))
    return kind(tuple(random_formula(rng, depth - 1) for _ in range(rng.randint(2, 6))))


@pytest.mark.skipif(BACKEND != "cudd", reason="compares nodes of one CUDD manager")
def test_random_lines_build_the_same_bdd_as_their_trees():
    from dd import cudd

    rng = random.Random(23)
    header = "[INPUT]\na\nb\n[OUTPUT]\nc\n[SYS_TRANS]\n"
    for _ in range(300):
        formula = random_formula(rng, 4)
        line = prefix_formula(formula)
        assert "$" not in line  # fresh nodes: nothing shared, nothing buffered
        spec = parse_slugsin(header + line + "\n", "random.slugsin")
        (clause,) = spec.sys_safety
        assert isinstance(clause, PrefixClause)
        bdd = cudd.BDD()
        game = SymbolicGame(spec, reorder=False, bdd=bdd)
        tree = SymbolicGame(spec.with_parts(sys_safety=(Clause(formula),)), reorder=False, bdd=bdd)
        assert game.clause_bdds["sys_safety"] == tree.clause_bdds["sys_safety"], line


def diagnostics(read, text: str) -> list[tuple]:
    try:
        read(text, "bad.slugsin")
    except SemplanError as error:
        return [(d.message, d.span, d.hint) for d in error.diagnostics]
    return []


def test_broken_lines_report_what_the_token_reader_reports():
    """Every line the one pass turns down is read token by token: the same error at the same column."""
    rng = random.Random(5)
    header = "[INPUT]\na\n[OUTPUT]\nc\n"
    sections = ["[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]", "[SYS_TRANS]", "[SYS_LIVENESS]"]
    words = ["a", "c", "a'", "c'", "!", "&", "|", "^", "0", "1", "d", "#x", "a''", "2"]
    seen_errors = 0
    for _ in range(400):
        tokens = prefix_formula(random_formula(rng, 3)).split()
        for _ in range(rng.randint(0, 2)):  # drop, insert or replace a token
            where = rng.randrange(len(tokens) + 1)
            roll = rng.random()
            if roll < 0.3 and where < len(tokens):
                del tokens[where]
            elif roll < 0.7:
                tokens.insert(where, rng.choice(words))
            elif where < len(tokens):
                tokens[where] = rng.choice(words)
        text = f"{header}{rng.choice(sections)}\n  {' '.join(tokens) or '1'}  \n"
        expected = diagnostics(old_path, text)
        assert diagnostics(parse_slugsin, text) == expected, text
        seen_errors += bool(expected)
    assert seen_errors > 100  # the mutations do break lines


def test_a_line_above_a_declaration_is_still_an_error_there():
    text = "[ENV_INIT]\n& a a\n[INPUT]\na\n"
    assert diagnostics(parse_slugsin, text) == diagnostics(old_path, text) != []


def test_the_tree_of_a_flat_line_is_built_when_asked():
    spec = parse_slugsin("[INPUT]\na\n[OUTPUT]\nc\n[SYS_TRANS]\n| & a ! c' ^ 1 c\n", "t.slugsin")
    (clause,) = spec.sys_safety
    assert clause.names == ("a", "c")
    assert same(clause.formula, Or((And((Var("a"), Not(Var("c", True)))), Xor(TRUE, Var("c")))))


def test_written_flat_specs_round_trip(tmp_path):
    spec = families()["pursuit"].generate(3).spec
    again = parse_slugsin(write_slugsin(spec), "pursuit.slugsin")
    assert all(isinstance(c, PrefixClause) for part in PARTS for c in again.part(part))
    assert Solver(again).solve(strategy=False).realizable == Solver(spec).solve(strategy=False).realizable
