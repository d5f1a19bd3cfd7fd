"""How far the robot drives to serve its goals, against the least over every order of service.

Each task (a spec on a map: shipped ones, and patrols of generated buildings
and of rooms drawn at random with a seed) is synthesized once and run in the
simulated house with nothing interfering (no scenario), under each way of
choosing the next goal (`--goal-order` of `semplan simulate`):

* ``counter``: the GR(1) goal counter alone, goals in listing order, round-robin;
* ``listed``: the goal scheduler, pending goals in listing order;
* ``shortest``: the goal scheduler, pending goals in the order of least travel.

A *cycle* ends at the step that has met every goal once since the last cycle
ended; its metres are the length of the robot's path in those steps. The
optimum is found by exhaustive search: the same run with the order of service
fixed, for every permutation of the goals (cycle 1 from the start; cycle 2
after the shortest run's own cycle 1), with semplan's own roadmap and move
model. Ratios are metres over the optimum's.

    python bench/optimality.py              # every task
    python bench/optimality.py --quick      # the shipped house and flat only
"""

from __future__ import annotations

import argparse
import itertools
import math
import random
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))

from house_family import door_names, floorplan_yaml, grid  # noqa: E402

from semplan.execution import simulate  # noqa: E402
from semplan.motion.roadmap import Roadmap  # noqa: E402
from semplan.runtime.loop import scheduled  # noqa: E402
from semplan.spec import compile_file  # noqa: E402
from semplan.synthesis.scheduler import GoalScheduler  # noqa: E402
from semplan.synthesis.solver import synthesize  # noqa: E402
from semplan.world.loader import load_floorplan  # noqa: E402

#: permutations are searched exhaustively up to this many goals
MAX_GOALS = 6
STEPS = 120


def metres(steps) -> float:
    return sum(math.dist(a, b) for s in steps for a, b in zip(s.path, s.path[1:]))


def cycle_metres(trace, scheduler: GoalScheduler, cycle: int) -> float | None:
    """Metres driven in cycle ``cycle`` (1-based) of a run, or None when the run did not finish it."""
    ends = scheduler.round_ends
    if len(ends) < cycle:
        return None
    start = 0 if cycle == 1 else ends[cycle - 2]
    return metres(trace.steps[start:ends[cycle - 1]])


class Task:
    def __init__(self, name: str, spec_path: Path):
        self.name = name
        self.spec = compile_file(str(spec_path))
        result = synthesize(self.spec, counterstrategy=False)
        if not result.realizable:
            raise SystemExit(f"{spec_path}: not realizable")
        self.strategy = result.strategy
        self.floorplan = load_floorplan(self.spec.metadata["map"])
        self.roadmap = Roadmap.build(self.floorplan, samples=1500, k=12, seed=0)

    def run(self, strategy, steps: int = STEPS):
        self.strategy.forget_states()
        return simulate(strategy, self.floorplan, self.roadmap, max_steps=steps, goal_order="counter")

    def with_order(self, goal_order: str):
        if goal_order == "counter":
            return CountingCounter(self.strategy)
        return scheduled(self.strategy, goal_order, self.floorplan, self.roadmap)

    def fixed(self, order: list[int]) -> GoalScheduler:
        return GoalScheduler(self.strategy, None, order=order)


class CountingCounter(GoalScheduler):
    """The goal counter alone (the strategy's own successor), with the scheduler's bookkeeping of cycles."""

    def successor(self, state, inputs):
        following = self.strategy.successor(state, inputs)
        if following is not None:
            self._after(self.strategy.goals_met(state, following))
        return following

    def initial(self, inputs):
        return self.strategy.initial(inputs)


def measure(task: Task) -> dict:
    count = len(task.strategy.goals)
    row = {"task": task.name, "goals": count}
    for goal_order in ("counter", "listed", "shortest"):
        strategy = task.with_order(goal_order)
        trace = task.run(strategy)
        row[goal_order] = (cycle_metres(trace, strategy, 1), cycle_metres(trace, strategy, 2))
        if goal_order == "shortest":
            first_cycle = strategy.served[:count]
            # an order of service whose cycles take this many steps is far from the least
            steps = min(STEPS, 3 * strategy.round_ends[1]) if len(strategy.round_ends) > 1 else STEPS
    if count > MAX_GOALS:
        row["optimum"] = (None, None)
        return row
    best1 = best2 = math.inf
    for order in itertools.permutations(range(count)):
        fixed = task.fixed(list(order))
        one = cycle_metres(task.run(fixed, steps), fixed, 1)
        if one is not None:
            best1 = min(best1, one)
        fixed = task.fixed(first_cycle + list(order))
        two = cycle_metres(task.run(fixed, steps), fixed, 2)
        if two is not None:
            best2 = min(best2, two)
    row["optimum"] = (best1, best2)
    return row


def building_tasks(folder: Path, seed: int) -> list[tuple[str, Path]]:
    """Patrols of rooms drawn at random (seeded) in generated grid buildings with a door in every room's wall."""
    rng = random.Random(seed)
    tasks = []
    for rows, cols, visits in ((3, 3, 4), (3, 4, 5), (4, 4, 5), (2, 6, 6)):
        b = grid(rows, cols)
        (folder / f"{b.name}.yaml").write_text(floorplan_yaml(b), encoding="utf-8")
        rooms = rng.sample([b.room(i) for i in range(1, b.rooms)], visits)
        lines = [f'map "{b.name}.yaml"', "action " + ", ".join(f"open {d}" for d, _, _ in door_names(b))]
        for d, a, c in door_names(b):
            lines += [f"after the robot opens {d}, {d} is open", f"never open {d} unless in any of ({a}, {c})"]
        lines.append("patrol " + ", ".join(rooms))
        spec = folder / f"{b.name}-patrol.spec"
        spec.write_text("\n".join(lines) + "\n", encoding="utf-8")
        tasks.append((f"{b.name} patrol {len(rooms)} (seed {seed})", spec))
    return tasks


def shipped_tasks(folder: Path, seed: int, quick: bool) -> list[tuple[str, Path]]:
    rng = random.Random(seed)
    tasks = [("house patrol (specs/patrol.spec)", REPO / "specs" / "patrol.spec"),
             ("house patrol, placed away from the map's start (specs/patrol-busy.spec)",
              REPO / "specs" / "patrol-busy.spec")]
    flat = folder / "flat-patrol.spec"
    flat.write_text(f'map "{REPO / "maps" / "flat.yaml"}"\npatrol living_room, fridge_area, corridor, hallway\n',
                    encoding="utf-8")
    tasks.append(("flat patrol", flat))
    if quick:
        return tasks
    tasks.append(("office delivery (specs/office-delivery.spec)", REPO / "specs" / "office-delivery.spec"))
    offices = rng.sample([f"office_{i}" for i in range(1, 12)] + ["kitchen"], 6)
    office = folder / "office-round.spec"
    office.write_text(
        f'map "{REPO / "maps" / "office.yaml"}"\naction open each door\n'
        "after the robot opens each door, it is open\nnever open each door unless next to it\n"
        "always avoid server_room\n"
        f"visit each of {', '.join(offices)}\n", encoding="utf-8")
    tasks.append((f"office round of 6 (seed {seed})", office))
    return tasks


def ratio(value, best) -> str:
    if value is None or best is None or not math.isfinite(best):
        return "-"
    return f"{value / best:.2f}" if best > 0 else "1.00"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the shipped house and flat")
    parser.add_argument("--seed", type=int, default=1, help="seed of the rooms drawn for the generated tasks")
    args = parser.parse_args()
    console = Console()
    table = Table(title="metres driven per cycle, over the least over every order of service (1.00 = optimal)")
    for column in ("task", "goals", "optimum m\ncycle 1 / 2", "counter\n1 / 2", "listed\n1 / 2", "shortest\n1 / 2"):
        table.add_column(column, justify="right" if column != "task" else "left")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        tasks = shipped_tasks(folder, args.seed, args.quick)
        if not args.quick:
            tasks += building_tasks(folder, args.seed)
        for name, spec in tasks:
            started = time.process_time()
            with console.status(f"{name} ..."):
                row = measure(Task(name, spec))
            console.print(f"{name}: {time.process_time() - started:.0f} s of CPU")
            best = row["optimum"]
            cells = [name, str(row["goals"]),
                     " / ".join("-" if b is None or not math.isfinite(b) else f"{b:.1f}" for b in best)]
            for goal_order in ("counter", "listed", "shortest"):
                got = row[goal_order]
                cells.append(f"{ratio(got[0], best[0])} / {ratio(got[1], best[1])}")
            table.add_row(*cells)
            console.print(table) if name == tasks[-1][0] else None
    console.print("cycle 2 optimum: after the shortest run's own cycle 1; '-': no exhaustive search (more than "
                  f"{MAX_GOALS} goals) or the run did not finish the cycle in {STEPS} steps")


if __name__ == "__main__":
    main()
