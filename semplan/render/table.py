"""The trace as a terminal table (rich): one row per controller step."""

from __future__ import annotations

from rich import box
from rich.markup import escape
from rich.padding import Padding
from rich.table import Table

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


#: widest the sensor and action columns get; longer names wrap onto the next line at their commas
SENSOR_WIDTH, ACTION_WIDTH = 20, 18


def where(step) -> str:
    """The controller's location, and where the robot really is when that differs, with regions passed on the way."""
    text = str(step.location)
    if step.actual_region != step.location:
        text += f" (in {step.actual_region})"
    if len(step.regions_crossed) > 1:
        text += f" via {', '.join(step.regions_crossed[:-1])}"
    return text


def trace_table(trace) -> Table:
    """One row per step, narrow enough for an 80-column terminal: cells wrap between words, not inside names."""
    table = Table(
        title=f"{trace.spec_name} / {trace.scenario} (seed {trace.seed}, sync {trace.sync})", title_justify="left",
        box=box.SIMPLE_HEAD, pad_edge=False, collapse_padding=True,
    )
    violation = trace.outcome.violation if getattr(trace, "outcome", None) is not None else None
    rows, previous = [], None
    for step in trace.steps:
        happened = escape(step.words) + "".join(f"\n[yellow]! {escape(e)}[/yellow]" for e in step.events)
        happened += "".join(f"\n[yellow]~ late report: {escape(name)} ({escape(str(value).lower())} in the world)[/yellow]"
                            for name, value in getattr(step, "late", {}).items())
        if violation is not None and violation.step == step.index:
            happened += f"\n[bold red]!! {escape(violation.describe())}[/bold red]"
        rows.append((str(step.index), f"{step.start_time:.1f}", escape(where(step)),
                     escape(", ".join(step.actions) or "-"), escape(sensor_changes(previous, step.sensors)), happened))
        previous = step.sensors
    for number, (column, style, cap) in enumerate((
        ("step", "bold", None), ("t (s)", None, None), ("location", "cyan", None),
        ("actions", "magenta", ACTION_WIDTH), ("sensors", None, SENSOR_WIDTH), ("what happened", "green", None),
    )):
        # a capped column gets a fixed width, its widest cell up to the cap: when a wide location ("kitchen (in
        # bedroom)") makes rich shrink the table, it then shrinks only the free columns; cutting a capped column
        # below its longest name made the table wider than the terminal, and its last column was cropped
        widest = max((len(line) for row in rows for line in row[number].splitlines()), default=0)
        table.add_column(column, style=style, justify="right" if number < 2 else "left", overflow="fold",
                         width=max(min(widest, cap), len(column)) if cap else None)
    for row in rows:
        table.add_row(*row)
    return table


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
