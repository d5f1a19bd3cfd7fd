"""The trace as a terminal table (rich): one row per controller step."""

from __future__ import annotations

from rich.markup import escape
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


def trace_table(trace) -> Table:
    table = Table(title=f"{trace.spec_name} / {trace.scenario} (seed {trace.seed}, sync {trace.sync})", title_justify="left")
    for column, style in (("step", "bold"), ("t (s)", None), ("location", "cyan"), ("A(x,y)", None),
                          ("actions", "magenta"), ("sensors (changes)", None), ("what happened", "green")):
        table.add_column(column, style=style, justify="right" if column in ("step", "t (s)") else "left", overflow="fold")
    previous = None
    for step in trace.steps:
        actual = step.actual_region if step.actual_region != step.location else "="
        happened = escape(step.words) + "".join(f"\n[yellow]! {escape(e)}[/yellow]" for e in step.events)
        table.add_row(
            str(step.index),
            f"{step.start_time:.1f}",
            escape(str(step.location)),
            escape(str(actual)) + (f" (via {', '.join(step.regions_crossed[:-1])})" if len(step.regions_crossed) > 1 else ""),
            escape(", ".join(step.actions) or "-"),
            escape(sensor_changes(previous, step.sensors)),
            happened,
        )
        previous = step.sensors
    return table


#: the colour of each task verdict in the terminal
TASK_STYLES = {"done": "green", "waiting": "yellow", "not-done": "red", "derailed": "red"}


def print_outcome(console, trace) -> None:
    """How the run stopped, each goal and how often it was reached, and whether the task was done."""
    outcome = trace.outcome
    stop_style = "red" if outcome.task == "derailed" else "green"
    console.print(f"[{stop_style}]{trace.stop}[/{stop_style}]: {escape(trace.stop_message)}", highlight=False)
    for goal in outcome.goals:
        reached = (f"reached {goal.times}x, first at step {goal.first_step} (t={goal.first_time:.1f}s)"
                   if goal.times else "[red]never reached[/red]")
        console.print(f"  goal {escape(goal.describe())}: {reached}", highlight=False)
    style = TASK_STYLES[outcome.task]
    console.print(f"[{style}]task {outcome.task}[/{style}]: {escape(outcome.message)}", highlight=False)
