"""The trace as a terminal table (rich): one row per controller step."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

from rich.console import Console, ConsoleOptions, RenderResult
from rich.markup import escape
from rich.padding import Padding
from rich.text import Text

from semplan.errors import printable
from semplan.logic.expr import Value


def format_sensors(sensors: dict[str, Value]) -> str:
    """True booleans by name, false ones left out, other values as name=value."""
    shown = [name if value is True else f"{name}={value}" for name, value in sensors.items() if value is not False]
    return ", ".join(shown) or "-"


def sensor_changes(previous: dict[str, Value] | None, sensors: dict[str, Value]) -> str:
    """What the sensors say that they did not say the step before: ``+has_beer, -bedroom_door_open``.

    The first step shows the whole reading. Listing every true sensor on every
    row buried the one that changed (and wrapped the table on a normal terminal).
    """
    if previous is None:
        return format_sensors(sensors)
    changed = []
    for name, value in sensors.items():
        if previous.get(name) == value:
            continue
        changed.append(f"+{name}" if value is True else f"-{name}" if value is False else f"{name}={value}")
    return ", ".join(changed) or "(same)"


def where(step) -> str:
    """The controller's location, and where the robot really is when that differs, with regions passed on the way."""
    text = str(step.location)
    if step.actual_region != step.location:
        text += f" (in {step.actual_region})"
    if len(step.regions_crossed) > 1:
        text += f" via {', '.join(step.regions_crossed[:-1])}"
    return text


def run_title(trace) -> str:
    """The spec and the scenario of a run."""
    return f"{trace.spec_name} \u2014 {scenario_words(trace)}"


def scenario_words(trace) -> str:
    """The scenario of a run by name; a run without one says so rather than naming one "none"."""
    return "no scenario" if trace.scenario in ("", "none") else trace.scenario


def not_tried(step) -> list[str]:
    """The actions the controller chose that the robot never began: a failed move ends the step before them."""
    begun = {f"{o.verb} {o.target}" if o.target else o.verb for o in step.outcomes}
    return [action for action in step.actions if action not in begun]


def late_reports(step) -> list[str]:
    """The inputs the step's sensors reported late, in words, with the world's value."""
    return [f"late report: {name} ({str(value).lower()} in the world)" for name, value in getattr(step, "late", {}).items()]


#: a paragraph of a cell, and its rich style
Paragraph = tuple[str, str | None]
#: the spaces between two columns
GAP = 2
#: the "what happened" column stays beside the others only when it gets at least this many characters
WORDS_BESIDE = 30


@dataclass
class Column:
    head: str
    style: str | None
    #: one list of paragraphs per step
    cells: list[list[Paragraph]]
    right: bool = False

    def longest_word(self) -> int:
        return max((len(word) for text in [self.head] + [t for cell in self.cells for t, _ in cell]
                    for word in text.split()), default=1)

    def longest_line(self) -> int:
        return max([len(self.head)] + [len(t) for cell in self.cells for t, _ in cell])


def wrapped(text: str, width: int) -> list[str]:
    """``text`` in lines of at most ``width`` broken only at spaces: a word wider than that stands alone, whole."""
    return textwrap.wrap(text, width, break_long_words=False, break_on_hyphens=False) or [""]


class TraceTable:
    """One row per step, laid out for the width it is printed at; no name is ever broken across lines.

    Columns get their natural widths, and the widest give way first, never below their longest word. When the
    console is too narrow for "what happened" beside the others (at least ``WORDS_BESIDE`` wide), it goes on lines
    of its own under each step; on a narrower one still, the sensors too.
    """

    def __init__(self, trace) -> None:
        self.title = printable(f"{run_title(trace)} (seed {trace.seed}, sync {trace.sync})")
        violation = trace.outcome.violation if getattr(trace, "outcome", None) is not None else None
        steps, happened, previous = [], [], None
        for step in trace.steps:
            words = step.words + "".join(f"; not tried: {a}" for a in not_tried(step))
            said = [(words, "green")] + [(f"! {e}", "yellow") for e in step.events]
            said += [(f"~ {report}", "yellow") for report in late_reports(step)]
            if violation is not None and violation.step == step.index:
                said.append((f"!! {violation.describe()}", "bold red"))
            happened.append([(printable(text), style) for text, style in said])
            steps.append((str(step.index), f"{step.start_time:.1f}", printable(where(step)),
                          printable(sensor_changes(previous, step.sensors))))
            previous = step.sensors
        self.columns = [
            Column("step", "bold", [[(s[0], None)] for s in steps], right=True),
            Column("t (s)", None, [[(s[1], None)] for s in steps], right=True),
            Column("location", "cyan", [[(s[2], None)] for s in steps]),
            Column("sensors", None, [[(s[3], None)] for s in steps]),
            Column("what happened", None, happened),
        ]

    @property
    def row_count(self) -> int:
        return len(self.columns[0].cells)

    def layout(self, width: int) -> tuple[list[int], int]:
        """The widths of the columns beside one another, and how many are beside (the rest go under each row)."""
        for beside in (5, 4, 3):
            columns = self.columns[:beside]
            floors = [c.longest_word() for c in columns]
            if beside == 5:
                floors[-1] = min(max(floors[-1], WORDS_BESIDE), columns[-1].longest_line())
            room = width - GAP * (beside - 1)
            under = width - sum(floors[:2]) - 2 * GAP
            fits = sum(floors) <= room and (beside == 5 or under >= max(c.longest_word() for c in self.columns[beside:]))
            if fits or beside == 3:  # three beside is the last resort: a word wider than the console stays whole
                break
        widths = [c.longest_line() for c in columns]
        while sum(widths) > max(room, sum(floors)):  # the widest column that can give way loses one character
            widest = max((i for i in range(beside) if widths[i] > floors[i]), key=lambda i: widths[i])
            widths[widest] -= 1
        return widths, beside

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        width = options.max_width
        widths, beside = self.layout(width)
        indent = sum(widths[:2]) + 2 * GAP
        head = list(self._lines([[(c.head, "bold")] for c in self.columns], widths, beside, indent, width, False))
        rows = [line for row in range(self.row_count)
                for line in self._lines([c.cells[row] for c in self.columns], widths, beside, indent, width)]
        yield from (Text(line, style="italic") for line in wrapped(self.title, width))
        yield Text("")
        yield from head
        yield Text("\u2500" * min(width, max(len(line) for line in head + rows)))
        yield from rows
        yield Text("")

    def _lines(self, cells: list[list[Paragraph]], widths: list[int], beside: int, indent: int, width: int,
               labelled: bool = True):
        """One row: its cells side by side, then the cells that go under it, each on lines of its own."""
        blocks = []
        for number, cell in enumerate(cells[:beside]):
            style = self.columns[number].style
            blocks.append([(line, part_style or style) for text, part_style in cell
                           for line in wrapped(text, widths[number])])
        for depth in range(max(len(b) for b in blocks)):
            line = Text()
            for number, block in enumerate(blocks):
                text, style = block[depth] if depth < len(block) else ("", None)
                padded = text.rjust(widths[number]) if self.columns[number].right else text.ljust(widths[number])
                line.append(padded + " " * GAP, style=None if not text else style)
            line.rstrip()
            yield line
        for number, cell in enumerate(cells[beside:], beside):
            label = f"{self.columns[number].head}: " if labelled and number < len(self.columns) - 1 else ""
            for index, (text, part_style) in enumerate(cell):
                for line in wrapped((label if index == 0 else "") + text, width - indent):
                    yield Text(" " * indent + line, style=part_style or self.columns[number].style)


def trace_table(trace) -> TraceTable:
    """The trace as a terminal table (rich renderable) that fits the width it is printed at."""
    return TraceTable(trace)


#: the colour of each task verdict in the terminal
TASK_STYLES = {"done": "green", "waiting": "yellow", "not-done": "red", "derailed": "red"}


def goal_reached(goal) -> str:
    """How often a goal was reached, in words; a conditional goal says whether it was carried out or never needed."""
    if goal.met is None:
        text = (f"reached {goal.times} time{'s' if goal.times > 1 else ''}, first at step {goal.first_step}"
                f" (t={goal.first_time:.1f}s)" if goal.times else "[red]never reached[/red]")
    elif goal.met:
        text = (f"carried out {goal.met} time{'s' if goal.met > 1 else ''} when its condition held, first at step"
                f" {goal.first_met_step} (t={goal.first_met_time:.1f}s)")
    elif goal.condition_step is not None:
        text = (f"[red]never carried out[/red], though its condition held from step {goal.condition_step}"
                f" (t={goal.condition_time:.1f}s)")
    elif goal.status == "not-needed":
        text = "its condition never arose, so it was never needed"
    else:  # a recording from before conditions were tracked
        text = f"held only while its condition was false (from step {goal.first_step}), never carried out"
    if goal.status == "not-served-in-loop":
        text += f"; [red]but not in the idle loop the run settled in[/red] (false from step {goal.owed_from})"
    return text


def print_outcome(console, trace) -> None:
    """How the run stopped, each goal and how often it was reached, and whether the task was done."""
    outcome = trace.outcome
    stop_style = "red" if outcome.task == "derailed" or outcome.stopped_early else "green"
    console.print(f"[{stop_style}]{trace.stop}[/{stop_style}]: {escape(trace.stop_message)}", highlight=False)
    for goal in outcome.goals:
        console.print(Padding(f"goal {escape(goal.describe())}: {goal_reached(goal)}", (0, 0, 0, 2), expand=False),
                      highlight=False)
    style = TASK_STYLES[outcome.task]
    console.print(f"[{style}]task {outcome.task}[/{style}]: {escape(outcome.message)}", highlight=False)
