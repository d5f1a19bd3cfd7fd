"""The static BDD order of compiled specs: the location on top, each door's state beside its action."""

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


def test_a_slugsin_file_keeps_its_authors_order():
    spec = parse_slugsin("[INPUT]\nb\na\n[OUTPUT]\nc\n[SYS_TRANS]\n| a c\n")
    assert static_order(spec) is None
    game = SymbolicGame(spec)
    assert sorted(game.bdd.vars, key=game.bdd.level_of_var) == ["b", "b'", "a", "a'", "c", "c'"]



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

    def recording(self, j, layers):
        seen.append(self.bdd.configure()["max_vars"])
        return original(self, j, layers)

    monkeypatch.setattr(strategy_module.SymbolicStrategy, "_prioritized", recording)
    solver = Solver(compile_file(str(ROOT / "specs" / "beer.spec")))
    before = solver.game.bdd.configure()["max_vars"]
    result = solver.solve()
    assert seen and set(seen) == {strategy_module.SIFT_VARIABLES}
    assert result.strategy.bdd.configure()["max_vars"] == before
