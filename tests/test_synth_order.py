"""The static BDD order: the location on top, each door's state beside its action; sifting only when the order is slow."""

from pathlib import Path

from semplan.logic.bitblast import bitblast
from semplan.logic.slugsin import parse_slugsin
from semplan.spec.compiler import compile_file
from semplan.synthesis.encoding import SymbolicGame
from semplan.synthesis.order import static_order
from semplan.synthesis.solver import Solver

ROOT = Path(__file__).resolve().parents[1]
#: the doors beer.spec reads (bathroom_door is left out: the robot never goes there)
DOORS = ("bedroom_door", "fridge_door")


def beer_bits():
    return bitblast(compile_file(str(ROOT / "specs" / "beer.spec")))[0]


def test_location_on_top_and_each_door_beside_its_action():
    order = static_order(beer_bits())
    assert order[:3] == ["location@0.0.5", "location@1", "location@2"]
    for door in DOORS:
        assert abs(order.index(f"{door}_open") - order.index(f"open_{door}")) == 1, order


def test_the_game_declares_in_that_order_and_keeps_each_bit_beside_its_next_copy():
    spec = beer_bits()
    game = SymbolicGame(spec)
    levels = {name: game.bdd.level_of_var(name) for name in game.bdd.vars}
    order = static_order(spec)
    assert sorted(order, key=levels.__getitem__) == order
    assert all(levels[n + "'"] == levels[n] + 1 for n in order)


def test_a_slugsin_file_gets_the_structural_order_too():
    spec = parse_slugsin("[INPUT]\nb\na\n[OUTPUT]\nc\n[SYS_TRANS]\n| a c\n| b ! a\n")
    assert static_order(spec) == ["a", "c", "b"]  # a is in both clauses: a hub; c meets it first
    game = SymbolicGame(spec)
    assert sorted(game.bdd.vars, key=game.bdd.level_of_var) == ["a", "a'", "c", "c'", "b", "b'"]


def arbiter_text(n: int) -> str:
    """Requests r_i, grants g_i, one grant at a time: every g_i is in n-1 exclusion clauses, each r_i in one."""
    clauses = [f"| ! g{i} r{i}" for i in range(n)]
    clauses += [f"! & g{i} g{k}" for i in range(n) for k in range(i + 1, n)]
    return ("[INPUT]\n" + "\n".join(f"r{i}" for i in range(n)) + "\n[OUTPUT]\n"
            + "\n".join(f"g{i}" for i in range(n)) + "\n[SYS_TRANS]\n" + "\n".join(clauses) + "\n")


def test_bits_that_many_pairwise_rules_mention_are_not_hubs():
    order = static_order(parse_slugsin(arbiter_text(6)))
    # half the bits are "mentioned most": no bit goes on top, and each request stays beside its grant
    assert all(abs(order.index(f"r{i}") - order.index(f"g{i}")) == 1 for i in range(6)), order


def test_the_state_components_share_goes_above_the_numbered_components():
    # two senders (req_i, ack_i) share a FIFO flag; "spare1" is numbered but of no family
    spec = parse_slugsin("[INPUT]\nreq0\nreq1\nfull\n[OUTPUT]\nack0\nack1\nspare1\n[SYS_TRANS]\n"
                         "| ! req0 ! ack0'\n| ! req1 ! ack1'\n| ! full & ! ack0' ! ack1'\n| spare1 ! spare1'\n")
    assert static_order(spec) == ["full", "spare1", "req0", "ack0", "req1", "ack1"]


def no_work_allowed(monkeypatch) -> None:
    """Every read of the work count finds the trial past its budget: the probe's and the trial's."""
    from semplan.synthesis import encoding

    monkeypatch.setattr(encoding, "READ_INTERVAL_SECONDS", 0.0)
    monkeypatch.setattr(encoding, "PROBE_LOOKUPS", -1)
    monkeypatch.setattr(encoding, "FROZEN_LOOKUPS", -1)


def test_a_kept_frozen_game_never_counts_its_work_again(monkeypatch):
    spec = parse_slugsin(arbiter_text(4))
    game = SymbolicGame(spec)
    assert game.on_trial and not game.reordering
    no_work_allowed(monkeypatch)
    game.end_trial()
    game.check_trial()  # no FrozenStartAbandoned
    assert not game.on_trial and not game.reordering
    never = SymbolicGame(spec, reorder=False)
    never.check_trial()
    assert not never.on_trial and not never.reordering


def test_a_frozen_start_past_its_work_starts_over_as_before(monkeypatch):
    no_work_allowed(monkeypatch)
    solver = Solver(parse_slugsin(arbiter_text(4)))
    assert (solver.start, solver.start_reason) == ("started over", "work budget")
    assert [v for v in sorted(solver.game.bdd.vars, key=solver.game.bdd.level_of_var) if "'" not in v][:2] == ["r0", "r1"]
    assert solver.solve(strategy=False).realizable


def test_an_order_that_suits_the_rules_is_kept_past_the_probe(monkeypatch):
    from semplan.synthesis import encoding

    monkeypatch.setattr(encoding, "READ_INTERVAL_SECONDS", 0.0)
    monkeypatch.setattr(encoding, "PROBE_LOOKUPS", -1)
    solver = Solver(parse_slugsin(arbiter_text(4)))
    result = solver.solve(strategy=False)
    assert result.realizable and result.stats["start"] == "frozen" and result.stats["start_reason"] is None


def test_an_order_that_misfits_the_rules_is_abandoned_at_the_probe(monkeypatch):
    from semplan.synthesis import encoding

    if encoding.BACKEND != "cudd":
        return
    monkeypatch.setattr(encoding, "READ_INTERVAL_SECONDS", 0.0)
    monkeypatch.setattr(encoding, "PROBE_LOOKUPS", -1)
    spec = parse_slugsin(blowup_text(8))  # 2^8 nodes in the structural order, 3 * 8 after sifting
    game = SymbolicGame(spec)
    assert game._better_order() is not None
    assert sorted(game.bdd.vars, key=game.bdd.level_of_var)[:2] == ["x0", "x0'"]  # the probe sifted a copy only
    result = Solver(spec).solve(strategy=False)
    assert result.realizable and result.stats["start"] == "started over"
    assert result.stats["start_reason"] == "order misfits the rules"


def test_the_probe_replays_the_trials_fixpoint_steps_and_compares_their_work():
    from semplan.synthesis import encoding
    from semplan.synthesis.fixpoints import Fixpoints

    if encoding.BACKEND != "cudd":
        return
    game = SymbolicGame(parse_slugsin(arbiter_text(5)))
    Fixpoints(game).z_fixpoint(record=False)
    steps, work = game.fixpoint_steps, game._work() - game._fixpoint_start_work
    assert steps > 2 and work > 0
    probe = game._rebuilt_in_scratch()
    assert game._replay_cheaper(probe, steps, work + 1e9)  # the same steps, in far less than that
    assert probe.fixpoint_steps == steps  # stopped where the trial was, before doing that step
    assert not game._replay_cheaper(game._rebuilt_in_scratch(), steps, 0.0)  # no order does them in no work


def test_rules_that_misfit_start_over_only_where_the_replay_is_cheaper(monkeypatch):
    from semplan.synthesis import encoding

    if encoding.BACKEND != "cudd":
        return
    game = SymbolicGame(parse_slugsin(blowup_text(8)))  # rules 2^8 nodes here, 3 * 8 sifted
    assert game._better_order() is not None  # no fixpoint work yet: the rules alone decide
    game.fixpoint_steps, game._fixpoint_start_work = 7, game._work() - 1000.0  # as if 7 steps had done 1000 lookups
    asked = []
    for verdict in (False, True):
        monkeypatch.setattr(SymbolicGame, "_replay_cheaper",
                            lambda self, probe, steps, work, verdict=verdict: asked.append((steps, work)) or verdict)
        assert (game._better_order() is not None) == verdict
    assert [steps for steps, _ in asked] == [7, 7] and all(work >= 1000.0 for _, work in asked)


def test_the_trials_work_is_the_same_count_on_every_run():
    """The count the trial is judged by is CUDD's own, not the clock: two runs of one spec agree on it."""
    from semplan.synthesis import encoding

    if encoding.BACKEND != "cudd":
        return
    counts = []
    for _ in range(2):
        solver = Solver(parse_slugsin(blowup_text(8)))
        solver.solve(strategy=False)
        counts.append(solver.game._work())
    assert counts[0] == counts[1] > 0


def blowup_text(n: int) -> str:
    """AND_i (x_i -> y_i'), after a rule that names every x first: the structural order puts all x above
    all y, where the BDD has 2^n nodes; with each x beside its y it has 3n."""
    any_x = "| " * (2 * n - 1) + " ".join(f"x{i} ! x{i}" for i in range(n))
    pairs = "& " * (n - 1) + " ".join(f"| ! x{i} y{i}'" for i in range(n))
    return ("[INPUT]\n" + "\n".join(f"x{i}" for i in range(n)) + "\n[OUTPUT]\n"
            + "\n".join(f"y{i}" for i in range(n)) + f"\n[SYS_TRANS]\n{any_x}\n{pairs}\n")


def test_a_frozen_start_that_outgrows_its_memory_starts_over_sifting(monkeypatch):
    from semplan.synthesis import encoding

    if encoding.BACKEND != "cudd":
        return
    monkeypatch.setattr(encoding, "FROZEN_MEMORY_MB", 24)
    spec = parse_slugsin(blowup_text(24))
    assert static_order(spec)[:24] == [f"x{i}" for i in range(24)]
    solver = Solver(spec)
    assert solver.start == "started over"
    assert solver.game.reordering and not solver.game.on_trial
    result = solver.solve(strategy=False)
    assert result.realizable and (result.stats["start"], result.stats["start_reason"]) == ("started over", "memory cap")


def many_bits_text(n: int) -> str:
    """Each output follows its input: in the structural order (each x beside its y) the rules have 3n nodes."""
    pairs = "& " * (n - 1) + " ".join(f"! ^ x{i} y{i}'" for i in range(n))
    return ("[INPUT]\n" + "\n".join(f"x{i}" for i in range(n)) + "\n[OUTPUT]\n"
            + "\n".join(f"y{i}" for i in range(n)) + f"\n[SYS_TRANS]\n{pairs}\n")


def test_a_frozen_start_with_many_bits_is_not_abandoned_for_its_variables_tables():
    """CUDD's tables for 2,400 variables take 5 MB before any node: the cap is beside them (a 300-room building's
    bits once failed the 20 MB cap at its first rules and started over, sifting)."""
    from semplan.synthesis import encoding

    if encoding.BACKEND != "cudd":
        return
    spec = parse_slugsin(many_bits_text(600))
    game = SymbolicGame(spec)  # raised FrozenStartAbandoned("memory cap") when the cap was 20 MB in all
    assert game.on_trial and game._variables_bytes > 4 * 2**20
    result = Solver(spec).solve(strategy=False)
    assert result.realizable and (result.stats["start"], result.stats["start_reason"]) == ("frozen", None)
    assert result.stats["reorderings"] == 0 and result.stats["sys_trans_nodes"] <= 3 * 600 + 2


def test_the_trial_ends_with_the_first_fixpoint(monkeypatch):
    solver = Solver(parse_slugsin(arbiter_text(3)))
    assert solver.start == "frozen" and solver.game.on_trial
    solver.solve(strategy=False)
    assert not solver.game.on_trial and not solver.game.reordering  # realizability: no sifting at all
    no_work_allowed(monkeypatch)
    solver.game.check_trial()  # kept whatever its work
    synthesized = Solver(parse_slugsin(arbiter_text(3))).solve()
    assert synthesized.strategy.game.reordering  # CUDD sifts while the strategy is built, as before


def test_the_verifier_puts_a_controllers_memory_above_the_spec_bits():
    from semplan.synthesis.encoding import _bdd_module
    from semplan.synthesis.symbolic_verifier import memory_bits, memory_on_top

    bdd = _bdd_module.BDD()
    bdd.declare("a", "a'", "b", "b'")
    memory = memory_bits(bdd, 3)
    memory_on_top(bdd, memory)
    assert sorted(bdd.vars, key=bdd.level_of_var) == ["@m0", "@m0'", "@m1", "@m1'", "a", "a'", "b", "b'"]


def test_the_strategy_bounds_sifting_while_it_is_built_and_restores_it_after(monkeypatch):
    from semplan.synthesis import strategy as strategy_module

    seen = []
    original = strategy_module.SymbolicStrategy._prioritized

    def recording(self, j, *parts):
        seen.append(self.bdd.configure()["max_vars"])
        return original(self, j, *parts)

    monkeypatch.setattr(strategy_module.SymbolicStrategy, "_prioritized", recording)
    solver = Solver(compile_file(str(ROOT / "specs" / "beer.spec")))
    before = solver.game.bdd.configure()["max_vars"]
    result = solver.solve()
    assert seen and set(seen) == {strategy_module.SIFT_VARIABLES}
    assert result.strategy.bdd.configure()["max_vars"] == before


def test_a_spec_of_many_bits_gets_a_larger_work_budget():
    """The budget grows with the bits past FROZEN_LOOKUPS_BITS: 1,200 bits get three times FROZEN_LOOKUPS
    (400 rooms behind a tree of doors finish their frozen fixpoint just past 24 million lookups)."""
    from semplan.synthesis import encoding

    assert SymbolicGame(parse_slugsin(many_bits_text(600)))._frozen_lookups() == 3 * encoding.FROZEN_LOOKUPS
    assert SymbolicGame(parse_slugsin(arbiter_text(3)))._frozen_lookups() == encoding.FROZEN_LOOKUPS
