"""Explicit controllers of a tidy-up task with free sensors: their size with one successor per input valuation (format
version 1) and grouped by input cubes (version 2), and `check controller` on the JSON against the same check on the
`.ctrl` of the same spec, as whole processes.

The task (written to a temporary folder, on maps/house.yaml with specs/house-rules.spec): tidy the living room and
the bedroom when they are messy, visit the kitchen again and again, and N toy sensors. Family ``free``: the
environment only promises each toy sensor goes off now and then (nothing the robot does depends on them: free
inputs). Family ``reacting``: the robot tidies the living room whenever a toy sensor is on (its moves read them).

Version 1 sizes are counted on the strategy's BDDs (the states and moves the old extraction listed); its file is
written and checked only where it has at most ``--max-concrete`` successors, else its bytes are estimated from the
bytes per state and per successor of the largest one written (marked ~).

    python bench/explicit.py [--free N ...] [--family free reacting] [--max-concrete 500000]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from rich.console import Console
from rich.table import Table

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from synth import run_process  # noqa: E402

from semplan.spec import compile_file  # noqa: E402
from semplan.synthesis.explicit import initial_set, reachable_sets  # noqa: E402
from semplan.synthesis.solver import synthesize  # noqa: E402


#: what one more toy sensor adds to a version 1 state: a line of its values, ``   "toy_10": false,``
TOY_LINE = len('   "toy_10": false,\n')


#: the numbers of toy sensors per family unless --free says otherwise (reacting 7 is past the 64 MB cap)
SIZES = {"free": [0, 4, 7, 10], "reacting": [2, 4, 6]}


def tidy_spec(free: int, family: str) -> str:
    """The tidy-up task with ``free`` toy sensors (see the module doc for the two families)."""
    toys = [f"toy_{i}" for i in range(free)]
    lines = [f'map "{REPO / "maps" / "house.yaml"}"', f'include "{REPO / "specs" / "house-rules.spec"}"',
             "sensor mess_in_living_room, mess_in_bedroom", "action tidy living_room, tidy bedroom"]
    if toys:
        lines.append("sensor " + ", ".join(toys))
    lines += ["the robot starts in bedroom", "never tidy living_room unless in living_room",
              "never tidy bedroom unless in bedroom", "when mess_in_living_room, tidy living_room",
              "when mess_in_bedroom, tidy bedroom", "infinitely often in kitchen"]
    if toys and family == "free":
        lines += [f"assume infinitely often not {toy}" for toy in toys]
    elif toys:
        lines.append("when " + " or ".join(toys) + ", tidy living_room")
    return "\n".join(lines) + "\n"


def concrete_counts(strategy) -> tuple[int, int]:
    """States and successors of the machine with one successor per input valuation (what version 1 files listed)."""
    game = strategy.game
    reach = reachable_sets(strategy, initial_set(strategy), max_states=None, max_memory_mb=None)
    width = len(game.inputs) + len(game.outputs)
    states = sum(int(r.count(width)) for r in reach)
    moves = sum(int((reach[j] & strategy.env_allows & relation).count(2 * width))
                for j, goal_moves in enumerate(strategy.moves()) for relation, _ in goal_moves)
    return states, moves


def version_1_text(machine) -> str:
    """The machine in format version 1: every state with all its values and its successor states."""
    concrete = machine.concrete()
    document = machine.to_json()
    document["version"] = 1
    document["initial"] = concrete.initial_ids
    document["states"] = [{"id": s.id, "goal": s.goal, "values": dict(s.values), "successors": concrete.successors[s.id]}
                          for s in concrete.states]
    return json.dumps(document, indent=1, default=str) + "\n"


def megabytes(size: float) -> str:
    return f"{size / 2**20:,.2f} MB"


def run(arguments: list[str], refusal_ok: bool = False) -> tuple[float, float] | None:
    """``semplan ARGUMENTS`` as a whole process (bench/synth.py's spawner: its own peak memory, not a copy of this
    one's): wall seconds and peak resident MB (None: exit 2 past a cap, when ``refusal_ok``)."""
    done = run_process([sys.executable, "-m", "semplan", *arguments], timeout=1800)
    if done["code"] == 2 and refusal_ok and "allowed" in done["stderr"]:
        print(" ".join(done["stderr"].split())[:300], file=sys.stderr)
        return None
    if done["code"] != 0:
        raise SystemExit(f"semplan {' '.join(arguments)} exited {done['code']}: {done['stderr'][-400:]}")
    return done["seconds"], done["peak_mb"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--free", type=int, nargs="+", help="toy sensors (default: 0 4 7 10 free, 2 4 6 reacting)")
    parser.add_argument("--family", nargs="+", default=["free", "reacting"], choices=["free", "reacting"])
    parser.add_argument("--max-concrete", type=int, default=500_000)
    args = parser.parse_args()
    table = Table(title="explicit controllers: version 1 (a successor per input valuation) -> version 2 (cubes)")
    for column in ("family", "free", "states v1", "states v2", "transitions v1", "transitions v2", "JSON v1",
                   "JSON v2", "check v1 s", "check v2 s", "check .ctrl s", "v2 / .ctrl", "v2 peak MB"):
        table.add_column(column, justify="left" if column == "family" else "right")
    per_state = written_free = None
    with tempfile.TemporaryDirectory() as folder:
        for family in args.family:
            for free in args.free or SIZES[family]:
                spec_path = Path(folder) / f"tidy-{family}-{free}.spec"
                spec_path.write_text(tidy_spec(free, family))
                strategy = synthesize(compile_file(str(spec_path)), counterstrategy=False).strategy
                states_v1, moves_v1 = concrete_counts(strategy)
                grouped, symbolic = spec_path.with_suffix(".json"), spec_path.with_suffix(".ctrl")
                run(["synth", str(spec_path), "-o", str(symbolic)])
                if run(["synth", str(spec_path), "-o", str(grouped)], refusal_ok=True) is None:
                    table.add_row(family, str(free), f"{states_v1:,}", "", f"{moves_v1:,}", "", "", "past the cap",
                                  *[""] * 5)
                    continue
                document = json.loads(grouped.read_text())
                transitions = sum(len(s["transitions"]) for s in document["states"])
                check_v1 = "-"
                if moves_v1 <= args.max_concrete:
                    from semplan.synthesis.controller import ExplicitController

                    text = version_1_text(ExplicitController.from_json(document, compile_file(str(spec_path))))
                    old = spec_path.with_suffix(".v1.json")
                    old.write_text(text)
                    bytes_v1 = megabytes(len(text))
                    per_successor = 4 + len(str(states_v1)) + 2  # one id a line, indented, with its comma
                    per_state = (len(text) - moves_v1 * per_successor) / states_v1
                    written_free = free
                    check_v1 = f"{run(['check', 'controller', str(spec_path), str(old)])[0]:.2f}"
                elif per_state is not None:
                    state_bytes = per_state + (free - written_free) * TOY_LINE  # a value line per further toy
                    bytes_v1 = "~" + megabytes(states_v1 * state_bytes + moves_v1 * (4 + len(str(states_v1)) + 2))
                else:
                    bytes_v1 = "-"
                json_seconds, json_peak = run(["check", "controller", str(spec_path), str(grouped)])
                ctrl_seconds, _ = run(["check", "controller", str(spec_path), str(symbolic)])
                table.add_row(family, str(free), f"{states_v1:,}", f"{len(document['states']):,}", f"{moves_v1:,}",
                              f"{transitions:,}", bytes_v1, megabytes(grouped.stat().st_size), check_v1,
                              f"{json_seconds:.2f}", f"{ctrl_seconds:.2f}", f"{json_seconds / ctrl_seconds:.2f}",
                              f"{json_peak:.0f}")
    Console(width=max(Console().width, 190)).print(table)


if __name__ == "__main__":
    main()
